// Which part of the serial end a thread is running, for the heap-allocation count of `evigrid bench`
// (bench/alloc_counter.hpp): the output sinks (frame images, metrics files, plots: PNG encoding
// and text drawing allocate inside OpenCV/libpng) are counted apart from the mapping path.
#pragma once

namespace evigrid::pipeline {

/// True on a thread while it runs the FrameSink::on_frame calls of a unit (Pipeline's serial end).
inline thread_local bool t_in_output_sinks = false;

/// Sets t_in_output_sinks for its lifetime.
class OutputSinkScope {
 public:
  OutputSinkScope() : previous_(t_in_output_sinks) { t_in_output_sinks = true; }
  ~OutputSinkScope() { t_in_output_sinks = previous_; }
  OutputSinkScope(const OutputSinkScope&) = delete;
  OutputSinkScope& operator=(const OutputSinkScope&) = delete;

 private:
  bool previous_;
};

}  // namespace evigrid::pipeline
