// Settings of the GigE Vision stereo driver (config section `camera`): which cameras, how they are
// configured, how left and right are paired and how a lost camera is reopened. Read by
// tools/config/camera_config.cpp; every value is range-checked there.
#pragma once

#include <cstdint>
#include <string>

namespace evigrid::drivers::gige {

/// How the stereo head delivers its two images.
enum class StereoLayout : std::uint8_t {
  kTwoCameras,  // two GigE Vision devices (left, right), paired by device timestamp
  kSideBySide,  // one device whose frame holds the left image then the right image, side by side
};

/// Sensor region (GenICam OffsetX/OffsetY/Width/Height). width = height = 0 keeps the camera's.
/// In side-by-side layout the region is the whole frame (both images).
struct Region {
  int x_px = 0;
  int y_px = 0;
  int width_px = 0;
  int height_px = 0;
};

/// GenICam PixelFormat names the driver accepts (8-bit single channel only).
inline constexpr const char* kPixelFormatNames[] = {"Mono8", "BayerGB8", "BayerGR8", "BayerRG8",
                                                    "BayerBG8"};

struct CameraConfig {
  StereoLayout layout = StereoLayout::kTwoCameras;
  /// Device of the left (or only) camera: an Aravis device id ("Aravis-GV01"), a serial number
  /// ("GV01") or an IP address ("192.168.1.10"). Empty: not configured.
  std::string left;
  /// Device of the right camera (two-camera layout only).
  std::string right;
  std::string pixel_format = "Mono8";  // one of kPixelFormatNames
  Region region;
  double frame_rate_hz = 16.0;  // AcquisitionFrameRate; 0 keeps the camera's
  double exposure_us = 0.0;     // ExposureTime [us]; 0 keeps the camera's
  double gain_db = -1.0;        // Gain [dB]; negative keeps the camera's
  /// "off" (free running), "software" (the driver triggers both cameras at frame_rate_hz: a
  /// software-synchronised pair), or a hardware trigger source name ("Line0", "Line1", ...).
  std::string trigger = "off";
  int stream_buffers = 8;          // buffers allocated per camera at start and pushed to its stream
  std::int64_t pair_tolerance_us = 5000;  // |t_left - t_right| (device clocks) that still pairs
  int frame_timeout_ms = 2000;     // no buffer for this long: the camera is lost and reopened
  int reopen_initial_ms = 200;     // first wait before reopening a lost camera …
  int reopen_max_ms = 5000;        // … doubling per failed attempt up to this
  bool packet_resend = true;       // ask the camera to resend lost GVSP packets
};

}  // namespace evigrid::drivers::gige
