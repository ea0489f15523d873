// evigrid's block matcher (see stereo_block_matcher.hpp).
//
// Layout of the work: the rows of the valid rectangle are cut into stripes, one task each. A stripe
// keeps, per left column x, the nd vertical block sums V[x][k] = Σ_{rows of the block} |pL(x) −
// pR(x − (nd−1) + k)| (k = nd−1−d: the right pixels of one left pixel are contiguous in memory,
// as in cv::StereoBM). Moving down one row adds the entering row's differences and subtracts the
// leaving row's (recomputed from the images: cheaper than keeping them); the block sum is the
// sliding sum of V along x. Each row is one pass over x: the column entering the block is
// updated just before it is added, so V stays in L1/L2. SAD ≤ 21²·62 < 2^15: 16-bit lanes.
#include "evigrid/stereo_block_matcher.hpp"

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <thread>

#include "evigrid/parallel_chunks.hpp"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace evigrid {

namespace {

constexpr int kMaxDisparities = 256;
constexpr int kMinStripeRows = 32;

}  // namespace

BlockMatcher::BlockMatcher(const DisparityParams& params) : params_(params) {
  const unsigned hw = std::max(1U, std::thread::hardware_concurrency());
  max_stripes_ = static_cast<int>(std::min(2U * hw, 64U));
  texture_tab_.resize(256);
  for (int v = 0; v < 256; ++v) texture_tab_[static_cast<std::size_t>(v)] = static_cast<std::uint8_t>(std::abs(v - params.prefilter_cap));
}

bool BlockMatcher::supports(const DisparityParams& p) {
  const int b = p.block_size;
  return b >= 5 && b % 2 == 1 && p.prefilter_cap >= 1 && p.prefilter_cap <= 63 && b * b * 2 * p.prefilter_cap <= 32767 &&
         p.num_disparities >= 16 && p.num_disparities % 16 == 0 && p.num_disparities <= kMaxDisparities;
}

void BlockMatcher::set_max_stripes(int n) { max_stripes_ = std::max(1, n); }

void BlockMatcher::allocate(int width, int height) {
  width_ = width;
  height_ = height;
  pre_left_.create(height, width, CV_8UC1);
  pre_right_.create(height, width, CV_8UC1);
  const std::size_t nd = static_cast<std::size_t>(params_.num_disparities);
  stripes_.resize(static_cast<std::size_t>(max_stripes_));
  for (Stripe& s : stripes_) {
    s.column_sad.assign(static_cast<std::size_t>(width) * nd + 16, 0);
    s.column_texture.assign(static_cast<std::size_t>(width), 0);
  }
  const std::size_t n = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  const std::size_t padded = static_cast<std::size_t>(width + 2) * static_cast<std::size_t>(height + 2);
  padded_.assign(padded, -16);  // the border stays invalid
  labels_.assign(padded, 0);
  stack_.assign(n, 0);
  small_region_.assign(n + 1, 0);
}

// x-Sobel with cap, row by row as cv::StereoBM's prefilterXSobel: out = clamp(d(y−1) + 2·d(y) +
// d(y+1), ±cap) + cap with d(r) = src(r, x+1) − src(r, x−1); row −1 is row 1 and row h is row h−2
// (reflection), except that an odd height leaves its last row at cap (OpenCV works in row pairs).
void BlockMatcher::prefilter(const cv::Mat& src, cv::Mat& dst, int row_begin, int row_end) const {
  const int w = src.cols, h = src.rows, cap = params_.prefilter_cap;
  const auto c0 = static_cast<std::uint8_t>(cap);
  for (int y = row_begin; y < row_end; ++y) {
    std::uint8_t* o = dst.ptr<std::uint8_t>(y);
    if ((h % 2 == 1 && y == h - 1) || h == 1) {
      std::memset(o, c0, static_cast<std::size_t>(w));
      continue;
    }
    const std::uint8_t* r1 = src.ptr<std::uint8_t>(y);
    const std::uint8_t* r0 = src.ptr<std::uint8_t>(y > 0 ? y - 1 : 1);
    const std::uint8_t* r2 = src.ptr<std::uint8_t>(y < h - 1 ? y + 1 : h - 2);
    o[0] = c0;
    o[w - 1] = c0;
    int x = 1;
#if defined(__SSE2__)
    const __m128i z = _mm_setzero_si128();
    const __m128i vcap = _mm_set1_epi16(static_cast<short>(cap));
    const __m128i vcap2 = _mm_set1_epi16(static_cast<short>(2 * cap));
    auto expand = [&](const std::uint8_t* p) {
      return _mm_unpacklo_epi8(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(p)), z);
    };
    for (; x + 8 <= w - 1; x += 8) {
      const __m128i d0 = _mm_sub_epi16(expand(r0 + x + 1), expand(r0 + x - 1));
      const __m128i d1 = _mm_sub_epi16(expand(r1 + x + 1), expand(r1 + x - 1));
      const __m128i d2 = _mm_sub_epi16(expand(r2 + x + 1), expand(r2 + x - 1));
      __m128i v = _mm_add_epi16(_mm_add_epi16(d0, d2), _mm_add_epi16(d1, d1));
      v = _mm_max_epi16(_mm_min_epi16(_mm_add_epi16(v, vcap), vcap2), z);
      _mm_storel_epi64(reinterpret_cast<__m128i*>(o + x), _mm_packus_epi16(v, v));
    }
#endif
    for (; x < w - 1; ++x) {
      const int v = (r0[x + 1] - r0[x - 1]) + 2 * (r1[x + 1] - r1[x - 1]) + (r2[x + 1] - r2[x - 1]);
      o[x] = static_cast<std::uint8_t>(std::clamp(v + cap, 0, 2 * cap));
    }
  }
}

namespace {

/// Adds sign·|l − r[k]| to v[k], k ∈ [0, nd): one left pixel against its nd right candidates.
inline void accumulate(std::uint16_t* v, std::uint8_t l, const std::uint8_t* r, int nd, bool add) {
#if defined(__SSE2__)
  const __m128i lv = _mm_set1_epi8(static_cast<char>(l));
  const __m128i z = _mm_setzero_si128();
  for (int k = 0; k < nd; k += 16) {
    const __m128i rv = _mm_loadu_si128(reinterpret_cast<const __m128i*>(r + k));
    const __m128i ad = _mm_or_si128(_mm_subs_epu8(lv, rv), _mm_subs_epu8(rv, lv));
    __m128i* p = reinterpret_cast<__m128i*>(v + k);
    const __m128i lo = _mm_unpacklo_epi8(ad, z), hi = _mm_unpackhi_epi8(ad, z);
    if (add) {
      _mm_storeu_si128(p, _mm_add_epi16(_mm_loadu_si128(p), lo));
      _mm_storeu_si128(p + 1, _mm_add_epi16(_mm_loadu_si128(p + 1), hi));
    } else {
      _mm_storeu_si128(p, _mm_sub_epi16(_mm_loadu_si128(p), lo));
      _mm_storeu_si128(p + 1, _mm_sub_epi16(_mm_loadu_si128(p + 1), hi));
    }
  }
#else
  for (int k = 0; k < nd; ++k) {
    const auto ad = static_cast<std::uint16_t>(std::abs(l - r[k]));
    v[k] = static_cast<std::uint16_t>(add ? v[k] + ad : v[k] - ad);
  }
#endif
}

/// The entering row's differences in, the leaving row's out (one column).
inline void slide_column(std::uint16_t* v, std::uint8_t l_in, const std::uint8_t* r_in, std::uint8_t l_out,
                         const std::uint8_t* r_out, int nd) {
#if defined(__SSE2__)
  const __m128i li = _mm_set1_epi8(static_cast<char>(l_in));
  const __m128i lo = _mm_set1_epi8(static_cast<char>(l_out));
  const __m128i z = _mm_setzero_si128();
  for (int k = 0; k < nd; k += 16) {
    const __m128i ri = _mm_loadu_si128(reinterpret_cast<const __m128i*>(r_in + k));
    const __m128i ro = _mm_loadu_si128(reinterpret_cast<const __m128i*>(r_out + k));
    const __m128i ai = _mm_or_si128(_mm_subs_epu8(li, ri), _mm_subs_epu8(ri, li));
    const __m128i ao = _mm_or_si128(_mm_subs_epu8(lo, ro), _mm_subs_epu8(ro, lo));
    __m128i* p = reinterpret_cast<__m128i*>(v + k);
    const __m128i a = _mm_sub_epi16(_mm_unpacklo_epi8(ai, z), _mm_unpacklo_epi8(ao, z));
    const __m128i b = _mm_sub_epi16(_mm_unpackhi_epi8(ai, z), _mm_unpackhi_epi8(ao, z));
    _mm_storeu_si128(p, _mm_add_epi16(_mm_loadu_si128(p), a));
    _mm_storeu_si128(p + 1, _mm_add_epi16(_mm_loadu_si128(p + 1), b));
  }
#else
  for (int k = 0; k < nd; ++k) {
    v[k] = static_cast<std::uint16_t>(v[k] + std::abs(l_in - r_in[k]) - std::abs(l_out - r_out[k]));
  }
#endif
}

/// sad[k] += add[k] − sub[k]; returns nothing, the caller then looks for the minimum.
inline void slide_block(std::uint16_t* sad, const std::uint16_t* add, const std::uint16_t* sub, int nd) {
#if defined(__SSE2__)
  for (int k = 0; k < nd; k += 8) {
    __m128i* p = reinterpret_cast<__m128i*>(sad + k);
    const __m128i a = _mm_loadu_si128(reinterpret_cast<const __m128i*>(add + k));
    const __m128i s = _mm_loadu_si128(reinterpret_cast<const __m128i*>(sub + k));
    _mm_storeu_si128(p, _mm_add_epi16(_mm_loadu_si128(p), _mm_sub_epi16(a, s)));
  }
#else
  for (int k = 0; k < nd; ++k) sad[k] = static_cast<std::uint16_t>(sad[k] + add[k] - sub[k]);
#endif
}

/// Index of the lowest SAD (the lowest index on a tie) and that SAD.
inline int argmin(const std::uint16_t* sad, int nd, int& min_sad) {
#if defined(__SSE2__)
  __m128i m = _mm_loadu_si128(reinterpret_cast<const __m128i*>(sad));
  for (int k = 8; k < nd; k += 8) m = _mm_min_epi16(m, _mm_loadu_si128(reinterpret_cast<const __m128i*>(sad + k)));
  m = _mm_min_epi16(m, _mm_shuffle_epi32(m, _MM_SHUFFLE(1, 0, 3, 2)));
  m = _mm_min_epi16(m, _mm_shuffle_epi32(m, _MM_SHUFFLE(2, 3, 0, 1)));
  m = _mm_min_epi16(m, _mm_shufflelo_epi16(_mm_shufflehi_epi16(m, _MM_SHUFFLE(2, 3, 0, 1)), _MM_SHUFFLE(2, 3, 0, 1)));
  min_sad = _mm_extract_epi16(m, 0);
  for (int k = 0; k < nd; k += 16) {
    const __m128i e0 = _mm_cmpeq_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(sad + k)), m);
    const __m128i e1 = _mm_cmpeq_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(sad + k + 8)), m);
    const int bits = _mm_movemask_epi8(_mm_packs_epi16(e0, e1));
    if (bits != 0) return k + __builtin_ctz(static_cast<unsigned>(bits));
  }
  return 0;  // not reached
#else
  int best = 0;
  for (int k = 1; k < nd; ++k) {
    if (sad[k] < sad[best]) best = k;
  }
  min_sad = sad[best];
  return best;
#endif
}

/// True when an index outside [best − 1, best + 1] has SAD ≤ thresh.
inline bool ambiguous(const std::uint16_t* sad, int nd, int best, int thresh) {
#if defined(__SSE2__)
  // SAD < 2^15 (supports()), so a threshold at or above it is the same as 2^15 − 1.
  const __m128i t = _mm_set1_epi16(static_cast<short>(std::min(thresh + 1, 32767)));
  for (int k = 0; k < nd; k += 16) {
    const __m128i l0 = _mm_cmplt_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(sad + k)), t);
    const __m128i l1 = _mm_cmplt_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(sad + k + 8)), t);
    auto bits = static_cast<unsigned>(_mm_movemask_epi8(_mm_packs_epi16(l0, l1)));
    // Clear the three lanes around the best one when they fall into this group of 16.
    for (int j = best - 1; j <= best + 1; ++j) {
      if (j >= k && j < k + 16) bits &= ~(1U << static_cast<unsigned>(j - k));
    }
    if (bits != 0) return true;
  }
  return false;
#else
  for (int k = 0; k < nd; ++k) {
    if ((k < best - 1 || k > best + 1) && sad[k] <= thresh) return true;
  }
  return false;
#endif
}

}  // namespace

#if defined(__SSE2__)
/// One row of the valid rectangle with nd = 16·NG disparities, the block sums in registers. On
/// entry `sad` holds the block of x_begin (its columns already updated for this row); columns
/// from x_begin + b2 + 1 on are updated here just before they enter the block.
struct RowArgs {
  std::uint16_t* v;           // column sums, nd per column
  std::int32_t* tc;           // texture column sums
  const std::uint8_t* tab;    // |p − cap|
  const std::uint8_t *l_in, *r_in, *l_out, *r_out;  // rows entering / leaving (r_*: at column x_first)
  bool slide;                 // false on a stripe's first row (its columns are already summed)
  int x_first, x_begin, x_end, b2;
  int tsum;                   // texture of x_begin's block
  int texture_threshold, uniqueness;
  std::int16_t* out;
};

template <int NG>
void row_fixed(const RowArgs& a, const std::uint16_t* sad0) {
  constexpr int nd = 16 * NG;
  constexpr int nv = 2 * NG;  // vectors of 8 lanes
  constexpr std::int16_t kFiltered = -16;
  __m128i s[nv];
  for (int i = 0; i < nv; ++i) s[i] = _mm_loadu_si128(reinterpret_cast<const __m128i*>(sad0 + 8 * i));
  int tsum = a.tsum;
  alignas(16) std::uint16_t lanes[nd];
  for (int x = a.x_begin; x < a.x_end; ++x) {
    if (x > a.x_begin) {
      const int xa = x + a.b2, xs = x - a.b2 - 1;  // columns entering and leaving the block
      std::uint16_t* va = a.v + static_cast<std::ptrdiff_t>(xa) * nd;
      if (a.slide) {
        slide_column(va, a.l_in[xa], a.r_in + (xa - a.x_first), a.l_out[xa], a.r_out + (xa - a.x_first), nd);
        a.tc[xa] += a.tab[a.l_in[xa]] - a.tab[a.l_out[xa]];
      }
      const std::uint16_t* vs = a.v + static_cast<std::ptrdiff_t>(xs) * nd;
      for (int i = 0; i < nv; ++i) {
        const __m128i add = _mm_loadu_si128(reinterpret_cast<const __m128i*>(va + 8 * i));
        const __m128i sub = _mm_loadu_si128(reinterpret_cast<const __m128i*>(vs + 8 * i));
        s[i] = _mm_add_epi16(s[i], _mm_sub_epi16(add, sub));
      }
      tsum += a.tc[xa] - a.tc[xs];
    }
    if (tsum < a.texture_threshold) {
      a.out[x] = kFiltered;
      continue;
    }
    __m128i m = s[0];
    for (int i = 1; i < nv; ++i) m = _mm_min_epi16(m, s[i]);
    m = _mm_min_epi16(m, _mm_shuffle_epi32(m, _MM_SHUFFLE(1, 0, 3, 2)));
    m = _mm_min_epi16(m, _mm_shuffle_epi32(m, _MM_SHUFFLE(2, 3, 0, 1)));
    m = _mm_min_epi16(m, _mm_shufflelo_epi16(_mm_shufflehi_epi16(m, _MM_SHUFFLE(2, 3, 0, 1)), _MM_SHUFFLE(2, 3, 0, 1)));
    const int min_sad = _mm_extract_epi16(m, 0);
    std::uint64_t eq = 0;
    for (int g = 0; g < NG; ++g) {
      const int bits = _mm_movemask_epi8(_mm_packs_epi16(_mm_cmpeq_epi16(s[2 * g], m), _mm_cmpeq_epi16(s[2 * g + 1], m)));
      eq |= static_cast<std::uint64_t>(static_cast<unsigned>(bits)) << (16 * g);
    }
    const int best = __builtin_ctzll(eq);  // the lowest index with the minimum
    if (a.uniqueness > 0) {
      const int thresh = min_sad + min_sad * a.uniqueness / 100;
      const __m128i t = _mm_set1_epi16(static_cast<short>(std::min(thresh + 1, 32767)));
      std::uint64_t le = 0;
      for (int g = 0; g < NG; ++g) {
        const int bits = _mm_movemask_epi8(_mm_packs_epi16(_mm_cmplt_epi16(s[2 * g], t), _mm_cmplt_epi16(s[2 * g + 1], t)));
        le |= static_cast<std::uint64_t>(static_cast<unsigned>(bits)) << (16 * g);
      }
      // Lanes best − 1 … best + 1 do not count.
      const std::uint64_t near = best == 0 ? 0x3ULL : 0x7ULL << (best - 1);
      if ((le & ~near) != 0) {
        a.out[x] = kFiltered;
        continue;
      }
    }
    int frac = 0;
    if (best > 0 && best < nd - 1) {
      for (int i = 0; i < nv; ++i) _mm_store_si128(reinterpret_cast<__m128i*>(lanes + 8 * i), s[i]);
      const int p = lanes[best + 1], n = lanes[best - 1];
      const int den = p + n - 2 * min_sad + std::abs(p - n);
      if (den != 0) frac = (p - n) * 256 / den;
    }
    a.out[x] = static_cast<std::int16_t>(((nd - best - 1) * 256 + frac + 15) >> 4);
  }
}
#endif

void BlockMatcher::match_rows(int stripe, int row_begin, int row_end, cv::Mat& disparity) {
  const int nd = params_.num_disparities;
  const int b2 = params_.block_size / 2;
  const int w = width_;
  const int x_first = nd - 1;               // first left column with all nd right candidates
  const int x_begin = x_first + b2;         // valid rectangle, columns
  const int x_end = w - b2;
  const int uniqueness = params_.uniqueness_ratio;
  const int texture_threshold = params_.texture_threshold;
  constexpr std::int16_t kFiltered = -16;   // (minDisparity − 1)·16
  Stripe& s = stripes_[static_cast<std::size_t>(stripe)];
  std::uint16_t* const v = s.column_sad.data();
  std::int32_t* const tc = s.column_texture.data();
  const std::uint8_t* tab = texture_tab_.data();
  alignas(16) std::uint16_t sad[kMaxDisparities];

  // Column sums of the first row's block.
  std::memset(v, 0, static_cast<std::size_t>(w) * static_cast<std::size_t>(nd) * sizeof(std::uint16_t));
  std::memset(tc, 0, static_cast<std::size_t>(w) * sizeof(std::int32_t));
  for (int y = row_begin - b2; y <= row_begin + b2; ++y) {
    const std::uint8_t* l = pre_left_.ptr<std::uint8_t>(y);
    const std::uint8_t* r = pre_right_.ptr<std::uint8_t>(y);
    for (int x = x_first; x < w; ++x) {
      accumulate(v + static_cast<std::ptrdiff_t>(x) * nd, l[x], r + (x - x_first), nd, true);
      tc[x] += tab[l[x]];
    }
  }

  for (int y = row_begin; y < row_end; ++y) {
    const bool slide = y > row_begin;
    const std::uint8_t* l_in = pre_left_.ptr<std::uint8_t>(std::min(y + b2, height_ - 1));
    const std::uint8_t* r_in = pre_right_.ptr<std::uint8_t>(std::min(y + b2, height_ - 1));
    const std::uint8_t* l_out = pre_left_.ptr<std::uint8_t>(std::max(y - b2 - 1, 0));
    const std::uint8_t* r_out = pre_right_.ptr<std::uint8_t>(std::max(y - b2 - 1, 0));
    auto update = [&](int x) {
      if (!slide) return;
      slide_column(v + static_cast<std::ptrdiff_t>(x) * nd, l_in[x], r_in + (x - x_first), l_out[x],
                   r_out + (x - x_first), nd);
      tc[x] += tab[l_in[x]] - tab[l_out[x]];
    };
    // The block of the first column: columns [x_first, x_begin + b2].
    std::memset(sad, 0, sizeof(std::uint16_t) * static_cast<std::size_t>(nd));
    int tsum = 0;
    for (int x = x_first; x < x_begin + b2; ++x) {
      update(x);
      for (int k = 0; k < nd; ++k) sad[k] = static_cast<std::uint16_t>(sad[k] + v[static_cast<std::ptrdiff_t>(x) * nd + k]);
      tsum += tc[x];
    }
    auto* out = disparity.ptr<std::int16_t>(y);
#if defined(__SSE2__)
    if (nd <= 64) {
      update(x_begin + b2);
      for (int k = 0; k < nd; ++k) sad[k] = static_cast<std::uint16_t>(sad[k] + v[static_cast<std::ptrdiff_t>(x_begin + b2) * nd + k]);
      tsum += tc[x_begin + b2];
      const RowArgs args{v,    tc,      tab,   l_in, r_in, l_out, r_out, slide, x_first, x_begin, x_end, b2,
                         tsum, texture_threshold, uniqueness, out};
      switch (nd / 16) {
        case 1: row_fixed<1>(args, sad); break;
        case 2: row_fixed<2>(args, sad); break;
        case 3: row_fixed<3>(args, sad); break;
        default: row_fixed<4>(args, sad); break;
      }
      continue;
    }
#endif
    for (int x = x_begin; x < x_end; ++x) {
      const int xa = x + b2;       // column entering the block
      update(xa);
      if (x == x_begin) {
        for (int k = 0; k < nd; ++k) sad[k] = static_cast<std::uint16_t>(sad[k] + v[static_cast<std::ptrdiff_t>(xa) * nd + k]);
        tsum += tc[xa];
      } else {
        const int xs = x - b2 - 1;  // column leaving it
        slide_block(sad, v + static_cast<std::ptrdiff_t>(xa) * nd, v + static_cast<std::ptrdiff_t>(xs) * nd, nd);
        tsum += tc[xa] - tc[xs];
      }
      int min_sad = 0;
      const int best = argmin(sad, nd, min_sad);
      if (tsum < texture_threshold) {
        out[x] = kFiltered;
        continue;
      }
      if (uniqueness > 0 && ambiguous(sad, nd, best, min_sad + min_sad * uniqueness / 100)) {
        out[x] = kFiltered;
        continue;
      }
      int frac = 0;
      if (best > 0 && best < nd - 1) {
        const int p = sad[best + 1], n = sad[best - 1];
        const int den = p + n - 2 * sad[best] + std::abs(p - n);
        if (den != 0) frac = (p - n) * 256 / den;
      }
      out[x] = static_cast<std::int16_t>(((nd - best - 1) * 256 + frac + 15) >> 4);
    }
  }
}

// cv::filterSpeckles on the ×16 disparity: 4-connected regions of valid pixels (≠ −16) linked by
// |difference| ≤ range with at most `window` pixels become −16. A region's size does not depend
// on where its fill starts, so the row-major scan gives OpenCV's result. The fill runs on a copy
// with a one-pixel invalid border (no bounds checks, neighbours at ±1 and ±row).
void BlockMatcher::filter_speckles(cv::Mat& disparity) {
  const int w = width_, h = height_, pw = w + 2;
  const int window = params_.speckle_window, range = params_.speckle_range;
  constexpr std::int16_t kFiltered = -16;
  std::int16_t* const pd = padded_.data();
  for (int y = 0; y < h; ++y) {
    std::memcpy(pd + (y + 1) * pw + 1, disparity.ptr<std::int16_t>(y), sizeof(std::int16_t) * static_cast<std::size_t>(w));
  }
  std::fill(labels_.begin(), labels_.end(), 0);
  std::int32_t label = 0;
  std::int32_t* const labels = labels_.data();
  std::int32_t* const stack = stack_.data();
  const int offsets[4] = {pw, -pw, 1, -1};
  for (int y = 0; y < h; ++y) {
    std::int16_t* row = disparity.ptr<std::int16_t>(y);
    for (int x = 0; x < w; ++x) {
      if (row[x] == kFiltered) continue;
      const int q0 = (y + 1) * pw + x + 1;
      if (labels[q0] != 0) {
        if (small_region_[static_cast<std::size_t>(labels[q0])] != 0) row[x] = kFiltered;
        continue;
      }
      labels[q0] = ++label;
      int top = 0, count = 0;
      stack[top++] = q0;
      while (top > 0) {
        const int q = stack[--top];
        ++count;
        const int dp = pd[q];
        for (const int o : offsets) {
          const int n = q + o;
          const int dn = pd[n];
          if (labels[n] == 0 && dn != kFiltered && std::abs(dp - dn) <= range) {
            labels[n] = label;
            stack[top++] = n;
          }
        }
      }
      const bool small = count <= window;
      small_region_[static_cast<std::size_t>(label)] = small ? 1 : 0;
      if (small) row[x] = kFiltered;
    }
  }
}

void BlockMatcher::compute(const cv::Mat& left, const cv::Mat& right, cv::Mat& disparity) {
  CV_Assert(left.type() == CV_8UC1 && right.type() == CV_8UC1 && left.size() == right.size());
  if (left.cols != width_ || left.rows != height_ || stripes_.size() != static_cast<std::size_t>(max_stripes_)) {
    allocate(left.cols, left.rows);
  }
  disparity.create(left.size(), CV_16SC1);
  const int h = height_;
  const int b2 = params_.block_size / 2;
  const int nd = params_.num_disparities;
  const int y_begin = b2, y_end = h - b2;
  const int x_begin = nd - 1 + b2, x_end = width_ - b2;
  // Outside the valid rectangle: invalid (a loop: cv::Mat::setTo allocates).
  for (int y = 0; y < h; ++y) {
    auto* row = disparity.ptr<std::int16_t>(y);
    std::fill(row, row + width_, static_cast<std::int16_t>(-16));
  }
  if (y_end <= y_begin || x_end <= x_begin || params_.block_size >= std::min(width_, h)) return;

  // Prefilter in row stripes (each output row reads three input rows).
  const int pre_chunks = std::max(1, std::min(max_stripes_, h / kMinStripeRows));
  detail::parallel_chunks(pre_chunks, [&](int c) {
    const int a = h * c / pre_chunks, e = h * (c + 1) / pre_chunks;
    prefilter(left, pre_left_, a, e);
    prefilter(right, pre_right_, a, e);
  });

  const int rows = y_end - y_begin;
  const int stripes = std::max(1, std::min(max_stripes_, rows / kMinStripeRows));
  detail::parallel_chunks(stripes, [&](int s) {
    match_rows(s, y_begin + rows * s / stripes, y_begin + rows * (s + 1) / stripes, disparity);
  });

  if (params_.speckle_window > 0 && params_.speckle_range >= 0) filter_speckles(disparity);
}

}  // namespace evigrid
