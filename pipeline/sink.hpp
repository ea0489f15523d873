// Per-frame sinks: renderers, metrics, recorders, the live view. A sink is called from the serial
// end of the graph, once per frame unit, in strict sequence (time) order, after the global map and
// the life-long layer include the unit. The unit (its grids, poses, the scan and pair it was made
// of, its stage stamps) is valid only during the call: copy what must be kept.
//
// Adding a sink: implement FrameSink, add a pointer to PipelineStages::sinks in the composition
// root (tools/). A sink must be quick (it delays every later frame) and must not throw; file
// output should be buffered. Stage stamps: frame.stamps[Stage::kX] (kSinks is still open).
#pragma once

#include "pipeline/frame_unit.hpp"

namespace evigrid::pipeline {

class FrameSink {
 public:
  virtual ~FrameSink() = default;
  virtual void on_frame(const FrameUnit& frame) = 0;
  /// After the last frame, before Pipeline::wait() returns: flush.
  virtual void on_finish() {}
};

}  // namespace evigrid::pipeline
