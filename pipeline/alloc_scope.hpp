// Which part of the serial end a thread is running, for the heap-allocation count of `evigrid bench`
// (bench/alloc_counter.hpp): the output sinks (frame images, video, metrics files, plots, map saves)
// are counted apart from the mapping path.
#pragma once

#include "evigrid/alloc_tag.hpp"

namespace evigrid::pipeline {

/// True on a thread while it runs the FrameSink::on_frame calls of a unit (Pipeline's serial end).
inline thread_local bool t_in_output_sinks = false;

/// Sets t_in_output_sinks for its lifetime.
class OutputSinkScope : ScopedFlag {
 public:
  OutputSinkScope() : ScopedFlag(t_in_output_sinks) {}
};

}  // namespace evigrid::pipeline
