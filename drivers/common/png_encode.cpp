// PNG encoding with libpng (see png_encode.hpp).
#include "drivers/common/png_encode.hpp"

#include <png.h>
#include <zlib.h>

#include <csetjmp>

namespace evigrid {

namespace {

void png_append(png_structp png, png_bytep data, png_size_t n) {
  auto* out = static_cast<std::vector<unsigned char>*>(png_get_io_ptr(png));
  out->insert(out->end(), data, data + n);
}
void png_no_flush(png_structp /*png*/) {}
[[noreturn]] void png_on_error(png_structp png, png_const_charp /*message*/) { png_longjmp(png, 1); }
void png_on_warning(png_structp /*png*/, png_const_charp /*message*/) {}

}  // namespace

// No C++ object with a destructor lives in this frame: libpng reports errors by longjmp.
bool encode_png(const cv::Mat& img, int level, std::vector<unsigned char>& out) {
  out.clear();
  if (img.empty() || (img.type() != CV_8UC1 && img.type() != CV_8UC3)) return false;
  const bool colour = img.type() == CV_8UC3;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, png_on_error, png_on_warning);
  if (png == nullptr) return false;
  png_infop info = png_create_info_struct(png);
  if (info == nullptr) {
    png_destroy_write_struct(&png, nullptr);
    return false;
  }
  if (setjmp(png_jmpbuf(png)) != 0) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_set_write_fn(png, &out, png_append, png_no_flush);
  png_set_compression_level(png, level < 0 ? 0 : (level > 9 ? 9 : level));
  if (level == 1) {
    png_set_compression_strategy(png, Z_HUFFMAN_ONLY);
    png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_AVG);
  } else {
    png_set_compression_strategy(png, Z_DEFAULT_STRATEGY);  // as OpenCV's imencode sets it
  }
  png_set_IHDR(png, info, static_cast<png_uint_32>(img.cols), static_cast<png_uint_32>(img.rows), 8,
               colour ? PNG_COLOR_TYPE_RGB : PNG_COLOR_TYPE_GRAY, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  if (colour) png_set_bgr(png);
  for (int r = 0; r < img.rows; ++r) png_write_row(png, img.ptr<png_byte>(r));
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
}

}  // namespace evigrid
