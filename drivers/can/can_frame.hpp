// A CAN frame as evigrid sees it, whether read from a SocketCAN socket or a candump log.
#pragma once

#include <array>
#include <cstdint>

#include "evigrid/time.hpp"

namespace evigrid::drivers::can {

struct CanFrame {
  Timestamp stamp;
  std::uint32_t id = 0;  // 11-bit standard or 29-bit extended identifier, without flag bits
  bool extended = false;
  bool remote = false;   // RTR: no data
  bool error = false;    // an error frame (CAN_ERR_FLAG), not data
  bool fd = false;       // CAN FD frame (up to 64 data bytes)
  std::uint8_t len = 0;  // data length in bytes
  /// A classic frame of 8 data bytes whose raw DLC was 9..15 (candump's "_X" suffix, interfaces with
  /// CAN_CTRLMODE_CC_LEN8_DLC); 0 otherwise. The data are the 8 bytes either way.
  std::uint8_t len8_dlc = 0;
  std::array<std::uint8_t, 64> data{};
};

}  // namespace evigrid::drivers::can
