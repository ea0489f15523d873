// OpenCV on the calling thread for a scope, for tests that call OpenCV only for reference data.
// OpenCV's own threads run on libtbb, which is not instrumented: ThreadSanitizer (tsan preset)
// reports the buffers they hand between them and cannot order them. The results are the same.
#pragma once

#include <opencv2/core/utility.hpp>

namespace evigrid::test {

class OpenCvOnOneThread {
 public:
  OpenCvOnOneThread() : threads_(cv::getNumThreads()) { cv::setNumThreads(0); }
  ~OpenCvOnOneThread() { cv::setNumThreads(threads_); }
  OpenCvOnOneThread(const OpenCvOnOneThread&) = delete;
  OpenCvOnOneThread& operator=(const OpenCvOnOneThread&) = delete;

 private:
  int threads_;
};

}  // namespace evigrid::test
