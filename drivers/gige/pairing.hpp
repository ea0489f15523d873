// Pairing left and right frames by device timestamp: the pure decision the stereo driver applies
// to the oldest waiting frame of each camera (so it can be tested without cameras).
#pragma once

#include <cstdint>

namespace evigrid::drivers::gige {

enum class PairDecision : std::uint8_t {
  kPair,       // the two frames belong together
  kDropLeft,   // the left frame is older than any right frame it could match: unpaired
  kDropRight,  // the right frame is older than any left frame it could match: unpaired
};

/// Frames arrive in device-time order per camera. If the two oldest waiting frames are within
/// `tolerance_ns` they pair; otherwise the older one can never pair (every later frame of the
/// other camera is later still) and is dropped.
constexpr PairDecision decide_pair(std::uint64_t left_ns, std::uint64_t right_ns,
                                   std::uint64_t tolerance_ns) {
  const std::uint64_t diff = left_ns > right_ns ? left_ns - right_ns : right_ns - left_ns;
  if (diff <= tolerance_ns) return PairDecision::kPair;
  return left_ns < right_ns ? PairDecision::kDropLeft : PairDecision::kDropRight;
}

}  // namespace evigrid::drivers::gige
