// candump -l log parsing.
#include "drivers/can/candump_log.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <fstream>
#include <limits>
#include <stdexcept>

#include <spdlog/spdlog.h>

#include "drivers/can/frame_handler.hpp"
#include "drivers/common/text_fields.hpp"
#include "evigrid/publisher.hpp"

namespace evigrid::drivers::can {

namespace {

constexpr std::uint32_t kCanErrFlag = 0x20000000U;

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

bool fail(std::string* error, const std::string& what) {
  if (error != nullptr) *error = what;
  return false;
}

bool parse_stamp(std::string_view s, Timestamp& out, std::string* error) {
  // "(SECONDS.MICROS)"
  if (s.size() < 3 || s.front() != '(' || s.back() != ')') return fail(error, "timestamp must be (seconds.micros)");
  s = s.substr(1, s.size() - 2);
  const auto dot = s.find('.');
  if (dot == std::string_view::npos) return fail(error, "timestamp has no fractional part");
  std::int64_t sec = 0;
  auto r = std::from_chars(s.data(), s.data() + dot, sec);
  if (r.ec != std::errc{} || r.ptr != s.data() + dot || sec < 0) return fail(error, "bad timestamp seconds");
  // Microseconds since the epoch must fit the 64-bit stamp (seconds up to ~9.2e12, the year 292277).
  if (sec > (std::numeric_limits<std::int64_t>::max() - 999999) / 1000000) {
    return fail(error, "timestamp seconds out of range");
  }
  std::string_view frac = s.substr(dot + 1);
  if (frac.empty() || frac.size() > 9) return fail(error, "bad timestamp fraction");
  std::int64_t micros = 0;
  int digits = 0;
  for (char c : frac) {
    if (c < '0' || c > '9') return fail(error, "bad timestamp fraction");
    if (digits < 6) {
      micros = micros * 10 + (c - '0');
      ++digits;
    }
  }
  for (; digits < 6; ++digits) micros *= 10;
  out = from_micros(sec * 1000000 + micros);
  return true;
}

bool parse_frame(std::string_view s, CanFrame& f, std::string* error) {
  const auto hash = s.find('#');
  if (hash == std::string_view::npos) return fail(error, "frame has no '#'");
  const std::string_view id = s.substr(0, hash);
  if (id.size() != 3 && id.size() != 8) return fail(error, "identifier must have 3 or 8 hex digits");
  std::uint32_t v = 0;
  for (char c : id) {
    const int h = hex_value(c);
    if (h < 0) return fail(error, "identifier is not hexadecimal");
    v = (v << 4) | static_cast<std::uint32_t>(h);
  }
  f.extended = id.size() == 8;
  // candump writes an extended id as its 29 bits and the error flag (can_id & (CAN_ERR_MASK |
  // CAN_ERR_FLAG)); bits 30-31 (RTR, EFF) are never in the digits, so such an id is not a frame.
  if (f.extended && (v & ~(0x1FFFFFFFU | kCanErrFlag)) != 0) {
    return fail(error, "extended identifier has bit 30 or 31 set (candump writes 29 bits and the error flag)");
  }
  f.error = f.extended && (v & kCanErrFlag) != 0;
  f.id = f.extended ? (v & 0x1FFFFFFFU) : v;
  if (!f.extended && f.id > 0x7FF) return fail(error, "standard identifier above 0x7FF");
  std::string_view data = s.substr(hash + 1);
  std::size_t max_len = 8;
  if (!data.empty() && data.front() == '#') {  // CAN FD: "##<flags><data>"
    f.fd = true;
    max_len = 64;
    if (data.size() < 2 || hex_value(data[1]) < 0) return fail(error, "CAN FD frame needs a flags digit");
    data = data.substr(2);
  } else if (!data.empty() && (data.front() == 'R' || data.front() == 'r')) {
    f.remote = true;
    f.len = 0;
    if (data.size() == 2 && data[1] >= '0' && data[1] <= '8') f.len = static_cast<std::uint8_t>(data[1] - '0');
    else if (data.size() != 1) return fail(error, "bad remote frame length");
    return true;
  }
  // candump writes a classic 8-byte frame's raw DLC 9..15 after the data: "123#0011223344556677_A".
  if (!f.fd && data.size() == 18 && data[16] == '_') {
    const int dlc = hex_value(data[17]);
    if (dlc < 9) return fail(error, "DLC after '_' must be a hex digit 9..F");
    f.len8_dlc = static_cast<std::uint8_t>(dlc);
    data = data.substr(0, 16);
  }
  if (data.size() % 2 != 0) return fail(error, "odd number of data hex digits");
  if (data.size() / 2 > max_len) return fail(error, "too many data bytes");
  f.len = static_cast<std::uint8_t>(data.size() / 2);
  // A CAN FD frame carries 0..8, 12, 16, 20, 24, 32, 48 or 64 bytes: no DLC codes another length.
  if (f.fd && f.len > 8 && f.len != 12 && f.len != 16 && f.len != 20 && f.len != 24 && f.len != 32 &&
      f.len != 48 && f.len != 64) {
    return fail(error, "CAN FD frame of " + std::to_string(f.len) + " bytes: not a CAN FD length");
  }
  for (std::size_t i = 0; i < f.len; ++i) {
    const int hi = hex_value(data[2 * i]);
    const int lo = hex_value(data[2 * i + 1]);
    if (hi < 0 || lo < 0) return fail(error, "data is not hexadecimal");
    f.data[i] = static_cast<std::uint8_t>((hi << 4) | lo);
  }
  return true;
}

}  // namespace

std::optional<CanFrame> parse_candump_line(std::string_view line, std::string* error) {
  const auto fields = split_blank(line);
  // Some candump versions append a trailing flag field (e.g. " T" / " R"); accept and ignore it.
  if (fields.size() < 3 || fields.size() > 4) {
    fail(error, "expected '(seconds.micros) interface id#data'");
    return std::nullopt;
  }
  CanFrame f;
  if (!parse_stamp(fields[0], f.stamp, error)) return std::nullopt;
  if (!parse_frame(fields[2], f, error)) return std::nullopt;
  return f;
}

std::string format_candump_line(const CanFrame& frame, const std::string& interface) {
  const std::int64_t us = to_micros(frame.stamp);
  std::string id = frame.extended || frame.error
                       ? fmt::format("{:08X}", frame.id | (frame.error ? kCanErrFlag : 0U))
                       : fmt::format("{:03X}", frame.id);
  std::string data;
  if (frame.remote) {
    // candump writes a remote frame's requested length after the R when it is not 0 ("123#R6").
    data = frame.len > 0 && frame.len <= 8 ? fmt::format("R{}", frame.len) : "R";
  } else {
    if (frame.fd) data = "#0";
    for (std::size_t i = 0; i < frame.len; ++i) data += fmt::format("{:02X}", frame.data[i]);
    if (!frame.fd && frame.len == 8 && frame.len8_dlc > 8 && frame.len8_dlc <= 15) {
      data += fmt::format("_{:X}", frame.len8_dlc);
    }
  }
  return fmt::format("({}.{:06d}) {} {}#{}", us / 1000000, us % 1000000, interface, id, data);
}

CandumpStats read_candump_log(const std::filesystem::path& file, const std::string& interface,
                              const std::function<void(const CanFrame&)>& on_frame) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error(file.string() + ": cannot open candump log");
  CandumpStats stats;
  std::string line;
  std::optional<Timestamp> previous;
  // Each malformed line is counted; the first kLoggedMalformed are logged one by one (a file of
  // garbage must not flood the log), the rest in one line at the end.
  constexpr std::uint64_t kLoggedMalformed = 20;
  std::string first_error;
  while (std::getline(in, line)) {
    ++stats.lines;
    if (line.empty() || line.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::string error;
    auto frame = parse_candump_line(line, &error);
    if (!frame) {
      if (stats.malformed == 0) first_error = fmt::format("line {}: {}", stats.lines, error);
      if (++stats.malformed <= kLoggedMalformed) {
        spdlog::warn("{}:{}: skipped malformed candump line: {}", file.string(), stats.lines, error);
      }
      continue;
    }
    if (!interface.empty()) {
      const auto fields = split_blank(line);
      if (fields[1] != interface) {
        ++stats.other_interface;
        continue;
      }
    }
    if (previous && frame->stamp < *previous) {
      ++stats.non_monotonic;
      spdlog::warn("{}:{}: timestamp goes backwards", file.string(), stats.lines);
    }
    previous = frame->stamp;
    ++stats.frames;
    on_frame(*frame);
  }
  if (in.bad()) throw std::runtime_error(file.string() + ": read error after line " + std::to_string(stats.lines));
  if (stats.malformed > kLoggedMalformed) {
    spdlog::warn("{}: {} malformed lines skipped in all ({} logged above)", file.string(), stats.malformed,
                 kLoggedMalformed);
  }
  // Not one line parsed: this is not a candump -l log (another format, or a damaged file), and
  // an odometry stream read from it would silently be empty.
  if (stats.malformed > 0 && stats.frames == 0 && stats.other_interface == 0) {
    throw std::runtime_error(file.string() + ": no line is a candump -l frame (" + std::to_string(stats.malformed) +
                             " malformed; first at " + first_error + ")");
  }
  return stats;
}

CandumpWriter::CandumpWriter(const std::filesystem::path& file, std::string interface, std::uint32_t flush_every)
    : file_(file), interface_(std::move(interface)), flush_every_(std::max<std::uint32_t>(1, flush_every)) {
  std::error_code ec;
  if (file_.has_parent_path()) std::filesystem::create_directories(file_.parent_path(), ec);
  out_.open(file_, std::ios::out | std::ios::trunc);
  if (!out_) {
    throw std::runtime_error(file_.string() + ": cannot create the candump log (" + std::strerror(errno) + ")");
  }
}

void CandumpWriter::fail(const char* what) {
  if (!error_) error_ = file_.string() + ": " + what + " (" + std::strerror(errno) + ")";
}

bool CandumpWriter::write(const CanFrame& frame) {
  if (error_) {
    ++lost_;
    return false;
  }
  out_ << format_candump_line(frame, interface_) << '\n';
  ++written_;
  if (written_ % flush_every_ == 0) out_.flush();
  if (!out_) {
    fail("write failed");
    ++lost_;
    return false;
  }
  return true;
}

bool CandumpWriter::close() {
  if (!out_.is_open()) return !error_;
  out_.flush();
  if (!out_) fail("write failed");
  out_.close();
  if (out_.fail() && !error_) fail("close failed");
  return !error_;
}

CandumpOdometry odometry_from_candump(const std::filesystem::path& file, const CanConfig& config) {
  RecordingPublisher<Odometry> pub;
  CanFrameHandler handler(config, &pub, "candump:" + file.filename().string());
  CandumpOdometry out;
  out.stats = read_candump_log(file, "", [&](const CanFrame& f) { handler.handle(f); });
  out.odometry.reserve(pub.size());
  for (const auto& m : pub.messages()) out.odometry.push_back(*m);
  return out;
}

}  // namespace evigrid::drivers::can
