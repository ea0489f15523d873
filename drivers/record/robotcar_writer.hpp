// Writes a RobotCar-format log folder (robotcar-format.md): ldmrs/<ts>.bin + ldmrs.timestamps,
// stereo/left|right/<ts>.png + stereo.timestamps, gps/ins.csv, optionally vo/vo.csv, and the
// calibration files extrinsics/*.txt and models/*.txt. Used by the simulator and by
// `evigrid record`.
//
// Crash safety: every data file (.bin, .png, calibration .txt) is written to "<name>.tmp" and
// renamed into place, so a file that exists under its final name is complete. A sample's data file
// is written before its line is appended to the .timestamps file, so every listed sample whose file
// exists is complete. The line-oriented files (.timestamps, ins.csv, vo.csv) are appended one whole
// line per write and flushed, so a crash loses at most the last line. With Options::fsync each file
// is also fsync'ed (power-loss safety; slower).
#pragma once

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "drivers/common/robotcar_format.hpp"
#include "evigrid/messages.hpp"
#include "evigrid/time.hpp"

namespace evigrid::drivers::record {

/// A failed write; the message names the file and the reason.
class WriteError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Writes `data` to `file` through an AtomicFile (evigrid/atomic_file.hpp: a temporary file beside
/// it, created exclusively, renamed over it; creates parent folders). With fsync, the file and the
/// rename are made durable (a folder that cannot be synced is logged). Throws WriteError.
void write_file_atomic(const std::filesystem::path& file, std::span<const unsigned char> data,
                       bool fsync = false);

/// `x y z roll pitch yaw` on one line (extrinsics/<name>.txt).
void write_extrinsics(const std::filesystem::path& file, const robotcar::XyzRpy& e);
/// `fx fy cx cy`, then the 4x4 G_camera_image, one row a line (models/<name>.txt).
void write_camera_model(const std::filesystem::path& file, const robotcar::CameraModel& m);
/// models/<name>_distortion_lut.bin: W·H source columns then W·H source rows, float64 LE.
void write_distortion_lut(const std::filesystem::path& file, std::span<const double> src_x,
                          std::span<const double> src_y);

/// extrinsics/{stereo,ldmrs,ins}.txt and models/stereo_wide_{left,right}.txt under `dir`, with the
/// given values (defaults: the SDK's).
void write_robotcar_calibration(const std::filesystem::path& dir,
                                const robotcar::XyzRpy& ldmrs = robotcar::kLdmrsExtrinsics,
                                const robotcar::XyzRpy& ins = robotcar::kInsExtrinsics,
                                const robotcar::CameraModel& left = robotcar::wide_left_model(),
                                const robotcar::CameraModel& right = robotcar::wide_right_model());

/// Latitude and longitude [deg] of a UTM coordinate (northern hemisphere), WGS84 (Snyder's series,
/// well under a millimetre's equivalent within a zone). Used to fill ins.csv's latitude/longitude.
struct LatLon {
  double latitude_deg = 0.0;
  double longitude_deg = 0.0;
};
LatLon utm_to_latlon(double northing_m, double easting_m, int zone);

class RobotcarWriter {
 public:
  struct Options {
    int chunk = 1;              // the chunk number written in .timestamps lines
    int utm_zone = 30;          // ins.csv utm_zone column: zone number …
    char utm_band = 'U';        // … and latitude band (Oxford: 30U)
    int png_compression = 1;    // 0 (none, fastest) … 9 (smallest); 1 codes Huffman-only (fast)
    bool fsync = false;         // fsync every file (power-loss safety)
    /// A folder already holding a log: false refuses it (a second recording would overwrite the
    /// first's indexes and leave its data unlisted); true removes that log's entries first (the
    /// simulator rewriting its drive). Only the log's own names go (log_entries()), nothing else.
    bool replace_existing = false;
  };

  /// The entries of a RobotCar log folder this writer makes: ldmrs.timestamps, stereo.timestamps,
  /// ldmrs/, stereo/, gps/, vo/, can/, extrinsics/, models/.
  static const std::vector<std::string>& log_entries();

  /// Creates `root` (and parents) if needed. Throws WriteError when it already holds a log and
  /// Options::replace_existing is false, naming the entry found. Stream files are created on their
  /// first write.
  explicit RobotcarWriter(std::filesystem::path root);
  RobotcarWriter(std::filesystem::path root, Options options);
  ~RobotcarWriter();  // closes; errors on close are swallowed (call close() to see them)
  RobotcarWriter(const RobotcarWriter&) = delete;
  RobotcarWriter& operator=(const RobotcarWriter&) = delete;

  /// ldmrs/<ts>.bin (x y z float64 per point, scanner frame) and a line in ldmrs.timestamps.
  /// Timestamps must increase strictly per stream (WriteError otherwise).
  void write_ldmrs(Timestamp t, std::span<const Eigen::Vector3d> points_m);
  void write_ldmrs(const LaserScan& scan);  // at scan.stamp
  /// stereo/left|right/<ts>.png (8-bit single channel, e.g. raw Bayer GBRG) + stereo.timestamps.
  void write_stereo(Timestamp t, const cv::Mat& left, const cv::Mat& right);
  void write_stereo(const StereoPair& pair);  // at pair.stamp
  /// One gps/ins.csv row (header written first). Latitude/longitude are computed from the UTM
  /// position, altitude = -down, ins_status INS_SOLUTION_GOOD or INS_SOLUTION_FREE.
  void write_ins(const InsPose& pose);
  /// One vo/vo.csv row: the relative transform from source to destination frame.
  void write_vo(Timestamp source, Timestamp destination, const robotcar::XyzRpy& relative);

  /// Flushes the line files (each line is already flushed; this also fsyncs with Options::fsync).
  void flush();
  /// Closes the line files. Throws WriteError on failure. Idempotent.
  void close();

  [[nodiscard]] const std::filesystem::path& root() const { return root_; }
  [[nodiscard]] std::uint64_t ldmrs_count() const { return ldmrs_.count; }
  [[nodiscard]] std::uint64_t stereo_count() const { return stereo_.count; }
  [[nodiscard]] std::uint64_t ins_count() const { return ins_.count; }
  [[nodiscard]] std::uint64_t vo_count() const { return vo_.count; }

 private:
  struct LineFile {
    std::filesystem::path path;
    std::string header;  // written when the file is created; empty: none
    std::FILE* fp = nullptr;
    std::uint64_t count = 0;
    std::int64_t last_us = INT64_MIN;
  };
  void append_line(LineFile& f, const std::string& line);
  static void check_increasing(LineFile& f, Timestamp t);
  void write_png(const std::filesystem::path& file, const cv::Mat& img);
  void close_file(LineFile& f);

  std::filesystem::path root_;
  Options options_;
  LineFile ldmrs_;
  LineFile stereo_;
  LineFile ins_;
  LineFile vo_;
  std::vector<unsigned char> png_buf_;  // encoded PNG, reused from frame to frame
};

}  // namespace evigrid::drivers::record
