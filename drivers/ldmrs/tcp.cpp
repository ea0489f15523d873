// POSIX TCP helpers for the LD-MRS driver and emulator (see tcp.hpp).
#include "drivers/ldmrs/tcp.hpp"

#include <fmt/format.h>

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace evigrid::drivers::ldmrs {

namespace {

void set_options(int fd) {
  const int flags = ::fcntl(fd, F_GETFL, 0);
  ::fcntl(fd, F_SETFL, flags | O_NONBLOCK);
  const int one = 1;
  ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
}

int poll_one(int fd, short events, std::chrono::milliseconds timeout) {
  pollfd p{fd, events, 0};
  for (;;) {
    const int r = ::poll(&p, 1, static_cast<int>(timeout.count()));
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) return r;
    return (p.revents & (POLLERR | POLLNVAL)) != 0 && (p.revents & events) == 0 ? -1 : 1;
  }
}

bool resolve(const std::string& host, std::uint16_t port, sockaddr_in& out) {
  std::memset(&out, 0, sizeof out);
  out.sin_family = AF_INET;
  out.sin_port = htons(port);
  if (::inet_pton(AF_INET, host.c_str(), &out.sin_addr) == 1) return true;
  addrinfo hints{};
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* res = nullptr;
  if (::getaddrinfo(host.c_str(), nullptr, &hints, &res) != 0 || res == nullptr) return false;
  out.sin_addr = reinterpret_cast<sockaddr_in*>(res->ai_addr)->sin_addr;
  ::freeaddrinfo(res);
  return true;
}

}  // namespace

void Socket::close() {
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
  }
}

Socket connect_tcp(const std::string& host, std::uint16_t port, std::chrono::milliseconds timeout,
                   std::string& error) {
  sockaddr_in addr{};
  if (!resolve(host, port, addr)) {
    error = "cannot resolve host '" + host + "'";
    return {};
  }
  Socket s(::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0));
  if (!s.valid()) {
    error = std::string("socket: ") + std::strerror(errno);
    return {};
  }
  set_options(s.fd());
  if (::connect(s.fd(), reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    if (errno != EINPROGRESS) {
      error = std::string("connect: ") + std::strerror(errno);
      return {};
    }
    if (poll_one(s.fd(), POLLOUT, timeout) <= 0) {
      error = fmt::format("connect: no answer within {:g} s", static_cast<double>(timeout.count()) / 1000.0);
      return {};
    }
    int err = 0;
    socklen_t len = sizeof err;
    ::getsockopt(s.fd(), SOL_SOCKET, SO_ERROR, &err, &len);
    if (err != 0) {
      error = std::string("connect: ") + std::strerror(err);
      return {};
    }
  }
  return s;
}

Socket listen_tcp(const std::string& bind_address, std::uint16_t port, std::uint16_t& bound_port) {
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(port);
  if (::inet_pton(AF_INET, bind_address.c_str(), &addr.sin_addr) != 1) {
    throw std::runtime_error("not an IPv4 address: '" + bind_address + "'");
  }
  Socket s(::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0));
  if (!s.valid()) throw std::runtime_error(std::string("socket: ") + std::strerror(errno));
  const int one = 1;
  ::setsockopt(s.fd(), SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  if (::bind(s.fd(), reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 || ::listen(s.fd(), 4) != 0) {
    throw std::runtime_error("cannot listen on " + bind_address + ":" + std::to_string(port) + ": " +
                             std::strerror(errno));
  }
  socklen_t len = sizeof addr;
  ::getsockname(s.fd(), reinterpret_cast<sockaddr*>(&addr), &len);
  bound_port = ntohs(addr.sin_port);
  set_options(s.fd());
  return s;
}

Socket accept_tcp(const Socket& listener, std::chrono::milliseconds timeout) {
  if (poll_one(listener.fd(), POLLIN, timeout) <= 0) return {};
  Socket s(::accept4(listener.fd(), nullptr, nullptr, SOCK_CLOEXEC));
  if (s.valid()) set_options(s.fd());
  return s;
}

IoResult wait_readable(const Socket& s, std::chrono::milliseconds timeout) {
  const int r = poll_one(s.fd(), POLLIN, timeout);
  return r > 0 ? IoResult::kOk : r == 0 ? IoResult::kTimeout : IoResult::kError;
}

IoResult read_some(const Socket& s, std::span<std::uint8_t> buf, std::size_t& n) {
  n = 0;
  for (;;) {
    const ssize_t r = ::recv(s.fd(), buf.data(), buf.size(), 0);
    if (r > 0) {
      n = static_cast<std::size_t>(r);
      return IoResult::kOk;
    }
    if (r == 0) return IoResult::kClosed;
    if (errno == EINTR) continue;
    if (errno == EAGAIN || errno == EWOULDBLOCK) return IoResult::kTimeout;
    return errno == ECONNRESET ? IoResult::kClosed : IoResult::kError;
  }
}

IoResult write_all(const Socket& s, std::span<const std::uint8_t> bytes, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t r = ::send(s.fd(), bytes.data() + done, bytes.size() - done, MSG_NOSIGNAL);
    if (r > 0) {
      done += static_cast<std::size_t>(r);
      continue;
    }
    if (r < 0 && errno == EINTR) continue;
    if (r < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
      if (left.count() <= 0) return IoResult::kTimeout;
      if (poll_one(s.fd(), POLLOUT, left) < 0) return IoResult::kError;
      continue;
    }
    return (errno == EPIPE || errno == ECONNRESET) ? IoResult::kClosed : IoResult::kError;
  }
  return IoResult::kOk;
}

}  // namespace evigrid::drivers::ldmrs
