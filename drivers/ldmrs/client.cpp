// LD-MRS driver thread (see client.hpp). One Session per TCP connection: start-up sequence, then the
// receive loop; the outer loop reconnects with exponential backoff.
#include "drivers/ldmrs/client.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <utility>

#include <spdlog/spdlog.h>

#include "drivers/ldmrs/tcp.hpp"
#include "drivers/ldmrs/time_mapper.hpp"

namespace evigrid::drivers::ldmrs {

using std::chrono::milliseconds;
using SteadyClock = std::chrono::steady_clock;

namespace {

milliseconds to_ms(double s) { return milliseconds{static_cast<std::int64_t>(std::max(0.0, s) * 1000.0 + 0.5)}; }

std::int16_t even_ticks(double deg, int lo, int hi, int inward) {
  int t = static_cast<int>(std::lround(deg * 32.0));
  t = std::clamp(t, lo, hi);
  if (t % 2 != 0) t += inward;  // even tick values avoid a firmware bug (§13.11)
  return static_cast<std::int16_t>(t);
}

}  // namespace

std::int16_t start_angle_ticks(double deg) { return even_ticks(deg, -1918, 1600, -1); }
std::int16_t end_angle_ticks(double deg) { return even_ticks(deg, -1920, 1598, +1); }

std::uint16_t frequency_param(double hz) {
  if (std::abs(hz - 12.5) < 1e-6) return kFrequency12_5Hz;
  if (std::abs(hz - 25.0) < 1e-6) return kFrequency25Hz;
  if (std::abs(hz - 50.0) < 1e-6) return kFrequency50Hz;
  return 0;
}

struct LdmrsClient::Atomics {
  std::atomic<std::uint64_t> connects{0};
  std::atomic<std::uint64_t> scans{0};
  std::atomic<std::uint64_t> points{0};
  std::atomic<std::uint64_t> bytes_received{0};
  std::atomic<std::uint64_t> bytes_skipped{0};
  std::atomic<std::uint64_t> scan_gaps{0};
  std::atomic<std::uint64_t> clock_jumps{0};
  RateLimitedCounter reconnects;
  RateLimitedCounter connect_failures;
  RateLimitedCounter connection_drops;
  RateLimitedCounter startup_failures;
  RateLimitedCounter resyncs;  // log limiter for bytes_skipped
  RateLimitedCounter malformed;
  RateLimitedCounter unknown_types;
  RateLimitedCounter error_messages;
  RateLimitedCounter command_failures;
  RateLimitedCounter reply_timeouts;
  RateLimitedCounter unexpected_replies;
  RateLimitedCounter gap_events;
  RateLimitedCounter data_timeouts;
  RateLimitedCounter publisher_refused;
  RateLimitedCounter bad_tick_scale;
  RateLimitedCounter bad_scan_times;
  RateLimitedCounter scans_before_parameters;
  std::array<RateLimitedCounter, kErrorWarningBits> bits;
};

// --- one connection -------------------------------------------------------------------------------

class LdmrsClient::Session {
 public:
  Session(LdmrsClient& c, Socket s, const std::stop_token& st)
      : c_(c),
        a_(*c.c_),
        cfg_(c.config_),
        sock_(std::move(s)),
        st_(st),
        mapper_(static_cast<std::size_t>(std::max(cfg_.time_window_scans, 1)), seconds_to_micros(cfg_.clock_jump_s)),
        source_("ldmrs " + cfg_.host + ":" + std::to_string(cfg_.port)) {
    if (cfg_.mounting.enabled) {
      const MountingConfig& m = cfg_.mounting;
      conv_.mounting = pose_from_xyzrpy(m.x_m, m.y_m, m.z_m, m.roll_rad, m.pitch_rad, m.yaw_rad);
    }
    // Scans can arrive during start-up (a sensor still measuring from before a reconnect). They
    // need the beam tilt and upside-down mode: the ones the last start-up read, or, when this
    // client has never read them, none — such scans are discarded and counted, not converted
    // with a tilt of 0.
    if (c_.last_tilt_) {
      conv_.beam_tilt_rad = c_.last_tilt_->first;
      conv_.upside_down = c_.last_tilt_->second;
    }
    conversion_known_ = !cfg_.read_beam_tilt || c_.last_tilt_.has_value();
  }

  [[nodiscard]] bool stopping() const { return st_.stop_requested() || publisher_closed_; }

  /// §10.6: status, beam tilt / upside down, clock, frequency, angles, output flags, Start Measure.
  bool startup() {
    SensorInfo info;
    auto status = command(encode_get_status());
    if (!status || status->failed) return fail_startup("Get Status");
    if (auto s = decode_status_reply(status->bytes())) {
      info.status = *s;
    } else {
      count_fault(a_.malformed, source_,
                  "Get Status reply of " + std::to_string(status->bytes().size()) + " bytes: sensor status unknown");
    }
    if (cfg_.read_beam_tilt) {
      auto tilt = command(encode_get_parameter(param::kBeamTilt));
      if (!tilt) return fail_startup("Get Parameter beam tilt");
      if (auto p = parameter_reply(*tilt, param::kBeamTilt)) {
        info.beam_tilt_rad = static_cast<double>(int16_from_param(p->value)) * 1e-4;  // 1/10000 rad
      }
      auto upside = command(encode_get_parameter(param::kUpsideDown));
      if (!upside) return fail_startup("Get Parameter upside down");
      // An error reply means old firmware without the parameter (§13.10): not upside down.
      if (auto p = parameter_reply(*upside, param::kUpsideDown)) {
        info.upside_down_supported = true;
        info.upside_down = p->value != 0;
      }
      // From here on, scans (even those dispatched while the next commands wait for replies)
      // convert with what this sensor said.
      conv_.beam_tilt_rad = info.beam_tilt_rad;
      conv_.upside_down = info.upside_down;
      c_.last_tilt_ = std::pair{info.beam_tilt_rad, info.upside_down};
      conversion_known_ = true;
    }
    if (cfg_.sync_clock) {
      const Ntp64 now = to_ntp(c_.clock_());
      if (!checked(encode_set_ntp_seconds(now.seconds), "Set NTP seconds") ||
          !checked(encode_set_ntp_fraction(now.fraction), "Set NTP fraction")) {
        return false;
      }
    }
    if (!checked(encode_set_parameter(param::kScanFrequency, frequency_param(cfg_.scan_frequency_hz)),
                 "Set scan frequency")) {
      return false;
    }
    if (!set_angles(info)) return false;
    const std::uint16_t flags = cfg_.error_output ? kOutputScansAndErrors
                                                  : static_cast<std::uint16_t>(kOutputScansAndErrors | kOutputErrorBit);
    if (!checked(encode_set_parameter(param::kDataOutputFlags, flags), "Set data output flags")) return false;
    if (!checked(encode_start_measure(), "Start Measure")) return false;
    {
      std::lock_guard lock(c_.info_mutex_);
      c_.info_ = info;
    }
    spdlog::info("{}: measuring (firmware {:04x}, FPGA {:04x}, {} Hz, {}..{} ticks)", source_,
                 info.status.firmware_version, info.status.fpga_version, cfg_.scan_frequency_hz,
                 info.start_angle_ticks, info.end_angle_ticks);
    c_.measuring_.store(true);
    return true;
  }

  /// Receives until stopped (true) or the connection fails (false).
  bool stream() {
    last_scan_ = SteadyClock::now();
    const milliseconds data_timeout = to_ms(cfg_.data_timeout_s);
    while (!stopping()) {
      if (!pump(milliseconds{50})) return false;
      if (data_timeout.count() > 0 && SteadyClock::now() - last_scan_ > data_timeout) {
        count_fault(a_.data_timeouts, source_, "no scan data while measuring; reconnecting");
        return false;
      }
    }
    return true;
  }

  /// Stop Measure (§10.6 step 7), best effort.
  void shutdown() {
    if (!sock_.valid()) return;
    auto r = command(encode_stop_measure());
    if (r && !r->failed) spdlog::info("{}: measuring stopped", source_);
  }

 private:
  struct StoredReply {
    bool failed = false;
    std::array<std::uint8_t, kMaxCommandPayloadSize> data{};
    std::size_t size = 0;
    [[nodiscard]] Bytes bytes() const { return {data.data(), size}; }
  };

  bool fail_startup(const char* step) {
    count_fault(a_.startup_failures, source_, std::string("start-up failed at ") + step);
    return false;
  }

  /// A command that must succeed.
  bool checked(const CommandMessage& m, const char* step) {
    auto r = command(m);
    return r && !r->failed ? true : fail_startup(step);
  }

  /// The value of a successful Get Parameter reply for `index`; nullopt for a failed reply (old
  /// firmware), and, counted as malformed, for one that does not decode or names another parameter.
  std::optional<ParameterReply> parameter_reply(const StoredReply& reply, std::uint16_t index) {
    if (reply.failed) return std::nullopt;
    const auto p = decode_parameter_reply(reply.bytes());
    if (!p || p->index != index) {
      count_fault(a_.malformed, source_,
                  fmt::format("Get Parameter 0x{:04X}: reply {}", index,
                              p ? fmt::format("names parameter 0x{:04X}", p->index)
                                : fmt::format("of {} bytes does not decode", reply.bytes().size())));
      return std::nullopt;
    }
    return p;
  }

  /// Moves start and end angle so that start > end holds after each step (§13.11).
  bool set_angles(SensorInfo& info) {
    const std::int16_t start = start_angle_ticks(cfg_.start_angle_deg);
    const std::int16_t end = end_angle_ticks(cfg_.end_angle_deg);
    auto cur_end = command(encode_get_parameter(param::kEndAngle));
    if (!cur_end) return fail_startup("Get Parameter end angle");
    std::int16_t current_end = -1920;
    if (auto p = parameter_reply(*cur_end, param::kEndAngle)) current_end = int16_from_param(p->value);
    const auto set_start = encode_set_parameter(param::kStartAngle, param_from_int16(start));
    const auto set_end = encode_set_parameter(param::kEndAngle, param_from_int16(end));
    // New start above the current end: start first, then end (< new start). Otherwise the window
    // moves down past the current end: end first (it stays below the current start), then start.
    const bool start_first = start > current_end;
    if (!checked(start_first ? set_start : set_end, start_first ? "Set start angle" : "Set end angle")) return false;
    if (!checked(start_first ? set_end : set_start, start_first ? "Set end angle" : "Set start angle")) return false;
    info.start_angle_ticks = start;
    info.end_angle_ticks = end;
    return true;
  }

  /// Sends a command and waits for its reply, handling other traffic meanwhile. nullopt: the
  /// connection failed or no reply came within reply_timeout_s (the session must end).
  std::optional<StoredReply> command(const CommandMessage& m) {
    const milliseconds timeout = to_ms(cfg_.reply_timeout_s);
    if (write_all(sock_, m.span(), timeout) != IoResult::kOk) {
      lost("write failed");
      return std::nullopt;
    }
    waiting_ = true;
    waiting_id_ = m.id;
    got_reply_ = false;
    const auto deadline = SteadyClock::now() + timeout;
    while (!got_reply_) {
      const auto left = std::chrono::duration_cast<milliseconds>(deadline - SteadyClock::now());
      if (left.count() <= 0) {
        waiting_ = false;
        count_fault(a_.reply_timeouts, source_, "no reply to command 0x" + hex(m.id));
        return std::nullopt;
      }
      if (!pump(std::min(left, milliseconds{50}))) {
        waiting_ = false;
        return std::nullopt;
      }
    }
    waiting_ = false;
    if (reply_.failed) count_fault(a_.command_failures, source_, "command 0x" + hex(m.id) + " failed");
    return reply_;
  }

  static std::string hex(std::uint16_t v) {
    char buf[8];
    std::snprintf(buf, sizeof buf, "%04x", v);
    return buf;
  }

  void lost(const char* why) {
    if (sock_.valid()) count_fault(a_.connection_drops, source_, std::string("connection lost: ") + why);
    sock_.close();
  }

  /// Waits up to `wait` for bytes, reads them and dispatches every complete message.
  bool pump(milliseconds wait) {
    if (!sock_.valid()) return false;
    const IoResult w = wait_readable(sock_, wait);
    if (w == IoResult::kTimeout) return true;
    if (w == IoResult::kError) {
      lost("poll error");
      return false;
    }
    auto room = decoder_.prepare(16 * 1024);
    std::size_t n = 0;
    const IoResult r = read_some(sock_, room, n);
    if (r == IoResult::kTimeout) return true;
    if (r != IoResult::kOk) {
      lost(r == IoResult::kClosed ? "closed by the sensor" : "read error");
      return false;
    }
    decoder_.commit(n);
    a_.bytes_received.fetch_add(n, std::memory_order_relaxed);
    Frame f;
    while (decoder_.next(f)) dispatch(f);
    sync_decoder_counts();
    return true;
  }

  void sync_decoder_counts() {
    const std::uint64_t skipped = decoder_.bytes_skipped();
    if (skipped != seen_skipped_) {
      a_.bytes_skipped.fetch_add(skipped - seen_skipped_, std::memory_order_relaxed);
      count_fault(a_.resyncs, source_, "resynchronised on the magic word, " + std::to_string(skipped - seen_skipped_) +
                                           " bytes skipped");
      seen_skipped_ = skipped;
    }
    while (seen_malformed_ < decoder_.malformed()) {
      ++seen_malformed_;
      count_fault(a_.malformed, source_, "message with an implausible size field dropped");
    }
  }

  void dispatch(const Frame& f) {
    switch (f.header.data_type) {
      case data_type::kScan:
        handle_scan(f.payload);
        break;
      case data_type::kErrorWarning:
        if (auto ew = decode_error_warning(f.payload)) {
          handle_error(*ew);
        } else {
          count_fault(a_.malformed, source_, "undecodable error/warning message");
        }
        break;
      case data_type::kReply: {
        const auto r = decode_reply(f.payload);
        if (r && waiting_ && !got_reply_ && r->command == waiting_id_) {
          reply_.failed = r->failed;
          reply_.size = std::min(r->data.size(), reply_.data.size());
          std::copy_n(r->data.begin(), reply_.size, reply_.data.begin());
          got_reply_ = true;
        } else {
          count_fault(a_.unexpected_replies, source_, "reply nobody waited for");
        }
        break;
      }
      default:
        count_fault(a_.unknown_types, source_, "message of type 0x" + hex(f.header.data_type) + " skipped");
        break;
    }
  }

  void handle_error(const ErrorWarning& ew) {
    count_fault(a_.error_messages, source_, "error/warning message");
    for (int reg = 0; reg < 4; ++reg) {
      const std::uint16_t v = ew.reg(reg);
      for (int bit = 0; bit < 16; ++bit) {
        if ((v & (1U << bit)) == 0) continue;
        const int flat = reg * 16 + bit;
        auto& counter = a_.bits[static_cast<std::size_t>(flat)];
        if (counter.tick()) {
          const auto name = error_warning_bit_name(flat);
          if (is_error_bit(flat)) {
            spdlog::error("{}: sensor error {} ({} so far)", source_, name, counter.count());
          } else {
            spdlog::warn("{}: sensor warning {} ({} so far)", source_, name, counter.count());
          }
        }
      }
    }
  }

  void handle_scan(Bytes payload) {
    const auto v = decode_scan(payload);
    if (!v) {
      count_fault(a_.malformed, source_, "undecodable scan");
      return;
    }
    const ScanHeader& h = v->header;
    last_scan_ = SteadyClock::now();
    if (h.ticks_per_rotation != kTicksPerRotation) {
      // Every LD-MRS sends 11520 (§5, parameter 0x1105 is read-only): another value is a corrupt
      // header, and its angles would be nonsense.
      count_fault(a_.bad_tick_scale, source_,
                  "scan " + std::to_string(h.scan_number) + " gives " + std::to_string(h.ticks_per_rotation) +
                      " angle ticks per rotation (the LD-MRS has " + std::to_string(kTicksPerRotation) + "): discarded");
      return;
    }
    if (!conversion_known_) {
      count_fault(a_.scans_before_parameters, source_,
                  "scan received before the sensor's beam tilt and upside-down mode were read: discarded");
      return;
    }
    const Timestamp host_rx = c_.clock_();
    const std::uint64_t jumps_before = mapper_.jumps();
    mapper_.update(to_timestamp(h.end_time), host_rx);
    if (mapper_.jumps() != jumps_before) {
      a_.clock_jumps.fetch_add(1, std::memory_order_relaxed);
      spdlog::warn("{}: sensor clock jumped; time mapping restarted", source_);
    }
    c_.clock_offset_us_.store(mapper_.offset().count(), std::memory_order_relaxed);
    if (have_last_number_) {
      const auto missing = static_cast<std::uint16_t>(h.scan_number - last_number_ - 1);
      // A large "gap" is a restart of the sensor's count, not 60 000 lost scans.
      if (missing != 0 && missing < 0x8000) {
        a_.scan_gaps.fetch_add(missing, std::memory_order_relaxed);
        count_fault(a_.gap_events, source_, std::to_string(missing) + " scans missing by scan number");
      }
    }
    have_last_number_ = true;
    last_number_ = h.scan_number;

    LaserScan* m = c_.out_.acquire();
    if (m == nullptr) {
      count_fault(a_.publisher_refused, source_, "publisher refused a slot; stopping");
      publisher_closed_ = true;
      return;
    }
    m->end = mapper_.to_host(to_timestamp(h.end_time));
    // A sweep lasts a fraction of a mirror turn (at most 80 ms at 12.5 Hz). A start time before
    // the end by more than kMaxSweep, or after it, is a corrupt field (or a clock set between
    // the two): the time mapper follows the end time, so the scan is stamped there.
    constexpr Micros kMaxSweep{500000};
    const Micros sweep = to_timestamp(h.end_time) - to_timestamp(h.start_time);
    if (sweep < Micros{0} || sweep > kMaxSweep) {
      count_fault(a_.bad_scan_times, source_,
                  fmt::format("scan {}: start time {:.3f} s before its end time; stamped at its end", h.scan_number,
                              to_seconds(sweep)));
      m->start = m->end;
    } else {
      m->start = mapper_.to_host(to_timestamp(h.start_time));
    }
    m->stamp = m->start + (m->end - m->start) / 2;
    m->seq = ++c_.seq_;
    m->scan_number = h.scan_number;
    m->scanner_status = h.scanner_status;
    m->scan_flags = h.scan_flags;
    m->points.clear();
    const std::size_t n = v->size();
    for (std::size_t i = 0; i < n; ++i) {
      m->points.push_back(to_laser_point(v->point(i), h.scan_flags, h.ticks_per_rotation, conv_));
    }
    c_.out_.publish(m);
    a_.scans.fetch_add(1, std::memory_order_relaxed);
    a_.points.fetch_add(n, std::memory_order_relaxed);
  }

  LdmrsClient& c_;
  Atomics& a_;
  const LdmrsConfig& cfg_;
  Socket sock_;
  const std::stop_token& st_;
  StreamDecoder decoder_;
  TimeMapper mapper_;
  ConversionParams conv_;
  bool conversion_known_ = false;  // conv_ holds this sensor's beam tilt and upside-down mode
  std::string source_;
  bool waiting_ = false;
  std::uint16_t waiting_id_ = 0;
  bool got_reply_ = false;
  StoredReply reply_;
  std::uint64_t seen_skipped_ = 0;
  std::uint64_t seen_malformed_ = 0;
  bool have_last_number_ = false;
  std::uint16_t last_number_ = 0;
  bool publisher_closed_ = false;
  SteadyClock::time_point last_scan_;
};

// --- the driver thread ------------------------------------------------------------------------------

LdmrsClient::LdmrsClient(LdmrsConfig config, Publisher<LaserScan>& out, Clock host_clock)
    : config_(std::move(config)), out_(out), clock_(std::move(host_clock)), c_(std::make_unique<Atomics>()) {
  if (!clock_) {
    clock_ = [] { return std::chrono::time_point_cast<Micros>(std::chrono::system_clock::now()); };
  }
}

LdmrsClient::~LdmrsClient() { stop(); }

void LdmrsClient::start() {
  if (thread_.joinable()) return;
  thread_ = std::jthread([this](std::stop_token st) { run(st); });
}

void LdmrsClient::stop() {
  if (!thread_.joinable()) return;
  thread_.request_stop();
  thread_.join();
}

void LdmrsClient::run(const std::stop_token& st) {
  const std::string source = "ldmrs " + config_.host + ":" + std::to_string(config_.port);
  const milliseconds backoff_initial = std::max(to_ms(config_.backoff_initial_s), milliseconds{1});
  const milliseconds backoff_max = std::max(to_ms(config_.backoff_max_s), backoff_initial);
  milliseconds backoff = backoff_initial;
  std::mutex m;
  std::condition_variable_any cv;
  auto sleep = [&](milliseconds d) {
    std::unique_lock lock(m);
    cv.wait_for(lock, st, d, [] { return false; });
  };
  bool first = true;
  while (!st.stop_requested()) {
    std::string error;
    Socket s = connect_tcp(config_.host, config_.port, to_ms(config_.connect_timeout_s), error);
    if (!s.valid()) {
      count_fault(c_->connect_failures, source, "cannot connect: " + error);
      sleep(backoff);
      backoff = std::min(backoff * 2, backoff_max);
      continue;
    }
    c_->connects.fetch_add(1);
    if (!first) count_fault(c_->reconnects, source, "reconnected");
    first = false;
    Session session(*this, std::move(s), st);
    if (session.startup()) {
      backoff = backoff_initial;
      session.stream();
    }
    if (session.stopping()) {
      session.shutdown();
      break;
    }
    measuring_.store(false);
    sleep(backoff);
    backoff = std::min(backoff * 2, backoff_max);
  }
  measuring_.store(false);
}

ClientCounters LdmrsClient::counters() const {
  ClientCounters r;
  const Atomics& a = *c_;
  r.connects = a.connects.load();
  r.reconnects = a.reconnects.count();
  r.connect_failures = a.connect_failures.count();
  r.connection_drops = a.connection_drops.count();
  r.startup_failures = a.startup_failures.count();
  r.scans = a.scans.load();
  r.points = a.points.load();
  r.bytes_received = a.bytes_received.load();
  r.bytes_skipped = a.bytes_skipped.load();
  r.malformed = a.malformed.count();
  r.unknown_types = a.unknown_types.count();
  r.error_messages = a.error_messages.count();
  r.command_failures = a.command_failures.count();
  r.reply_timeouts = a.reply_timeouts.count();
  r.unexpected_replies = a.unexpected_replies.count();
  r.scan_gaps = a.scan_gaps.load();
  r.data_timeouts = a.data_timeouts.count();
  r.clock_jumps = a.clock_jumps.load();
  r.publisher_refused = a.publisher_refused.count();
  r.bad_tick_scale = a.bad_tick_scale.count();
  r.bad_scan_times = a.bad_scan_times.count();
  r.scans_before_parameters = a.scans_before_parameters.count();
  for (std::size_t i = 0; i < r.bits.size(); ++i) r.bits[i] = a.bits[i].count();
  return r;
}

SensorInfo LdmrsClient::sensor_info() const {
  std::lock_guard lock(info_mutex_);
  return info_;
}

}  // namespace evigrid::drivers::ldmrs
