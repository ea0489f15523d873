// PNG encoding with libpng into a caller's buffer, shared by the log writer (raw Bayer frames) and
// the run's frame images (BGR): no OpenCV codec, so nothing is allocated with `new` per image, and
// a reserved buffer that holds the encoded file is reused as is.
#pragma once

#include <vector>

#include <opencv2/core/mat.hpp>

namespace evigrid {

/// Encodes an 8-bit grey (CV_8UC1) or BGR (CV_8UC3) image into `out` (cleared first, its capacity
/// kept: reserve rows·(cols·channels + 1) + 4 KiB to never grow). Level 0 (stored) … 9 (smallest);
/// level 1 codes Huffman-only with the Average filter on every row (on noisy camera images string
/// matching finds little, and one fixed filter skips libpng's adaptive choice: measured on a
/// simulated 1280×960 Bayer frame, ~0.6 of the time of the adaptive filter at +0.8 % size); other
/// levels keep zlib's default strategy and libpng's adaptive filters. False on another image type
/// or a libpng error. libpng and zlib take their working memory with malloc.
bool encode_png(const cv::Mat& img, int level, std::vector<unsigned char>& out);

}  // namespace evigrid
