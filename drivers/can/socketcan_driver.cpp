// SocketCAN raw socket and its reader thread.
#include "drivers/can/socketcan_driver.hpp"

#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstddef>
#include <cstring>
#include <stdexcept>

#include <spdlog/spdlog.h>

namespace evigrid::drivers::can {

namespace {
std::runtime_error sys_error(const std::string& interface, const std::string& what) {
  return std::runtime_error("CAN interface '" + interface + "': " + what + ": " + std::strerror(errno));
}
}  // namespace

SocketCan::SocketCan(const std::string& interface) : interface_(interface) {
  if (interface.empty() || interface.size() >= IFNAMSIZ) {
    throw std::runtime_error("CAN interface '" + interface + "': invalid interface name");
  }
  const unsigned index = if_nametoindex(interface.c_str());
  if (index == 0) {
    throw std::runtime_error("CAN interface '" + interface +
                             "' does not exist (check `ip link show`; a virtual bus needs the vcan module)");
  }
  fd_ = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (fd_ < 0) throw sys_error(interface, "cannot open a raw CAN socket");
  const int enable_fd = 1;  // accept CAN FD frames too where the interface carries them
  (void)::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &enable_fd, sizeof(enable_fd));
  const can_err_mask_t err_mask = CAN_ERR_MASK;
  (void)::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof(err_mask));
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(index);
  if (::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) < 0) {
    const auto err = sys_error(interface, "cannot bind (is it a CAN interface, and up?)");
    ::close(fd_);
    throw err;
  }
}

SocketCan::~SocketCan() {
  if (fd_ >= 0) ::close(fd_);
}

bool SocketCan::read(CanFrame& frame, int timeout_ms) {
  pollfd p{fd_, POLLIN, 0};
  const int r = ::poll(&p, 1, timeout_ms);
  if (r == 0) return false;
  if (r < 0) {
    if (errno == EINTR) return false;
    throw sys_error(interface_, "poll failed");
  }
  canfd_frame raw{};
  const ssize_t n = ::read(fd_, &raw, sizeof(raw));
  if (n < 0) {
    if (errno == EINTR || errno == EAGAIN) return false;
    throw sys_error(interface_, "read failed");
  }
  if (n != static_cast<ssize_t>(CAN_MTU) && n != static_cast<ssize_t>(CANFD_MTU)) {
    throw std::runtime_error("CAN interface '" + interface_ + "': short read of " + std::to_string(n) + " bytes");
  }
  frame = CanFrame{};
  frame.stamp = std::chrono::time_point_cast<Micros>(std::chrono::system_clock::now());
  frame.extended = (raw.can_id & CAN_EFF_FLAG) != 0;
  frame.remote = (raw.can_id & CAN_RTR_FLAG) != 0;
  frame.error = (raw.can_id & CAN_ERR_FLAG) != 0;
  frame.fd = n == static_cast<ssize_t>(CANFD_MTU);
  frame.id = raw.can_id & (frame.extended || frame.error ? CAN_EFF_MASK : CAN_SFF_MASK);
  frame.len = std::min<std::uint8_t>(raw.len, frame.fd ? 64 : 8);
  std::memcpy(frame.data.data(), raw.data, frame.len);
  if (!frame.fd && frame.len == 8) {
    // A classic frame's raw DLC 9..15 (interfaces in CAN_CTRLMODE_CC_LEN8_DLC), where can_frame
    // keeps it: recorded as candump's "_X" suffix.
    std::uint8_t dlc = 0;
    std::memcpy(&dlc, reinterpret_cast<const unsigned char*>(&raw) + offsetof(can_frame, len8_dlc), 1);
    if (dlc > 8 && dlc <= 15) frame.len8_dlc = dlc;
  }
  return true;
}

bool SocketCan::write(const CanFrame& frame) {
  can_frame raw{};
  raw.can_id = frame.id | (frame.extended ? CAN_EFF_FLAG : 0U) | (frame.remote ? CAN_RTR_FLAG : 0U);
  raw.can_dlc = std::min<std::uint8_t>(frame.len, 8);
  std::memcpy(raw.data, frame.data.data(), raw.can_dlc);
  return ::write(fd_, &raw, sizeof(raw)) == static_cast<ssize_t>(sizeof(raw));
}

SocketCanDriver::SocketCanDriver(CanConfig config, Publisher<Odometry>* odometry)
    : config_(std::move(config)), handler_(config_, odometry, "can:" + config_.interface) {}

SocketCanDriver::~SocketCanDriver() { stop(); }

void SocketCanDriver::start() {
  socket_ = std::make_unique<SocketCan>(config_.interface);
  handler_.set_sender([this](const CanFrame& f) { return socket_->write(f); });
  thread_ = std::jthread([this](const std::stop_token& st) { run(st); });
}

void SocketCanDriver::stop() {
  if (thread_.joinable()) {
    thread_.request_stop();
    thread_.join();
  }
}

void SocketCanDriver::run(const std::stop_token& stop) {
  spdlog::info("can:{}: reading", config_.interface);
  CanFrame frame;
  while (!stop.stop_requested()) {
    try {
      if (socket_->read(frame, 100)) {
        if (tap_) tap_(frame);
        handler_.handle(frame);
      }
    } catch (const std::exception& e) {
      read_errors_.fetch_add(1);
      spdlog::error("{} (retrying in 1 s)", e.what());
      for (int i = 0; i < 10 && !stop.stop_requested(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  }
}

}  // namespace evigrid::drivers::can
