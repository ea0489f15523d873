// Minimal blocking-with-timeout TCP over POSIX sockets for the LD-MRS driver and its emulator:
// an owning socket, connect with a timeout, listen on an address (port 0: ephemeral), poll-based
// reads and writes. Errors are returned (never thrown) so the driver loop can count and retry.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

namespace evigrid::drivers::ldmrs {

/// Owns a socket file descriptor.
class Socket {
 public:
  Socket() = default;
  explicit Socket(int fd) : fd_(fd) {}
  ~Socket() { close(); }
  Socket(Socket&& o) noexcept : fd_(o.release()) {}
  Socket& operator=(Socket&& o) noexcept {
    if (this != &o) {
      close();
      fd_ = o.release();
    }
    return *this;
  }
  Socket(const Socket&) = delete;
  Socket& operator=(const Socket&) = delete;

  [[nodiscard]] bool valid() const { return fd_ >= 0; }
  [[nodiscard]] int fd() const { return fd_; }
  int release() {
    const int f = fd_;
    fd_ = -1;
    return f;
  }
  void close();

 private:
  int fd_ = -1;
};

enum class IoResult { kOk, kTimeout, kClosed, kError };

/// Connects to host:port (IPv4 address or name) within `timeout`. On failure an invalid socket and
/// `error` says why. The socket is non-blocking with TCP_NODELAY.
Socket connect_tcp(const std::string& host, std::uint16_t port, std::chrono::milliseconds timeout,
                   std::string& error);
/// Listens on bind_address:port (0: ephemeral) with SO_REUSEADDR; `bound_port` gets the real port.
/// Throws std::runtime_error naming the address when it cannot.
Socket listen_tcp(const std::string& bind_address, std::uint16_t port, std::uint16_t& bound_port);
/// Accepts one connection within `timeout` (invalid socket on timeout). Non-blocking, TCP_NODELAY.
Socket accept_tcp(const Socket& listener, std::chrono::milliseconds timeout);
/// Waits until readable: kOk, kTimeout or kError (kClosed is reported by read_some).
IoResult wait_readable(const Socket& s, std::chrono::milliseconds timeout);
/// Reads what is available (at least 1 byte unless closed/error); `n` gets the count.
IoResult read_some(const Socket& s, std::span<std::uint8_t> buf, std::size_t& n);
/// Writes all bytes, waiting up to `timeout` in all.
IoResult write_all(const Socket& s, std::span<const std::uint8_t> bytes, std::chrono::milliseconds timeout);

}  // namespace evigrid::drivers::ldmrs
