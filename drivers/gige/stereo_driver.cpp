// The GigE Vision stereo driver thread (see stereo_driver.hpp): Aravis cameras and streams,
// preallocated stream buffers, pairing by device timestamp, copying into publisher slots,
// fault counting and reopening with backoff.
#include "drivers/gige/stereo_driver.hpp"

#include <arv.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <opencv2/core.hpp>
#include <spdlog/spdlog.h>

#include "drivers/common/driver_log.hpp"
#include "drivers/gige/pairing.hpp"

namespace evigrid::drivers::gige {

namespace {

constexpr std::string_view kSource = "gige";
// How long one blocking pop waits; bounds the stop latency and the software-trigger jitter.
constexpr std::chrono::milliseconds kPopWait{20};
// Least receive buffer of each stream's UDP socket [bytes] (see stream_socket_buffer_bytes): about
// three 1280x960 frames. Never more than net.core.rmem_max: with 16 MiB (above this machine's 4 MiB)
// the stream received no packet at all from a camera in another process (`evigrid record`/`run`
// against arv-fake-gv-camera-0.8: every frame dropped, all packets missing; test_run_live,
// test_gige_record_camera).
constexpr std::size_t kMinSocketBufferBytes = std::size_t{4} << 20;

}  // namespace

std::size_t stream_socket_buffer_bytes(std::size_t payload_bytes, std::optional<std::size_t> rmem_max_bytes) {
  const std::size_t want = std::max(kMinSocketBufferBytes, 3 * payload_bytes);
  return rmem_max_bytes && *rmem_max_bytes > 0 ? std::min(want, *rmem_max_bytes) : want;
}

std::optional<std::size_t> read_rmem_max() {
  std::FILE* f = std::fopen("/proc/sys/net/core/rmem_max", "r");
  if (f == nullptr) return std::nullopt;
  unsigned long long v = 0;
  const bool ok = std::fscanf(f, "%llu", &v) == 1;
  std::fclose(f);
  if (!ok) return std::nullopt;
  return static_cast<std::size_t>(v);
}

namespace {

/// Owns a GError and says what it was.
struct GErrorHolder {
  GError* error = nullptr;
  ~GErrorHolder() { clear(); }
  void clear() {
    if (error != nullptr) g_error_free(error);
    error = nullptr;
  }
  [[nodiscard]] bool failed() const { return error != nullptr; }
  [[nodiscard]] std::string message() const { return error != nullptr ? error->message : "unknown error"; }
};

std::optional<PixelFormat> from_arv(ArvPixelFormat f) {
  switch (f) {
    case ARV_PIXEL_FORMAT_MONO_8: return PixelFormat::kMono8;
    case ARV_PIXEL_FORMAT_BAYER_GB_8: return PixelFormat::kBayerGB8;
    case ARV_PIXEL_FORMAT_BAYER_GR_8: return PixelFormat::kBayerGR8;
    case ARV_PIXEL_FORMAT_BAYER_RG_8: return PixelFormat::kBayerRG8;
    case ARV_PIXEL_FORMAT_BAYER_BG_8: return PixelFormat::kBayerBG8;
    default: return std::nullopt;
  }
}

const char* status_name(ArvBufferStatus s) {
  switch (s) {
    case ARV_BUFFER_STATUS_SUCCESS: return "success";
    case ARV_BUFFER_STATUS_CLEARED: return "cleared";
    case ARV_BUFFER_STATUS_TIMEOUT: return "timeout";
    case ARV_BUFFER_STATUS_MISSING_PACKETS: return "missing packets";
    case ARV_BUFFER_STATUS_WRONG_PACKET_ID: return "wrong packet id";
    case ARV_BUFFER_STATUS_SIZE_MISMATCH: return "size mismatch";
    case ARV_BUFFER_STATUS_FILLING: return "filling";
    case ARV_BUFFER_STATUS_ABORTED: return "aborted";
    default: return "unknown";
  }
}

/// A fixed-capacity FIFO of popped stream buffers (no allocation after construction).
class BufferQueue {
 public:
  void reset(std::size_t capacity) {
    items_.assign(capacity, nullptr);
    head_ = 0;
    count_ = 0;
  }
  [[nodiscard]] bool empty() const { return count_ == 0; }
  [[nodiscard]] bool full() const { return count_ == items_.size(); }
  [[nodiscard]] std::size_t size() const { return count_; }
  [[nodiscard]] ArvBuffer* front() const { return items_[head_]; }
  void push(ArvBuffer* b) {
    items_[(head_ + count_) % items_.size()] = b;
    ++count_;
  }
  ArvBuffer* pop() {
    ArvBuffer* b = items_[head_];
    head_ = (head_ + 1) % items_.size();
    --count_;
    return b;
  }

 private:
  std::vector<ArvBuffer*> items_;
  std::size_t head_ = 0;
  std::size_t count_ = 0;
};

}  // namespace

std::optional<PixelFormat> pixel_format_from_name(std::string_view name) {
  if (name == "Mono8") return PixelFormat::kMono8;
  if (name == "BayerGB8") return PixelFormat::kBayerGB8;
  if (name == "BayerGR8") return PixelFormat::kBayerGR8;
  if (name == "BayerRG8") return PixelFormat::kBayerRG8;
  if (name == "BayerBG8") return PixelFormat::kBayerBG8;
  return std::nullopt;
}

struct StereoDriver::Impl {
  /// One GigE Vision device and its stream.
  struct Camera {
    std::string side;  // "left", "right" (or "stereo" for side by side): for messages
    std::string name;  // as configured
    ArvCamera* camera = nullptr;
    ArvStream* stream = nullptr;
    gulong control_lost_handler = 0;
    std::atomic<bool> control_lost{false};
    BufferQueue waiting;  // complete buffers not yet paired (two-camera layout)
    MonoTime last_buffer{};
    MonoTime next_reopen{};
    int backoff_ms = 0;
    std::uint64_t missing_base = 0;  // stream statistics of streams already closed
    std::uint64_t resend_base = 0;
    std::uint64_t missing_now = 0;
    std::uint64_t resend_now = 0;

    [[nodiscard]] bool open() const { return stream != nullptr; }
    [[nodiscard]] std::string label() const { return side + " camera '" + name + "'"; }
  };

  CameraConfig cfg;
  Publisher<StereoPair>& out;
  std::array<Camera, 2> cams;  // [0] left or the side-by-side camera, [1] right
  int n_cams = 2;
  std::thread thread;
  std::atomic<bool> stop_requested{false};
  std::atomic<bool> thread_running{false};
  std::uint64_t seq = 0;
  std::int64_t exposure_us = 0;
  MonoTime next_trigger{};
  MonoTime next_stats{};

  std::atomic<std::uint64_t> frames_left{0};
  std::atomic<std::uint64_t> frames_right{0};
  std::atomic<std::uint64_t> pairs{0};
  std::atomic<std::uint64_t> missing_packets{0};
  std::atomic<std::uint64_t> resend_requests{0};
  std::atomic<std::uint64_t> reopens{0};
  std::atomic<std::uint64_t> stream_buffers{0};
  std::atomic<std::uint64_t> socket_buffers_short{0};
  RateLimitedCounter incomplete;
  RateLimitedCounter unpaired;
  RateLimitedCounter bad_frame;
  RateLimitedCounter lost;
  RateLimitedCounter reopen_failures;
  RateLimitedCounter trigger_failures;

  Impl(CameraConfig c, Publisher<StereoPair>& o) : cfg(std::move(c)), out(o) {
    n_cams = cfg.layout == StereoLayout::kTwoCameras ? 2 : 1;
    cams[0].side = n_cams == 2 ? "left" : "stereo";
    cams[0].name = cfg.left;
    cams[1].side = "right";
    cams[1].name = cfg.right;
  }

  // --- opening and configuring ----------------------------------------------------------------

  static void on_control_lost(ArvDevice* /*device*/, gpointer user_data) {
    static_cast<Camera*>(user_data)->control_lost.store(true, std::memory_order_relaxed);
  }

  /// Throws CameraError "<camera>: <feature> = <value>: <reason>" when `err` holds an error.
  static void check(const Camera& c, GErrorHolder& err, const std::string& feature) {
    if (err.failed()) {
      const std::string msg = c.label() + ": cannot set " + feature + ": " + err.message();
      err.clear();
      throw CameraError(msg);
    }
  }

  /// arv_camera_new accepts a device id or an address; a bare serial number is looked up in the
  /// device list.
  static ArvCamera* open_device(const std::string& name, GErrorHolder& err) {
    ArvCamera* cam = arv_camera_new(name.c_str(), &err.error);
    if (cam != nullptr) return cam;
    arv_update_device_list();
    const unsigned n = arv_get_n_devices();
    for (unsigned i = 0; i < n; ++i) {
      const char* serial = arv_get_device_serial_nbr(i);
      const char* id = arv_get_device_id(i);
      if (serial != nullptr && id != nullptr && name == serial) {
        err.clear();
        return arv_camera_new(id, &err.error);
      }
    }
    return nullptr;
  }

  void configure(Camera& c) {
    GErrorHolder err;
    ArvCamera* cam = c.camera;
    arv_camera_set_pixel_format_from_string(cam, cfg.pixel_format.c_str(), &err.error);
    check(c, err, "PixelFormat = " + cfg.pixel_format);
    if (cfg.region.width_px > 0 && cfg.region.height_px > 0) {
      arv_camera_set_region(cam, cfg.region.x_px, cfg.region.y_px, cfg.region.width_px,
                            cfg.region.height_px, &err.error);
      check(c, err,
            "region (OffsetX, OffsetY, Width, Height) = (" + std::to_string(cfg.region.x_px) + ", " +
                std::to_string(cfg.region.y_px) + ", " + std::to_string(cfg.region.width_px) + ", " +
                std::to_string(cfg.region.height_px) + ")");
    }
    arv_camera_set_acquisition_mode(cam, ARV_ACQUISITION_MODE_CONTINUOUS, &err.error);
    check(c, err, "AcquisitionMode = Continuous");
    if (cfg.trigger == "off") {
      // A camera without trigger features is free running anyway.
      arv_camera_clear_triggers(cam, &err.error);
      err.clear();
      if (cfg.frame_rate_hz > 0.0) {
        arv_camera_set_frame_rate(cam, cfg.frame_rate_hz, &err.error);
        check(c, err, "AcquisitionFrameRate = " + std::to_string(cfg.frame_rate_hz));
      }
    } else {
      const std::string source = cfg.trigger == "software" ? "Software" : cfg.trigger;
      arv_camera_set_trigger(cam, source.c_str(), &err.error);
      check(c, err, "TriggerMode = On, TriggerSource = " + source);
    }
    if (cfg.exposure_us > 0.0) {
      arv_camera_set_exposure_time(cam, cfg.exposure_us, &err.error);
      check(c, err, "ExposureTime = " + std::to_string(cfg.exposure_us) + " us");
    }
    if (cfg.gain_db >= 0.0) {
      arv_camera_set_gain(cam, cfg.gain_db, &err.error);
      check(c, err, "Gain = " + std::to_string(cfg.gain_db) + " dB");
    }
    const ArvPixelFormat got = arv_camera_get_pixel_format(cam, &err.error);
    check(c, err, "PixelFormat (read back)");
    if (!from_arv(got)) {
      throw CameraError(c.label() + ": PixelFormat 0x" + std::to_string(got) +
                        " is not an 8-bit mono or Bayer format");
    }
  }

  /// Opens, configures and starts one camera. Throws CameraError; leaves `c` closed on failure.
  void open_camera(Camera& c) {
    GErrorHolder err;
    c.control_lost.store(false, std::memory_order_relaxed);
    c.camera = open_device(c.name, err);
    if (c.camera == nullptr) {
      throw CameraError(c.label() + ": cannot open: " + err.message());
    }
    try {
      configure(c);
      if (arv_camera_is_gv_device(c.camera)) {
        // Plain UDP sockets, never Aravis' packet-socket (AF_PACKET ring) receiver: that one binds
        // to the whole interface and attaches its BPF filter only afterwards, so GVSP packets that
        // another camera on the same interface is already sending (the left camera, while the
        // right stream is created; the other camera, when one is reopened) land in the new stream.
        // Two cameras whose frame ids run in step (a synchronised stereo head, or two fakes) then
        // get their packets merged into one "complete" frame: a right image whose first rows were
        // the left camera's. A UDP socket only ever receives its own port.
        ArvGvDevice* gv = ARV_GV_DEVICE(arv_camera_get_device(c.camera));
        arv_gv_device_set_stream_options(
            gv, static_cast<ArvGvStreamOption>(arv_gv_device_get_stream_options(gv) |
                                               ARV_GV_STREAM_OPTION_PACKET_SOCKET_DISABLED));
      }
      c.stream = arv_camera_create_stream(c.camera, nullptr, nullptr, &err.error);
      if (c.stream == nullptr) {
        throw CameraError(c.label() + ": cannot create the stream: " + err.message());
      }
      const guint payload = arv_camera_get_payload(c.camera, &err.error);
      check(c, err, "PayloadSize (read)");
      if (ARV_IS_GV_STREAM(c.stream)) {
        // The UDP socket must hold a few whole frames of bursts: the packet-socket ring it
        // replaces held 32 MiB; Aravis' automatic size (one payload) drops packets on a loaded
        // machine. The kernel caps it at net.core.rmem_max, so ask for no more than that.
        const std::optional<std::size_t> rmem_max = read_rmem_max();
        const std::size_t socket_bytes = stream_socket_buffer_bytes(payload, rmem_max);
        if (socket_bytes < 3 * static_cast<std::size_t>(payload)) {
          socket_buffers_short.fetch_add(1, std::memory_order_relaxed);
          spdlog::warn("{}: {}: net.core.rmem_max is {} bytes, less than three frames ({} bytes): the stream "
                       "will lose packets under load; raise it (sysctl -w net.core.rmem_max={})",
                       kSource, c.label(), rmem_max.value_or(0), 3 * static_cast<std::size_t>(payload),
                       3 * static_cast<std::size_t>(payload));
        }
        g_object_set(c.stream, "packet-resend",
                     cfg.packet_resend ? ARV_GV_STREAM_PACKET_RESEND_ALWAYS
                                       : ARV_GV_STREAM_PACKET_RESEND_NEVER,
                     "socket-buffer", ARV_GV_STREAM_SOCKET_BUFFER_FIXED, "socket-buffer-size",
                     static_cast<gint>(std::min<std::size_t>(socket_bytes, 1U << 30)), nullptr);
      }
      for (int i = 0; i < cfg.stream_buffers; ++i) {
        arv_stream_push_buffer(c.stream, arv_buffer_new_allocate(payload));
      }
      stream_buffers.fetch_add(static_cast<std::uint64_t>(cfg.stream_buffers), std::memory_order_relaxed);
      c.waiting.reset(static_cast<std::size_t>(cfg.stream_buffers));
      c.control_lost_handler = g_signal_connect(arv_camera_get_device(c.camera), "control-lost",
                                                G_CALLBACK(&Impl::on_control_lost), &c);
      if (&c == &cams[0]) {
        const double e = arv_camera_get_exposure_time(c.camera, &err.error);
        exposure_us = err.failed() ? 0 : static_cast<std::int64_t>(e + 0.5);
        err.clear();
      }
      arv_camera_start_acquisition(c.camera, &err.error);
      check(c, err, "AcquisitionStart");
    } catch (...) {
      close_camera(c);
      throw;
    }
    c.last_buffer = mono_now();
    spdlog::info("{}: {} opened ({} stream buffers)", kSource, c.label(), cfg.stream_buffers);
  }

  void update_stream_stats(Camera& c) {
    if (c.stream != nullptr) {
      c.missing_now = arv_stream_get_info_uint64_by_name(c.stream, "n_missing_packets");
      c.resend_now = arv_stream_get_info_uint64_by_name(c.stream, "n_resend_requests");
    }
    std::uint64_t missing = 0;
    std::uint64_t resend = 0;
    for (int i = 0; i < n_cams; ++i) {
      missing += cams[i].missing_base + cams[i].missing_now;
      resend += cams[i].resend_base + cams[i].resend_now;
    }
    missing_packets.store(missing, std::memory_order_relaxed);
    resend_requests.store(resend, std::memory_order_relaxed);
  }

  void close_camera(Camera& c) {
    if (c.stream != nullptr) update_stream_stats(c);
    c.missing_base += c.missing_now;
    c.resend_base += c.resend_now;
    c.missing_now = 0;
    c.resend_now = 0;
    if (c.camera != nullptr) {
      GErrorHolder err;
      if (c.stream != nullptr) arv_camera_stop_acquisition(c.camera, &err.error);
      if (c.control_lost_handler != 0) {
        g_signal_handler_disconnect(arv_camera_get_device(c.camera), c.control_lost_handler);
        c.control_lost_handler = 0;
      }
    }
    while (!c.waiting.empty()) g_object_unref(c.waiting.pop());
    if (c.stream != nullptr) {
      g_object_unref(c.stream);  // stops its thread, frees the buffers it holds
      c.stream = nullptr;
    }
    if (c.camera != nullptr) {
      g_object_unref(c.camera);
      c.camera = nullptr;
    }
  }

  /// A camera stopped delivering: close it and schedule a reopen.
  void lose_camera(Camera& c, const std::string& why) {
    count_fault(lost, kSource, c.label() + " lost (" + why + "), reopening");
    close_camera(c);
    c.backoff_ms = cfg.reopen_initial_ms;
    c.next_reopen = mono_now() + std::chrono::milliseconds(c.backoff_ms);
  }

  void try_reopen(Camera& c) {
    try {
      open_camera(c);
      reopens.fetch_add(1, std::memory_order_relaxed);
      spdlog::info("{}: {} reopened", kSource, c.label());
    } catch (const CameraError& e) {
      count_fault(reopen_failures, kSource, std::string("reopen failed: ") + e.what());
      c.backoff_ms = std::min(c.backoff_ms * 2, cfg.reopen_max_ms);
      c.next_reopen = mono_now() + std::chrono::milliseconds(c.backoff_ms);
    }
  }

  // --- the hot path ---------------------------------------------------------------------------

  /// Pops one buffer (waiting up to `wait` when non-zero). Incomplete and malformed buffers are
  /// counted and pushed back at once; a complete one is returned to the caller.
  ArvBuffer* pop(Camera& c, std::chrono::milliseconds wait) {
    if (!c.open()) return nullptr;
    ArvBuffer* b = wait.count() > 0
                       ? arv_stream_timeout_pop_buffer(c.stream, static_cast<guint64>(wait.count()) * 1000U)
                       : arv_stream_try_pop_buffer(c.stream);
    if (b == nullptr) return nullptr;
    c.last_buffer = mono_now();
    const ArvBufferStatus status = arv_buffer_get_status(b);
    if (status != ARV_BUFFER_STATUS_SUCCESS) {
      update_stream_stats(c);
      if (incomplete.tick()) {
        spdlog::warn("{}: {}: buffer dropped: {} ({} incomplete so far, {} packets missing)", kSource,
                     c.label(), status_name(status), incomplete.count(),
                     missing_packets.load(std::memory_order_relaxed));
      }
      arv_stream_push_buffer(c.stream, b);
      return nullptr;
    }
    if (arv_buffer_get_payload_type(b) != ARV_BUFFER_PAYLOAD_TYPE_IMAGE ||
        !from_arv(arv_buffer_get_image_pixel_format(b))) {
      count_fault(bad_frame, kSource, c.label() + ": buffer is not an 8-bit mono or Bayer image");
      arv_stream_push_buffer(c.stream, b);
      return nullptr;
    }
    (&c == &cams[0] ? frames_left : frames_right).fetch_add(1, std::memory_order_relaxed);
    return b;
  }

  /// Copies columns [x0, x0 + width) of the buffer's image into `dst` (resized only when the
  /// image size changes, i.e. in the first frames of a slot).
  static bool copy_image(ArvBuffer* b, int x0, int width, cv::Mat& dst) {
    std::size_t size = 0;
    const auto* data = static_cast<const std::uint8_t*>(arv_buffer_get_image_data(b, &size));
    const int w = arv_buffer_get_image_width(b);
    const int h = arv_buffer_get_image_height(b);
    int x_pad = 0;
    int y_pad = 0;
    arv_buffer_get_image_padding(b, &x_pad, &y_pad);
    const std::size_t stride = static_cast<std::size_t>(w) + static_cast<std::size_t>(x_pad);
    if (data == nullptr || w <= 0 || h <= 0 || x0 + width > w ||
        size < stride * static_cast<std::size_t>(h - 1) + static_cast<std::size_t>(w)) {
      return false;
    }
    if (dst.rows != h || dst.cols != width || dst.type() != CV_8UC1) dst.create(h, width, CV_8UC1);
    const cv::Mat src(h, width, CV_8UC1, const_cast<std::uint8_t*>(data) + x0, stride);
    src.copyTo(dst);
    return true;
  }

  /// Fills a slot from the left and right buffers (the same buffer for side by side) and
  /// publishes it. False when the publisher has no more slots (shutdown).
  bool publish(ArvBuffer* lb, ArvBuffer* rb) {
    StereoPair* slot = out.acquire();
    if (slot == nullptr) return false;
    bool ok = false;
    if (lb == rb) {
      const int w = arv_buffer_get_image_width(lb);
      ok = w % 2 == 0 && copy_image(lb, 0, w / 2, slot->left) && copy_image(lb, w / 2, w / 2, slot->right);
    } else {
      ok = arv_buffer_get_image_pixel_format(lb) == arv_buffer_get_image_pixel_format(rb) &&
           copy_image(lb, 0, arv_buffer_get_image_width(lb), slot->left) &&
           copy_image(rb, 0, arv_buffer_get_image_width(rb), slot->right) &&
           slot->left.size() == slot->right.size();
    }
    if (!ok) {
      count_fault(bad_frame, kSource, "left and right images differ in size or format, or are truncated");
      out.discard(slot);
      return true;
    }
    const std::uint64_t tl = arv_buffer_get_timestamp(lb);
    const std::uint64_t tr = arv_buffer_get_timestamp(rb);
    std::uint64_t host_ns = arv_buffer_get_system_timestamp(lb);
    if (host_ns == 0) host_ns = tl;
    slot->stamp = from_micros(static_cast<std::int64_t>(host_ns / 1000U));
    slot->seq = seq++;
    slot->format = *from_arv(arv_buffer_get_image_pixel_format(lb));
    slot->exposure_us = exposure_us;
    slot->pair_skew_us = (static_cast<std::int64_t>(tr) - static_cast<std::int64_t>(tl)) / 1000;
    out.publish(slot);
    pairs.fetch_add(1, std::memory_order_relaxed);
    return true;
  }

  void drop_unpaired(Camera& c) {
    count_fault(unpaired, kSource, c.label() + ": frame has no partner within the tolerance, dropped");
    arv_stream_push_buffer(c.stream, c.waiting.pop());
  }

  /// Matches the waiting frames of both cameras oldest first (pairing.hpp). False on shutdown.
  bool pair_waiting() {
    Camera& l = cams[0];
    Camera& r = cams[1];
    const auto tol_ns = static_cast<std::uint64_t>(cfg.pair_tolerance_us) * 1000U;
    while (!l.waiting.empty() && !r.waiting.empty()) {
      switch (decide_pair(arv_buffer_get_timestamp(l.waiting.front()),
                          arv_buffer_get_timestamp(r.waiting.front()), tol_ns)) {
        case PairDecision::kPair: {
          ArvBuffer* lb = l.waiting.pop();
          ArvBuffer* rb = r.waiting.pop();
          const bool more = publish(lb, rb);
          arv_stream_push_buffer(l.stream, lb);
          arv_stream_push_buffer(r.stream, rb);
          if (!more) return false;
          break;
        }
        case PairDecision::kDropLeft: drop_unpaired(l); break;
        case PairDecision::kDropRight: drop_unpaired(r); break;
      }
    }
    // A frame waits for its partner at most until half the stream's buffers are waiting, so the
    // stream always has buffers to fill (and a lost partner does not stall this camera).
    for (Camera* c : {&l, &r}) {
      const std::size_t limit = std::max<std::size_t>(1, static_cast<std::size_t>(cfg.stream_buffers) / 2);
      while (c->waiting.size() > limit) drop_unpaired(*c);
    }
    return true;
  }

  void software_trigger() {
    const MonoTime now = mono_now();
    if (now < next_trigger) return;
    const auto period = std::chrono::duration_cast<MonoTime::duration>(
        std::chrono::duration<double>(1.0 / std::max(cfg.frame_rate_hz, 0.1)));
    next_trigger = next_trigger + period < now ? now + period : next_trigger + period;
    for (int i = 0; i < n_cams; ++i) {
      if (!cams[i].open()) continue;
      GErrorHolder err;
      arv_camera_software_trigger(cams[i].camera, &err.error);
      if (err.failed()) count_fault(trigger_failures, kSource, cams[i].label() + ": TriggerSoftware: " + err.message());
    }
  }

  /// One iteration of the driver loop. False when the publisher has shut down.
  bool step() {
    if (cfg.trigger == "software") software_trigger();
    const MonoTime now = mono_now();
    for (int i = 0; i < n_cams; ++i) {
      Camera& c = cams[i];
      if (!c.open() && now >= c.next_reopen) try_reopen(c);
    }
    const bool any_open = cams[0].open() || (n_cams == 2 && cams[1].open());
    if (!any_open) {
      std::this_thread::sleep_for(kPopWait);
      return true;
    }
    if (n_cams == 1) {
      ArvBuffer* b = pop(cams[0], kPopWait);
      if (b != nullptr) {
        const bool more = publish(b, b);
        arv_stream_push_buffer(cams[0].stream, b);
        if (!more) return false;
      }
    } else {
      // Block on a camera that has nothing waiting, then take whatever the other has.
      Camera* wait_on = nullptr;
      for (Camera* c : {&cams[0], &cams[1]}) {
        if (wait_on == nullptr && c->open() && c->waiting.empty()) wait_on = c;
      }
      for (Camera* c : {&cams[0], &cams[1]}) {
        const auto wait = c == wait_on ? kPopWait : std::chrono::milliseconds(0);
        if (c->open() && !c->waiting.full()) {
          if (ArvBuffer* b = pop(*c, wait)) c->waiting.push(b);
        }
      }
      const bool can_pair = !cams[0].waiting.empty() && !cams[1].waiting.empty();
      if (wait_on == nullptr && !can_pair) {
        std::this_thread::sleep_for(std::chrono::milliseconds(1));  // one camera closed
      }
      if (!pair_waiting()) return false;
    }
    // Health: a camera that delivers nothing (not even incomplete buffers) is lost.
    const MonoTime after = mono_now();
    for (int i = 0; i < n_cams; ++i) {
      Camera& c = cams[i];
      if (!c.open()) continue;
      if (c.control_lost.load(std::memory_order_relaxed)) {
        lose_camera(c, "control lost");
      } else if (cfg.trigger != "off" && cfg.trigger != "software") {
        // Hardware-triggered cameras may legitimately be idle.
      } else if (after - c.last_buffer > std::chrono::milliseconds(cfg.frame_timeout_ms)) {
        lose_camera(c, "no frame for " + std::to_string(cfg.frame_timeout_ms) + " ms");
      }
    }
    if (after >= next_stats) {
      next_stats = after + std::chrono::seconds(1);
      for (int i = 0; i < n_cams; ++i) update_stream_stats(cams[i]);
    }
    return true;
  }

  void run() {
    while (!stop_requested.load(std::memory_order_relaxed)) {
      if (!step()) {
        spdlog::info("{}: publisher closed, stopping", kSource);
        break;
      }
    }
    for (int i = 0; i < n_cams; ++i) close_camera(cams[i]);
    thread_running.store(false, std::memory_order_release);
  }
};

StereoDriver::StereoDriver(CameraConfig config, Publisher<StereoPair>& out)
    : impl_(std::make_unique<Impl>(std::move(config), out)) {}

StereoDriver::~StereoDriver() { stop(); }

void StereoDriver::start() {
  Impl& d = *impl_;
  if (d.thread.joinable()) return;
  if (d.cfg.left.empty() || (d.n_cams == 2 && d.cfg.right.empty())) {
    throw CameraError(d.n_cams == 2 ? "camera: both camera.left and camera.right must name a device"
                                    : "camera: camera.left must name the side-by-side device");
  }
  if (!pixel_format_from_name(d.cfg.pixel_format)) {
    throw CameraError("camera: pixel format '" + d.cfg.pixel_format + "' is not supported");
  }
  try {
    for (int i = 0; i < d.n_cams; ++i) d.open_camera(d.cams[i]);
  } catch (...) {
    for (int i = 0; i < d.n_cams; ++i) d.close_camera(d.cams[i]);
    throw;
  }
  d.stop_requested.store(false);
  d.thread_running.store(true);
  d.next_trigger = mono_now();
  d.thread = std::thread([&d] { d.run(); });
}

void StereoDriver::stop() {
  if (!impl_ || !impl_->thread.joinable()) return;
  impl_->stop_requested.store(true);
  impl_->thread.join();
}

bool StereoDriver::running() const { return impl_->thread_running.load(std::memory_order_acquire); }

const CameraConfig& StereoDriver::config() const { return impl_->cfg; }

StereoDriverCounters StereoDriver::counters() const {
  const Impl& d = *impl_;
  StereoDriverCounters c;
  c.frames_left = d.frames_left.load(std::memory_order_relaxed);
  c.frames_right = d.frames_right.load(std::memory_order_relaxed);
  c.pairs = d.pairs.load(std::memory_order_relaxed);
  c.dropped_incomplete = d.incomplete.count();
  c.dropped_unpaired = d.unpaired.count();
  c.dropped_bad_frame = d.bad_frame.count();
  c.missing_packets = d.missing_packets.load(std::memory_order_relaxed);
  c.resend_requests = d.resend_requests.load(std::memory_order_relaxed);
  c.cameras_lost = d.lost.count();
  c.reopens = d.reopens.load(std::memory_order_relaxed);
  c.reopen_failures = d.reopen_failures.count();
  c.stream_buffers = d.stream_buffers.load(std::memory_order_relaxed);
  c.socket_buffers_short = d.socket_buffers_short.load(std::memory_order_relaxed);
  return c;
}

}  // namespace evigrid::drivers::gige
