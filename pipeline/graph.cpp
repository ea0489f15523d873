// The flow graph, wired in this one file (node bodies are one-liners into the stages).
//
//   entry (async_node: the pump thread pushes through its gateway)
//     -> split (broadcast)
//          -> stereo_prep (concurrency c_s) -> stereo_model (c_s) --+
//          -> laser_grid (c_l) --------------------------------------+-> fusion (c_f)
//                  (the branch finishing last for a unit forwards it: an atomic count in the unit)
//     -> sequencer (keyed on the unit's dense seq: strict time order restored)
//     -> end (serial: temporal merge, life-long layer, sinks, slot recycling)
//
// Units in flight are bounded by the pool of frame units (pipeline.max_in_flight): the pump takes a
// free unit before it submits one, and the serial end gives it back. No limiter_node: one with the
// pool's size raced the end's give-back (the pump could submit the returned unit before the limiter
// was decremented), and every rejection reversed a TBB edge, which allocates a std::list node.
// Every edge here accepts (broadcast, queueing function nodes, sequencer), so none ever reverses.
//
// Parallel stages only read their unit's inputs and write their unit's outputs, so what reaches
// the serial end does not depend on scheduling; the end runs in seq order (determinism).
#include <tuple>

#include <tbb/flow_graph.h>

#include "evigrid/sensor_fusion.hpp"
#include "pipeline/pipeline_impl.hpp"

namespace evigrid::pipeline {

namespace {

namespace flow = tbb::flow;
using Ptr = FrameUnit*;
using Forward = flow::multifunction_node<Ptr, std::tuple<Ptr>>;

std::size_t concurrency(int c) { return c <= 0 ? static_cast<std::size_t>(flow::unlimited) : static_cast<std::size_t>(c); }

/// The branch that finishes last forwards the unit (its writes are published by acq_rel).
void join_branch(Ptr u, Forward::output_ports_type& out) {
  u->hand_out();
  if (u->branches_left.fetch_sub(1, std::memory_order_acq_rel) == 1) std::get<0>(out).try_put(u);
}

class FlowGraph final : public Graph {
  using Entry = flow::async_node<flow::continue_msg, Ptr>;

 public:
  explicit FlowGraph(Pipeline::Impl& impl)
      : impl_(impl),
        entry_(g_, flow::unlimited, [](const flow::continue_msg&, Entry::gateway_type&) {}),
        split_(g_),
        stereo_prep_(g_, concurrency(impl.params.config.stereo_concurrency),
                     [this](Ptr u) {
                       u->hand_in();
                       const StereoGridStage* st = impl_.stages.stereo;
                       if (u->has_stereo && st != nullptr) {
                         u->stamps.begin(Stage::kStereoPrep);
                         st->prepare(*u->stereo, *u->stereo_scratch);
                         u->stamps.end(Stage::kStereoPrep);
                       }
                       u->hand_out();
                       return u;
                     }),
        stereo_model_(g_, concurrency(impl.params.config.stereo_concurrency),
                      [this](Ptr u, Forward::output_ports_type& out) {
                        u->hand_in();
                        const StereoGridStage* st = impl_.stages.stereo;
                        u->stamps.begin(Stage::kStereoModel);
                        u->stereo_grid.reset_vacuous();
                        const std::span<float> hidden = u->stereo_hidden_plane();
                        std::fill(hidden.begin(), hidden.end(), kOutOfStereoView);
                        if (u->has_stereo && st != nullptr) st->model(*u->stereo_scratch, u->stereo_grid, hidden);
                        u->stamps.end(Stage::kStereoModel);
                        join_branch(u, out);
                      }),
        laser_grid_(g_, concurrency(impl.params.config.laser_concurrency),
                    [this](Ptr u, Forward::output_ports_type& out) {
                      u->hand_in();
                      const LaserGridStage* st = impl_.stages.laser;
                      u->stamps.begin(Stage::kLaserGrid);
                      u->laser_grid.reset_vacuous();
                      if (u->has_laser && st != nullptr) st->build(*u->laser, u->scanner_in_reference, u->laser_grid);
                      u->stamps.end(Stage::kLaserGrid);
                      join_branch(u, out);
                    }),
        fusion_(g_, concurrency(impl.params.config.fusion_concurrency),
                [this](Ptr u) {
                  u->hand_in();
                  u->stamps.begin(Stage::kFusion);
                  const FusionStage* st = impl_.stages.fusion;
                  const EvidenceGrid* lg = u->has_laser ? &u->laser_grid : nullptr;
                  const EvidenceGrid* sg = u->has_stereo ? &u->stereo_grid : nullptr;
                  const std::span<float> fused_hidden = u->fused_hidden_plane();
                  std::fill(fused_hidden.begin(), fused_hidden.end(), kOutOfStereoView);
                  if (st != nullptr) {
                    st->fuse(lg, sg, u->stereo_hidden_plane(), u->stereo_discounted, u->fused_grid, u->conflict_plane(),
                             fused_hidden);
                  } else {
                    u->fused_grid.reset_vacuous();
                  }
                  u->stamps.end(Stage::kFusion);
                  u->hand_out();
                  return u;
                }),
        sequencer_(g_, [](const Ptr& u) { return static_cast<std::size_t>(u->seq); }),
        end_(g_, flow::serial, [this](Ptr u) {
          impl_.finish_unit(u);
          return flow::continue_msg{};
        }) {
    flow::make_edge(entry_, split_);
    flow::make_edge(split_, stereo_prep_);
    flow::make_edge(stereo_prep_, stereo_model_);
    flow::make_edge(split_, laser_grid_);
    flow::make_edge(flow::output_port<0>(stereo_model_), fusion_);
    flow::make_edge(flow::output_port<0>(laser_grid_), fusion_);
    flow::make_edge(fusion_, sequencer_);
    flow::make_edge(sequencer_, end_);
  }

  void open() override { entry_.gateway().reserve_wait(); }
  void submit(FrameUnit* unit) override { entry_.gateway().try_put(unit); }
  void close() override { entry_.gateway().release_wait(); }
  void wait() override { g_.wait_for_all(); }

 private:
  Pipeline::Impl& impl_;
  flow::graph g_;
  Entry entry_;
  flow::broadcast_node<Ptr> split_;
  flow::function_node<Ptr, Ptr> stereo_prep_;
  Forward stereo_model_;
  Forward laser_grid_;
  flow::function_node<Ptr, Ptr> fusion_;
  flow::sequencer_node<Ptr> sequencer_;
  flow::function_node<Ptr, flow::continue_msg> end_;
};

}  // namespace

std::unique_ptr<Graph> make_graph(Pipeline::Impl& impl) { return std::make_unique<FlowGraph>(impl); }

}  // namespace evigrid::pipeline
