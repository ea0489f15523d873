// Reading `candump -l` logs: lines "(1436509052.249713) can0 123#DEADBEEF" (classic), extended
// 8-digit ids, "123#R" remote frames, "123##1..." CAN FD frames (of a valid CAN FD length), and
// "123#0011223344556677_A" (8 bytes with a raw DLC 9..15). Feeds the same CanFrameHandler a
// live socket does, so a recorded bus replays exactly like the live one.
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "drivers/can/can_config.hpp"
#include "drivers/can/can_frame.hpp"
#include "evigrid/messages.hpp"

namespace evigrid::drivers::can {

/// Parses one log line; nullopt with `error` set (what is wrong, and at which column) otherwise.
std::optional<CanFrame> parse_candump_line(std::string_view line, std::string* error);

/// Formats a frame as `candump -l` writes it, so a recorded bus reads back with read_candump_log().
std::string format_candump_line(const CanFrame& frame, const std::string& interface);

struct CandumpStats {
  std::uint64_t lines = 0;
  std::uint64_t frames = 0;
  std::uint64_t malformed = 0;       // counted and logged with file:line, then skipped
  std::uint64_t non_monotonic = 0;   // a stamp earlier than the previous line's (kept, counted)
  std::uint64_t other_interface = 0;  // lines for an interface not asked for (skipped)
};

/// Reads a candump log, calling `on_frame` for each frame in file order. `interface` filters by
/// interface name (empty: all). Throws std::runtime_error naming the file when it cannot be read.
CandumpStats read_candump_log(const std::filesystem::path& file, const std::string& interface,
                              const std::function<void(const CanFrame&)>& on_frame);

/// Where a recorded log keeps its CAN bus (`evigrid record --can`, or a `candump -l` file put
/// there), relative to the log folder. An evigrid addition to the RobotCar layout.
inline constexpr std::string_view kLogCandumpFile = "can/candump.log";

/// Appends frames to a `candump -l` log as the driver thread reads them. The file and its folder
/// are created (an existing file is replaced); lines are flushed every `flush_every` frames and at
/// close(). One thread writes; read the counts after it has stopped.
class CandumpWriter {
 public:
  /// Throws std::runtime_error naming the file when it cannot be created.
  CandumpWriter(const std::filesystem::path& file, std::string interface, std::uint32_t flush_every = 64);
  /// Appends one line; false when the file can no longer be written (error() says why, the frame
  /// is counted in lost()).
  bool write(const CanFrame& frame);
  /// Flushes and closes; false (error() set) when the data did not reach the file.
  bool close();
  [[nodiscard]] std::uint64_t written() const { return written_; }
  [[nodiscard]] std::uint64_t lost() const { return lost_; }
  [[nodiscard]] const std::optional<std::string>& error() const { return error_; }
  [[nodiscard]] const std::filesystem::path& file() const { return file_; }

 private:
  void fail(const char* what);
  std::filesystem::path file_;
  std::string interface_;
  std::uint32_t flush_every_;
  std::ofstream out_;
  std::uint64_t written_ = 0;
  std::uint64_t lost_ = 0;
  std::optional<std::string> error_;
};

/// The odometry a SocketCanDriver with `config` publishes for the frames of a candump log (every
/// interface in the file), in file order, seq from 0; and the reader's counts.
struct CandumpOdometry {
  std::vector<Odometry> odometry;
  CandumpStats stats;
};
/// Throws std::runtime_error naming the file when it cannot be read.
CandumpOdometry odometry_from_candump(const std::filesystem::path& file, const CanConfig& config);

}  // namespace evigrid::drivers::can
