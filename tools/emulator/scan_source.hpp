// Where the LD-MRS emulator's scans come from: a built-in scene (a room with a pillar that moves a
// little every scan, so that consecutive scans differ) or a recorded RobotCar log played in a loop.
// Each source is deterministic in the scan index.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "drivers/ldmrs/protocol.hpp"

namespace evigrid::emulator {

class ScanSource {
 public:
  virtual ~ScanSource() = default;
  /// The wire points of scan `index` (0-based) for the field of view start..end (ticks, start >
  /// end) sampled every `step_ticks`. Replaces `out`'s contents, reusing its capacity.
  virtual void scan(std::uint64_t index, std::int16_t start_ticks, std::int16_t end_ticks, int step_ticks,
                    std::vector<drivers::ldmrs::WirePoint>& out) = 0;
};

/// "room": walls of a 30 m × 18 m room around the scanner (x −5…25 m, y −8…10 m in DIN 70000, the
/// scanner at the origin 0.5 m above the floor plane it never hits) and a pillar of radius 0.4 m at
/// x = 8 m that moves 0.1 m to the right per scan, wrapping every 120 scans. Four layers per angle.
std::unique_ptr<ScanSource> make_room_scene();
/// The scans of a RobotCar log folder (ldmrs/*.bin via drivers/replay), converted back to wire form
/// (1 cm, 1 tick) and repeated in a loop; the field of view and step requested are ignored. Throws
/// when the folder is not a log or has no readable scan.
std::unique_ptr<ScanSource> make_log_source(const std::filesystem::path& log_dir);
/// By name ("room") or, when `log_dir` is not empty, the log. Throws std::invalid_argument for an
/// unknown name.
std::unique_ptr<ScanSource> make_scan_source(const std::string& scene, const std::filesystem::path& log_dir);

}  // namespace evigrid::emulator
