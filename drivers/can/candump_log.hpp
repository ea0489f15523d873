// Reading `candump -l` logs: lines "(1436509052.249713) can0 123#DEADBEEF" (classic), extended
// 8-digit ids, "123#R" remote frames, "123##1..." CAN FD frames. Feeds the same CanFrameHandler a
// live socket does, so a recorded bus replays exactly like the live one.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <string_view>

#include "drivers/can/can_frame.hpp"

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

}  // namespace evigrid::drivers::can
