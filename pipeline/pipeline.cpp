// Pipeline: the channels, the frame-unit pool and the pump thread (the rings' consumer). The graph
// itself is wired in graph.cpp.
#include "pipeline/pipeline.hpp"

#include <algorithm>
#include <exception>
#include <stdexcept>

#include "pipeline/alloc_scope.hpp"
#include "pipeline/pipeline_impl.hpp"

#if defined(__SANITIZE_THREAD__)
// ThreadSanitizer: oneTBB's compiled library (not instrumented) orders the hand-off of tasks and the
// teardown of graph nodes, so TSan reports races inside TBB's own data. Suppressed by their TOP
// frame only (race_top), so that a race in a node body (our code, called from TBB) still reports.
// Our own data crossing threads is ordered in instrumented code (FrameUnit::hand_in/hand_out, the
// SPSC rings, units_done), see frame_unit.hpp.
extern "C" const char* __tsan_default_suppressions() {
  return "race_top:tbb::detail::\n"
         "race_top:std::__atomic_base<tbb::detail::\n"
         "race_top:/oneapi/tbb/\n"
         "race:~FlowGraph\n"
         "called_from_lib:libtbb.so\n";
}
#endif

namespace evigrid::pipeline {

namespace {

std::size_t stream_limit(const PipelineParams& p, std::size_t slots) {
  // Replay: never hold every slot (the driver must be able to publish the next frame, which may
  // carry the fix a held frame waits for). Live: newest frames win beyond live_max_pending.
  const std::size_t replay_limit = slots > 1 ? slots - 1 : 1;
  return p.mode == Mode::kLive ? std::min(replay_limit, std::max<std::size_t>(p.config.live_max_pending, 1))
                               : replay_limit;
}

AssociationParams association_params(const PipelineParams& p) {
  AssociationParams a;
  a.pair_tolerance = Micros{static_cast<std::int64_t>(p.config.pair_tolerance_ms * 1000.0 + 0.5)};
  a.laser_limit = stream_limit(p, p.config.laser_slots);
  a.stereo_limit = stream_limit(p, p.config.stereo_slots);
  a.mode = p.mode;
  return a;
}

const PipelineStages& checked(const PipelineStages& s) {
  if (s.poses == nullptr) throw std::invalid_argument("pipeline: a pose source is required");
  return s;
}

}  // namespace

Pipeline::Impl::Impl(const PipelineParams& p, const PipelineStages& s)
    : params(p),
      stages(checked(s)),
      laser("laser", p.config.laser_slots, p.mode, pump_waker, tickets,
            [&p](LaserScan& m) { m.points.reserve(p.config.laser_max_points); }),
      stereo("stereo", p.config.stereo_slots, p.mode, pump_waker, tickets,
             [&p](StereoPair& m) {
               m.left.create(p.config.stereo_max_height, p.config.stereo_max_width, CV_8UC1);
               m.right.create(p.config.stereo_max_height, p.config.stereo_max_width, CV_8UC1);
             }),
      ins("ins", p.config.ins_slots, p.mode, pump_waker, tickets),
      odometry("odometry", p.config.odometry_slots, p.mode, pump_waker, tickets),
      free_units(std::max<std::size_t>(p.config.max_in_flight, 1)),
      assoc(association_params(p), *s.poses, [this](Stream st, SlotIndex i, GiveBack why) {
        const Spill sp = why == GiveBack::kDropped ? Spill::kDropped : Spill::kSkipped;
        if (st == Stream::kLaser) {
          laser.spill(i, sp);
        } else {
          stereo.spill(i, sp);
        }
      }) {
  if (p.local_grid.cells() == 0) throw std::invalid_argument("pipeline: empty local grid");
  const std::size_t n = std::max<std::size_t>(p.config.max_in_flight, 1);
  units.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    units.push_back(std::make_unique<FrameUnit>(p.local_grid));
    if (s.stereo != nullptr) units.back()->stereo_scratch = s.stereo->make_scratch();
    free_units.push(units.back().get());
  }
}

// Takes the next message in publish order. Replay: exactly the next ticket (dense: one driver
// thread publishes every stream), so the order is the log's; live: the oldest queued ticket.
bool Pipeline::Impl::take_message() {
  enum { kNone, kLaser, kStereo, kIns, kOdo } which = kNone;
  std::uint64_t best = 0;
  auto consider = [&](bool has, std::uint64_t t, auto id) {
    if (has && (which == kNone || t < best)) {
      which = id;
      best = t;
    }
  };
  consider(laser.has_data(), laser.has_data() ? laser.front_ticket() : 0, kLaser);
  consider(stereo.has_data(), stereo.has_data() ? stereo.front_ticket() : 0, kStereo);
  consider(ins.has_data(), ins.has_data() ? ins.front_ticket() : 0, kIns);
  consider(odometry.has_data(), odometry.has_data() ? odometry.front_ticket() : 0, kOdo);
  if (which == kNone) return false;
  if (params.mode == Mode::kReplay && best != next_ticket) return false;  // the next one is being pushed
  next_ticket = best + 1;
  switch (which) {
    case kLaser: {
      const SlotIndex i = laser.pop();
      assoc.add(Stream::kLaser, PendingFrame{i, laser.at(i).stamp, best});
      break;
    }
    case kStereo: {
      const SlotIndex i = stereo.pop();
      assoc.add(Stream::kStereo, PendingFrame{i, stereo.at(i).stamp, best});
      break;
    }
    case kIns: {
      const SlotIndex i = ins.pop();
      stages.poses->add(ins.at(i));
      ins.spill(i, Spill::kConsumed);
      break;
    }
    case kOdo: {
      const SlotIndex i = odometry.pop();
      stages.poses->add(odometry.at(i));
      odometry.spill(i, Spill::kConsumed);
      break;
    }
    case kNone:
      break;
  }
  return true;
}

void Pipeline::Impl::submit(const Association& a, FrameUnit* u) {
  u->seq = next_seq++;
  u->stamps.reset();
  u->has_laser = a.laser.has_value();
  u->has_stereo = a.stereo.has_value();
  MonoTime newest_publish{};
  if (u->has_laser) {
    u->laser_slot = a.laser->slot;
    u->laser = &laser.at(u->laser_slot);
    u->laser_stamp = a.laser->stamp;
    u->laser_pose = a.laser_pose;
    u->stamps.laser_published = laser.published_at(u->laser_slot);
    newest_publish = u->stamps.laser_published;
  } else {
    u->laser = nullptr;
  }
  if (u->has_stereo) {
    u->stereo_slot = a.stereo->slot;
    u->stereo = &stereo.at(u->stereo_slot);
    u->stereo_stamp = a.stereo->stamp;
    u->stereo_pose = a.stereo_pose;
    u->stamps.stereo_published = stereo.published_at(u->stereo_slot);
    newest_publish = std::max(newest_publish, u->stamps.stereo_published);
  } else {
    u->stereo = nullptr;
  }
  u->origin = stages.poses->origin();
  u->reference_stamp = a.reference_stamp();
  u->reference_pose = a.reference_pose();
  u->odometry_speed_mps = stages.poses->speed_mps(u->reference_stamp);
  // The scanner in the reference frame (t_S for a pair): T_S⁻¹·T_L·T_vehicle←scanner.
  u->scanner_in_reference = u->has_stereo && u->has_laser
                                ? Pose3(u->reference_pose.inverse() * u->laser_pose * params.scanner_in_vehicle)
                                : params.scanner_in_vehicle;
  if (u->has_laser && u->has_stereo) {
    pairs.fetch_add(1, std::memory_order_relaxed);
  } else if (u->has_laser) {
    laser_alone.fetch_add(1, std::memory_order_relaxed);
  } else {
    stereo_alone.fetch_add(1, std::memory_order_relaxed);
  }
  u->branches_left.store(2, std::memory_order_relaxed);
  auto& st = u->stamps.stage[static_cast<std::size_t>(Stage::kAssociate)];
  st.start = newest_publish;
  st.end = mono_now();
  u->hand_out();
  graph->submit(u);
}

void Pipeline::Impl::pump_loop() {
  bool assoc_finished = false;
  for (;;) {
    const std::uint32_t seen = pump_waker.epoch();
    bool progress = false;
    for (;;) {
      if (!decided) decided = assoc.next();
      if (!decided) break;
      FrameUnit* u = nullptr;
      if (!free_units.pop(u)) break;
      submit(*decided, u);
      decided.reset();
      progress = true;
    }
    // Replay takes a new message only when no decided unit waits for room: what is held in the
    // time association then depends on the message order alone (determinism). Live keeps
    // draining, so that the oldest frames are the ones dropped.
    if (params.mode == Mode::kLive || !decided) {
      if (take_message()) progress = true;
    }
    if (progress) continue;
    if (input_done.load(std::memory_order_acquire) && !laser.has_data() && !stereo.has_data() &&
        !ins.has_data() && !odometry.has_data()) {
      if (!assoc_finished) {
        assoc.finish();
        assoc_finished = true;
        continue;
      }
      if (!decided && assoc.held(Stream::kLaser) == 0 && assoc.held(Stream::kStereo) == 0) break;
    }
    pump_waker.wait(seen);
  }
  graph->close();
}

void Pipeline::Impl::finish_unit(FrameUnit* u) {
  u->hand_in();
  // Consecutive runs of this serial node may be on different threads; TBB orders them inside its
  // compiled library, so state it for TSan too (the map and the sinks carry state across units).
  (void)end_handoff.load(std::memory_order_acquire);
  u->stamps.begin(Stage::kMerge);
  if (stages.map != nullptr) stages.map->merge(*u);
  u->stamps.end(Stage::kMerge);
  u->stamps.begin(Stage::kLifelong);
  if (stages.map != nullptr) stages.map->lifelong(*u);
  u->stamps.end(Stage::kLifelong);
  u->stamps.begin(Stage::kSinks);
  {
    const OutputSinkScope scope;  // evigrid bench counts the sinks' allocations apart
    for (FrameSink* s : stages.sinks) s->on_frame(*u);
  }
  u->stamps.end(Stage::kSinks);
  // This node is the only pusher of the channels' back rings and of free_units.
  if (u->has_laser) laser.recycle(u->laser_slot);
  if (u->has_stereo) stereo.recycle(u->stereo_slot);
  end_handoff.fetch_add(1, std::memory_order_acq_rel);
  free_units.push(u);
  pump_waker.notify();
  units_done.fetch_add(1, std::memory_order_release);  // last: wait() acquires it, so all of the above precedes it
}

Pipeline::Pipeline(const PipelineParams& params, const PipelineStages& stages)
    : impl_(std::make_unique<Impl>(params, stages)) {
  impl_->graph = make_graph(*impl_);
}

Pipeline::~Pipeline() {
  if (impl_->started && !impl_->waited) {
    stop();
    end_of_input();
    wait();
  }
}

SensorPublishers Pipeline::publishers() {
  return SensorPublishers{&impl_->laser, &impl_->stereo, &impl_->ins, &impl_->odometry};
}
Channel<LaserScan>& Pipeline::laser_channel() { return impl_->laser; }
Channel<StereoPair>& Pipeline::stereo_channel() { return impl_->stereo; }
Channel<InsPose>& Pipeline::ins_channel() { return impl_->ins; }
Channel<Odometry>& Pipeline::odometry_channel() { return impl_->odometry; }

void Pipeline::start() {
  if (impl_->started) return;
  impl_->started = true;
  impl_->graph->open();
  impl_->pump = std::thread([this] { impl_->pump_loop(); });
}

void Pipeline::end_of_input() {
  impl_->input_done.store(true, std::memory_order_release);
  impl_->pump_waker.notify();
}

void Pipeline::stop() {
  impl_->laser.shutdown();
  impl_->stereo.shutdown();
  impl_->ins.shutdown();
  impl_->odometry.shutdown();
}

void Pipeline::wait() {
  if (!impl_->started || impl_->waited) return;
  impl_->graph->wait();
  impl_->pump.join();
  impl_->graph->wait();  // close() happened on the pump: nothing can be left, but be exact
  (void)impl_->units_done.load(std::memory_order_acquire);  // the serial end's writes, stated for TSan
  impl_->waited = true;  // the graph and the pump are done: a throwing sink must not make ~Pipeline wait again
  // Every sink finishes even when one throws (a whole-map image that cannot be drawn must not cost
  // the map save after it); the first exception is rethrown once all have run.
  std::exception_ptr first;
  for (FrameSink* s : impl_->stages.sinks) {
    try {
      s->on_finish();
    } catch (...) {
      if (!first) first = std::current_exception();
    }
  }
  if (first) std::rethrow_exception(first);
}

PipelineCounters Pipeline::counters() const {
  PipelineCounters c;
  c.streams = StreamCounters{impl_->laser.counters(), impl_->stereo.counters(), impl_->ins.counters(),
                             impl_->odometry.counters()};
  c.units = impl_->units_done.load(std::memory_order_relaxed);
  c.pairs = impl_->pairs.load(std::memory_order_relaxed);
  c.laser_alone = impl_->laser_alone.load(std::memory_order_relaxed);
  c.stereo_alone = impl_->stereo_alone.load(std::memory_order_relaxed);
  return c;
}

const PipelineParams& Pipeline::params() const { return impl_->params; }

}  // namespace evigrid::pipeline
