// LD-MRS emulator (see ldmrs_emulator.hpp): one thread accepting one client at a time, answering
// commands and streaming scans with the planned faults.
#include "tools/emulator/ldmrs_emulator.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <spdlog/spdlog.h>

namespace evigrid::emulator {

namespace ld = drivers::ldmrs;
using std::chrono::milliseconds;
using SteadyClock = std::chrono::steady_clock;

namespace {

constexpr milliseconds kWriteTimeout{2000};

std::map<std::uint16_t, std::uint32_t> default_parameters() {
  return {
      {ld::param::kDataOutputFlags, 0xFFEE},
      {ld::param::kStartAngle, ld::param_from_int16(1600)},
      {ld::param::kEndAngle, ld::param_from_int16(-1920)},
      {ld::param::kScanFrequency, ld::kFrequency12_5Hz},
      {ld::param::kSyncAngleOffset, 0},
      {ld::param::kResolutionType, 1},
      {ld::param::kTicksPerRotation, ld::kTicksPerRotation},
      {ld::param::kBeamTilt, 0},
      {0x1200, 0}, {0x1201, 0}, {0x1202, 0}, {0x1203, 0}, {0x1204, 0}, {0x1205, 0},
      // 0x1109 (upside down) is absent, as on older LD-MRS400001 firmware (§13.10).
  };
}

/// Junk that can never contain a magic word (no 0xAF), from a fixed LCG.
void append_garbage(std::vector<std::uint8_t>& out, std::size_t n, std::uint64_t seed) {
  std::uint64_t x = seed * 6364136223846793005ULL + 1442695040888963407ULL;
  for (std::size_t i = 0; i < n; ++i) {
    x = x * 6364136223846793005ULL + 1442695040888963407ULL;
    auto b = static_cast<std::uint8_t>(x >> 56);
    if (b == 0xAF) b = 0x5A;
    out.push_back(b);
  }
}

}  // namespace

LdmrsEmulator::LdmrsEmulator(EmulatorOptions options)
    : options_(std::move(options)), source_(make_scan_source(options_.scene, options_.log_dir)) {
  params_ = default_parameters();
  for (const auto& [k, v] : options_.parameters) params_[k] = v;
  clock_offset_us_.store(options_.sensor_clock_offset_us);
}

LdmrsEmulator::~LdmrsEmulator() { stop(); }

void LdmrsEmulator::start() {
  if (thread_.joinable()) return;
  listener_ = ld::listen_tcp(options_.bind_address, options_.port, port_);
  thread_ = std::jthread([this](std::stop_token st) { run(st); });
}

void LdmrsEmulator::stop() {
  if (thread_.joinable()) {
    thread_.request_stop();
    thread_.join();
  }
  listener_.close();
}

std::vector<std::uint16_t> LdmrsEmulator::commands() const {
  std::lock_guard lock(mutex_);
  return commands_;
}

std::vector<std::pair<std::uint16_t, std::uint32_t>> LdmrsEmulator::parameter_writes() const {
  std::lock_guard lock(mutex_);
  return param_writes_;
}

std::uint32_t LdmrsEmulator::parameter(std::uint16_t index) const {
  std::lock_guard lock(mutex_);
  const auto it = params_.find(index);
  return it == params_.end() ? 0 : it->second;
}

Timestamp LdmrsEmulator::sensor_now() const {
  return std::chrono::time_point_cast<Micros>(std::chrono::system_clock::now()) + Micros{clock_offset_us_.load()};
}

void LdmrsEmulator::scan_points(std::uint64_t k, std::vector<ld::WirePoint>& out) const {
  std::lock_guard lock(mutex_);
  const auto start = ld::int16_from_param(params_.at(ld::param::kStartAngle));
  const auto end = ld::int16_from_param(params_.at(ld::param::kEndAngle));
  // Constant resolution: 0.25 deg at 12.5 and 25 Hz, 0.5 deg at 50 Hz (§1).
  const int step = params_.at(ld::param::kScanFrequency) == ld::kFrequency50Hz ? 16 : 8;
  source_->scan(k - 1, start, end, step, out);
}

bool LdmrsEmulator::set_parameter(std::uint16_t index, std::uint32_t value) {
  // Caller holds mutex_. The sensor's checks (§10.4, §13.11, §13.16).
  const auto it = params_.find(index);
  if (it == params_.end() || index == ld::param::kTicksPerRotation) return false;
  switch (index) {
    case ld::param::kStartAngle: {
      const int v = ld::int16_from_param(value);
      if (v > 1600 || v < -1919 || v <= ld::int16_from_param(params_[ld::param::kEndAngle])) return false;
      break;
    }
    case ld::param::kEndAngle: {
      const int v = ld::int16_from_param(value);
      if (v > 1599 || v < -1920 || v >= ld::int16_from_param(params_[ld::param::kStartAngle])) return false;
      break;
    }
    case ld::param::kScanFrequency:
      if (value != ld::kFrequency12_5Hz && value != ld::kFrequency25Hz && value != ld::kFrequency50Hz) return false;
      break;
    case ld::param::kDataOutputFlags:
      if ((value & 0xFFFFU) == 0xFFFFU) return false;
      break;
    default:
      break;
  }
  it->second = value;
  return true;
}

void LdmrsEmulator::handle_command(const ld::DecodedCommand& c, std::vector<std::uint8_t>& out) {
  std::lock_guard lock(mutex_);
  commands_.push_back(c.id);
  bool ok = true;
  switch (c.id) {
    case ld::command::kReset:
      measuring_.store(false);
      return;  // no reply (§10.1)
    case ld::command::kGetStatus: {
      ld::StatusReply s;
      s.firmware_version = 0x3035;
      s.fpga_version = 0x9604;
      s.scanner_status = measuring_.load() ? 0x002B : 0x0000;
      s.temperature_raw = measuring_.load() ? 0xFFFF : 500;  // invalid while measuring (§13.17)
      s.serial0 = 0x0740;
      s.serial1 = 42;
      s.fpga_date = {0x2015, 0x0114, 0x1200};
      s.dsp_date = {0x2015, 0x0114, 0x1200};
      const auto data = ld::encode_status_reply(s);
      ld::encode_reply(c.id, false, data, out);
      return;
    }
    case ld::command::kGetParameter: {
      const auto it = params_.find(c.index);
      if (it == params_.end()) break;
      // Fault: the reply names the next parameter (a confused firmware, a stale reply).
      const auto named = static_cast<std::uint16_t>(options_.faults.wrong_parameter_index ? c.index + 1 : c.index);
      const auto data = ld::encode_parameter_reply({named, it->second});
      ld::encode_reply(c.id, false, data, out);
      return;
    }
    case ld::command::kSetParameter:
      param_writes_.emplace_back(c.index, c.value);
      ok = set_parameter(c.index, c.value);
      break;
    case ld::command::kStartMeasure:
      measuring_.store(true);
      break;
    case ld::command::kStopMeasure:
      measuring_.store(false);
      break;
    case ld::command::kSetNtpSeconds:
      pending_ntp_seconds_ = c.value;
      break;
    case ld::command::kSetNtpFraction: {
      // The time is applied when the fraction arrives (§10.2).
      const Timestamp set = ld::to_timestamp(ld::Ntp64{pending_ntp_seconds_, c.value});
      const auto host = std::chrono::time_point_cast<Micros>(std::chrono::system_clock::now());
      clock_offset_us_.store((set - host).count());
      break;
    }
    case ld::command::kSaveConfig:
    case ld::command::kResetDefaults:
      break;
    default:
      ok = false;
      break;
  }
  if (c.id == ld::command::kGetParameter) ok = false;  // only reached for an unknown index
  ld::encode_reply(c.id, !ok, {}, out);
}

void LdmrsEmulator::run(const std::stop_token& st) {
  while (!st.stop_requested()) {
    ld::Socket conn = ld::accept_tcp(listener_, milliseconds{50});
    if (!conn.valid()) continue;
    connections_.fetch_add(1);
    serve(st, conn);
  }
}

void LdmrsEmulator::serve(const std::stop_token& st, const ld::Socket& conn) {
  ld::StreamDecoder decoder(4096);
  std::vector<std::uint8_t> out;
  std::vector<ld::WirePoint> points;
  std::uint64_t scans_on_connection = 0;
  auto next_scan = SteadyClock::now();
  const FaultPlan& f = options_.faults;
  auto hits = [](int every, std::uint64_t k) { return every > 0 && k % static_cast<std::uint64_t>(every) == 0; };
  auto send = [&](std::span<const std::uint8_t> bytes) {
    writes_.fetch_add(1);
    return ld::write_all(conn, bytes, kWriteTimeout) == ld::IoResult::kOk;
  };

  while (!st.stop_requested()) {
    // Wait for commands until the next scan is due (or 50 ms when idle).
    milliseconds wait{50};
    if (measuring_.load()) {
      wait = std::clamp(std::chrono::duration_cast<milliseconds>(next_scan - SteadyClock::now()), milliseconds{0},
                        milliseconds{50});
    }
    const ld::IoResult w = ld::wait_readable(conn, wait);
    if (w == ld::IoResult::kError) return;
    if (w == ld::IoResult::kOk) {
      auto room = decoder.prepare(4096);
      std::size_t n = 0;
      const ld::IoResult r = ld::read_some(conn, room, n);
      if (r == ld::IoResult::kClosed || r == ld::IoResult::kError) return;
      decoder.commit(n);
      out.clear();
      ld::Frame frame;
      while (decoder.next(frame)) {
        if (frame.header.data_type != ld::data_type::kCommand) continue;
        if (auto c = ld::decode_command(frame.payload)) handle_command(*c, out);
      }
      if (!out.empty() && !send(out)) return;
    }
    if (!measuring_.load() || SteadyClock::now() < next_scan) continue;
    if (options_.scan_limit > 0 && scans_sent_.load() >= options_.scan_limit) {
      next_scan = SteadyClock::now() + milliseconds{50};
      continue;
    }
    std::uint32_t flags = 0;
    std::uint32_t freq = 0;
    std::int16_t start = 0;
    std::int16_t end = 0;
    {
      std::lock_guard lock(mutex_);
      flags = params_[ld::param::kDataOutputFlags];
      freq = params_[ld::param::kScanFrequency];
      start = ld::int16_from_param(params_[ld::param::kStartAngle]);
      end = ld::int16_from_param(params_[ld::param::kEndAngle]);
    }
    const double rate = options_.rate_hz > 0 ? options_.rate_hz : static_cast<double>(freq) / 256.0;
    const auto period = std::chrono::duration_cast<SteadyClock::duration>(std::chrono::duration<double>(1.0 / rate));
    next_scan += period;
    if (next_scan < SteadyClock::now()) next_scan = SteadyClock::now() + period;  // fell behind: no burst
    if ((flags & ld::kOutputScanBit) != 0) continue;  // scans disabled (inverted logic)

    const std::uint64_t k = scans_sent_.fetch_add(1) + 1;
    ++scans_on_connection;
    scan_points(k, points);
    ld::ScanHeader h;
    h.scan_number = static_cast<std::uint16_t>(k);
    h.scanner_status = 0x0028;  // frequency reached, sync ok
    // Sweep time: the field of view's share of one mirror turn (§6.5 inference).
    const double sweep_s = (1.0 / (static_cast<double>(freq) / 256.0)) * static_cast<double>(start - end) / 11520.0;
    const Timestamp t_end = sensor_now();
    h.end_time = ld::to_ntp(t_end);
    h.start_time = ld::to_ntp(t_end - seconds_to_micros(sweep_s));
    h.start_angle_ticks = start;
    h.end_angle_ticks = end;
    if (hits(f.bad_ticks_every, k)) h.ticks_per_rotation = 1;
    if (hits(f.bad_start_time_every, k)) h.start_time = ld::Ntp64{};  // 1900: a corrupt field
    out.clear();
    if (hits(f.garbage_every, k)) append_garbage(out, f.garbage_bytes, k);
    const std::size_t msg_at = out.size();
    ld::encode_scan(h, points, h.end_time, out);
    if (hits(f.bad_size_every, k)) {
      std::uint8_t* s = out.data() + msg_at + 8;
      const std::uint32_t size = ((std::uint32_t{s[0]} << 24) | (std::uint32_t{s[1]} << 16) | (std::uint32_t{s[2]} << 8) | s[3]) + 10;
      s[0] = static_cast<std::uint8_t>(size >> 24);
      s[1] = static_cast<std::uint8_t>(size >> 16);
      s[2] = static_cast<std::uint8_t>(size >> 8);
      s[3] = static_cast<std::uint8_t>(size);
    }
    if (hits(f.split_every, k)) {
      const std::size_t chunk = std::max<std::size_t>(f.split_bytes, 1);
      for (std::size_t at = 0; at < out.size(); at += chunk) {
        if (!send(std::span<const std::uint8_t>(out).subspan(at, std::min(chunk, out.size() - at)))) return;
      }
    } else if (!send(out)) {
      return;
    }
    if (hits(f.error_every, k) && (flags & ld::kOutputErrorBit) == 0) {
      out.clear();
      ld::encode_error_warning(f.error_bits, ld::to_ntp(sensor_now()), out);
      if (!send(out)) return;
      errors_sent_.fetch_add(1);
    }
    if (hits(f.unknown_every, k)) {
      // A type the driver does not decode (§13.4): it must be skipped by its size.
      out.assign(ld::kHeaderSize + 46, 0);
      ld::MessageHeader vh;
      vh.size = 46;
      vh.data_type = ld::data_type::kVehicleState;
      ld::write_header(out.data(), vh);
      if (!send(out)) return;
    }
    if (f.drop_after > 0 && scans_on_connection == static_cast<std::uint64_t>(f.drop_after) &&
        drops_done_.load() < static_cast<std::uint64_t>(std::max(f.drop_count, 0))) {
      drops_done_.fetch_add(1);
      spdlog::info("ldmrs emulator: dropping the connection after {} scans (fault)", scans_on_connection);
      return;
    }
  }
}

}  // namespace evigrid::emulator
