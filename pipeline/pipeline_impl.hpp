// Internals of Pipeline shared by pipeline.cpp (channels, pump) and graph.cpp (the flow graph).
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <thread>
#include <vector>

#include <boost/lockfree/spsc_queue.hpp>

#include "pipeline/channel.hpp"
#include "pipeline/frame_unit.hpp"
#include "pipeline/pipeline.hpp"
#include "pipeline/time_association.hpp"
#include "pipeline/waker.hpp"

namespace evigrid::pipeline {

/// The flow graph (graph.cpp): built over an Impl, fed through submit(), drained by wait().
class Graph {
 public:
  virtual ~Graph() = default;
  /// Holds the graph open for frames from the pump (called before the pump starts).
  virtual void open() = 0;
  /// From the pump thread: one unit into the entry node.
  virtual void submit(FrameUnit* unit) = 0;
  /// From the pump thread when it is done: no more units.
  virtual void close() = 0;
  /// Runs graph tasks on the calling thread until everything is through.
  virtual void wait() = 0;
};
std::unique_ptr<Graph> make_graph(Pipeline::Impl& impl);

struct Pipeline::Impl {
  Impl(const PipelineParams& p, const PipelineStages& s);

  void pump_loop();
  bool take_message();
  void submit(const Association& a, FrameUnit* u);
  /// Serial end: everything after the sequencer.
  void finish_unit(FrameUnit* u);

  PipelineParams params;
  PipelineStages stages;
  Waker pump_waker;
  std::atomic<std::uint64_t> tickets{0};
  Channel<LaserScan> laser;
  Channel<StereoPair> stereo;
  Channel<InsPose> ins;
  Channel<Odometry> odometry;

  std::vector<std::unique_ptr<FrameUnit>> units;
  boost::lockfree::spsc_queue<FrameUnit*> free_units;  // serial end -> pump

  TimeAssociation assoc;
  std::unique_ptr<Graph> graph;
  std::thread pump;
  std::atomic<bool> input_done{false};
  bool started = false;
  bool waited = false;

  // Pump-private.
  std::uint64_t next_ticket = 0;
  std::uint64_t next_seq = 0;
  std::optional<Association> decided;

  std::atomic<std::uint64_t> units_done{0};
  std::atomic<std::uint32_t> end_handoff{0};  // orders consecutive runs of the serial end (TSan)
  std::atomic<std::uint64_t> pairs{0};
  std::atomic<std::uint64_t> laser_alone{0};
  std::atomic<std::uint64_t> stereo_alone{0};
};

}  // namespace evigrid::pipeline
