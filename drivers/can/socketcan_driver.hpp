// The SocketCAN driver thread: a raw CAN socket on a named interface, blocking reads (with a short
// poll so that stop is honoured), frames handed to a CanFrameHandler; ego-motion frames for the
// LD-MRS written back on the same socket when configured.
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <stop_token>
#include <string>
#include <thread>

#include "drivers/can/frame_handler.hpp"

namespace evigrid::drivers::can {

/// A raw CAN socket bound to one interface. Throws std::runtime_error naming the interface when it
/// does not exist or cannot be opened.
class SocketCan {
 public:
  explicit SocketCan(const std::string& interface);
  ~SocketCan();
  SocketCan(const SocketCan&) = delete;
  SocketCan& operator=(const SocketCan&) = delete;

  /// Waits up to timeout_ms for a frame; false on timeout. Throws on a socket error.
  bool read(CanFrame& frame, int timeout_ms);
  /// Sends a frame; false (and errno kept) if the kernel refused it (e.g. bus-off, buffer full).
  bool write(const CanFrame& frame);
  [[nodiscard]] const std::string& interface() const { return interface_; }

 private:
  std::string interface_;
  int fd_ = -1;
};

class SocketCanDriver {
 public:
  SocketCanDriver(CanConfig config, Publisher<Odometry>* odometry);
  ~SocketCanDriver();
  /// Called on the driver thread with every frame read, before it is decoded (evigrid record's
  /// candump log). Set before start().
  void set_frame_tap(std::function<void(const CanFrame&)> tap) { tap_ = std::move(tap); }
  /// Opens the interface (throws naming it when it does not exist) and starts the thread.
  void start();
  void stop();
  [[nodiscard]] CanCounters counters() const { return handler_.counters(); }
  [[nodiscard]] std::uint64_t read_errors() const { return read_errors_.load(); }

 private:
  void run(const std::stop_token& stop);
  CanConfig config_;
  CanFrameHandler handler_;
  std::function<void(const CanFrame&)> tap_;
  std::unique_ptr<SocketCan> socket_;
  std::atomic<std::uint64_t> read_errors_{0};
  std::jthread thread_;
};

}  // namespace evigrid::drivers::can
