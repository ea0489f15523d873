// Splitting a text line of a recorded log into its blank-separated fields (candump logs, the
// RobotCar .timestamps files).
#pragma once

#include <string_view>
#include <vector>

namespace evigrid::drivers {

/// The fields of `line` separated by runs of spaces, tabs or carriage returns (a CRLF line's '\r'
/// is a separator, not part of the last field). Views into `line`; none empty.
[[nodiscard]] std::vector<std::string_view> split_blank(std::string_view line);

}  // namespace evigrid::drivers
