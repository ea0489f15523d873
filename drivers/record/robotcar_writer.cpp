// RobotCar-format log writer: see robotcar_writer.hpp for the layout and the crash-safety rules.
#include "drivers/record/robotcar_writer.hpp"

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <string>
#include <system_error>
#include <vector>

#include <unistd.h>

#include <opencv2/core/mat.hpp>
#include <spdlog/spdlog.h>

#include "drivers/common/png_encode.hpp"
#include "evigrid/atomic_file.hpp"

namespace evigrid::drivers::record {
namespace fs = std::filesystem;

namespace {

std::string errno_text() { return std::strerror(errno); }

void append_f64_le(std::vector<unsigned char>& out, double v) {
  auto bits = std::bit_cast<std::uint64_t>(v);
  for (int i = 0; i < 8; ++i) {
    out.push_back(static_cast<unsigned char>(bits & 0xFFU));
    bits >>= 8U;
  }
}

void make_parent(const fs::path& file) {
  std::error_code ec;
  if (file.has_parent_path()) fs::create_directories(file.parent_path(), ec);
  if (ec) throw WriteError(file.parent_path().string() + ": cannot create folder: " + ec.message());
}

std::string fmt(const char* format, auto... args) {
  char buf[512];
  const int n = std::snprintf(buf, sizeof buf, format, args...);
  return std::string(buf, static_cast<std::size_t>(n < 0 ? 0 : std::min<int>(n, sizeof buf - 1)));
}

void write_text_atomic(const fs::path& file, const std::string& text) {
  write_file_atomic(file, std::span(reinterpret_cast<const unsigned char*>(text.data()), text.size()));
}

}  // namespace

void write_file_atomic(const fs::path& file, std::span<const unsigned char> data, bool fsync) {
  make_parent(file);
  try {
    const std::string warning = evigrid::write_file_atomic(file, std::as_bytes(data), fsync);
    if (!warning.empty()) spdlog::warn("{}", warning);
  } catch (const AtomicFileError& e) {
    throw WriteError(e.what());
  }
}

void write_extrinsics(const fs::path& file, const robotcar::XyzRpy& e) {
  write_text_atomic(file, fmt("%.17g %.17g %.17g %.17g %.17g %.17g\n", e.x_m, e.y_m, e.z_m, e.roll_rad,
                              e.pitch_rad, e.yaw_rad));
}

void write_camera_model(const fs::path& file, const robotcar::CameraModel& m) {
  std::string text = fmt("%.17g %.17g %.17g %.17g\n", m.fx_px, m.fy_px, m.cx_px, m.cy_px);
  for (int r = 0; r < 4; ++r) {
    text += fmt("%.17g %.17g %.17g %.17g\n", m.G_camera_image(r, 0), m.G_camera_image(r, 1),
                m.G_camera_image(r, 2), m.G_camera_image(r, 3));
  }
  write_text_atomic(file, text);
}

void write_distortion_lut(const fs::path& file, std::span<const double> src_x, std::span<const double> src_y) {
  if (src_x.size() != src_y.size()) {
    throw WriteError(file.string() + ": LUT x and y blocks differ in size");
  }
  std::vector<unsigned char> bytes;
  bytes.reserve(16 * src_x.size());
  for (const double v : src_x) append_f64_le(bytes, v);
  for (const double v : src_y) append_f64_le(bytes, v);
  write_file_atomic(file, bytes);
}

void write_robotcar_calibration(const fs::path& dir, const robotcar::XyzRpy& ldmrs, const robotcar::XyzRpy& ins,
                                const robotcar::CameraModel& left, const robotcar::CameraModel& right) {
  const fs::path ext = dir / robotcar::kExtrinsicsDir;
  const fs::path models = dir / robotcar::kModelsDir;
  write_extrinsics(ext / "stereo.txt", robotcar::kStereoExtrinsics);
  write_extrinsics(ext / "ldmrs.txt", ldmrs);
  write_extrinsics(ext / "ins.txt", ins);
  write_camera_model(models / "stereo_wide_left.txt", left);
  write_camera_model(models / "stereo_wide_right.txt", right);
}

LatLon utm_to_latlon(double northing_m, double easting_m, int zone) {
  // Inverse transverse Mercator, WGS84 (J. P. Snyder, Map Projections: A Working Manual, 1987,
  // eqs. 8-18 … 8-25).
  constexpr double k0 = 0.9996;
  constexpr double a = 6378137.0;
  constexpr double f = 1.0 / 298.257223563;
  constexpr double e2 = f * (2.0 - f);
  constexpr double ep2 = e2 / (1.0 - e2);
  const double e1 = (1.0 - std::sqrt(1.0 - e2)) / (1.0 + std::sqrt(1.0 - e2));
  const double x = easting_m - 500000.0;
  const double m = northing_m / k0;
  const double mu = m / (a * (1.0 - e2 / 4.0 - 3.0 * e2 * e2 / 64.0 - 5.0 * e2 * e2 * e2 / 256.0));
  const double phi1 = mu + (3.0 * e1 / 2.0 - 27.0 * std::pow(e1, 3) / 32.0) * std::sin(2.0 * mu) +
                      (21.0 * e1 * e1 / 16.0 - 55.0 * std::pow(e1, 4) / 32.0) * std::sin(4.0 * mu) +
                      (151.0 * std::pow(e1, 3) / 96.0) * std::sin(6.0 * mu) +
                      (1097.0 * std::pow(e1, 4) / 512.0) * std::sin(8.0 * mu);
  const double s = std::sin(phi1);
  const double c = std::cos(phi1);
  const double t1 = std::tan(phi1) * std::tan(phi1);
  const double c1 = ep2 * c * c;
  const double n1 = a / std::sqrt(1.0 - e2 * s * s);
  const double r1 = a * (1.0 - e2) / std::pow(1.0 - e2 * s * s, 1.5);
  const double d = x / (n1 * k0);
  const double lat = phi1 - (n1 * std::tan(phi1) / r1) *
                                (d * d / 2.0 -
                                 (5.0 + 3.0 * t1 + 10.0 * c1 - 4.0 * c1 * c1 - 9.0 * ep2) * std::pow(d, 4) / 24.0 +
                                 (61.0 + 90.0 * t1 + 298.0 * c1 + 45.0 * t1 * t1 - 252.0 * ep2 - 3.0 * c1 * c1) *
                                     std::pow(d, 6) / 720.0);
  const double lon0 = (static_cast<double>(zone) * 6.0 - 183.0) * M_PI / 180.0;
  const double lon = lon0 + (d - (1.0 + 2.0 * t1 + c1) * std::pow(d, 3) / 6.0 +
                             (5.0 - 2.0 * c1 + 28.0 * t1 - 3.0 * c1 * c1 + 8.0 * ep2 + 24.0 * t1 * t1) *
                                 std::pow(d, 5) / 120.0) /
                                c;
  return LatLon{lat * 180.0 / M_PI, lon * 180.0 / M_PI};
}

// --- RobotcarWriter --------------------------------------------------------------------------------

RobotcarWriter::RobotcarWriter(fs::path root) : RobotcarWriter(std::move(root), Options{}) {}

const std::vector<std::string>& RobotcarWriter::log_entries() {
  static const std::vector<std::string> entries = {
      std::string(robotcar::kLdmrsTimestamps), std::string(robotcar::kStereoTimestamps), std::string(robotcar::kLdmrsDir),
      "stereo", "gps", "vo", "can", std::string(robotcar::kExtrinsicsDir), std::string(robotcar::kModelsDir)};
  return entries;
}

RobotcarWriter::RobotcarWriter(fs::path root, Options options) : root_(std::move(root)), options_(options) {
  std::error_code ec;
  for (const std::string& entry : log_entries()) {
    const fs::path p = root_ / entry;
    if (!fs::exists(fs::symlink_status(p, ec))) continue;
    if (!options_.replace_existing) {
      throw WriteError(root_.string() + ": already holds a log (" + entry +
                       "); write into a new folder, or remove that log first");
    }
    fs::remove_all(p, ec);
    if (ec) throw WriteError(p.string() + ": cannot remove the earlier log's entry: " + ec.message());
  }
  fs::create_directories(root_, ec);
  if (ec) throw WriteError(root_.string() + ": cannot create log folder: " + ec.message());
  ldmrs_.path = root_ / robotcar::kLdmrsTimestamps;
  stereo_.path = root_ / robotcar::kStereoTimestamps;
  ins_.path = root_ / robotcar::kInsCsv;
  ins_.header = std::string(robotcar::kInsHeader);
  vo_.path = root_ / robotcar::kVoCsv;
  vo_.header = std::string(robotcar::kVoHeader);
}

RobotcarWriter::~RobotcarWriter() {
  try {
    close();
  } catch (...) {  // NOLINT(bugprone-empty-catch): a destructor must not throw; close() reports
  }
}

void RobotcarWriter::check_increasing(LineFile& f, Timestamp t) {
  const std::int64_t us = to_micros(t);
  if (us <= f.last_us) {
    throw WriteError(f.path.string() + ": timestamp " + std::to_string(us) +
                     " does not follow the previous one (" + std::to_string(f.last_us) + ")");
  }
  f.last_us = us;
}

void RobotcarWriter::append_line(LineFile& f, const std::string& line) {
  if (f.fp == nullptr) {
    make_parent(f.path);
    f.fp = std::fopen(f.path.c_str(), "wb");
    if (f.fp == nullptr) throw WriteError(f.path.string() + ": cannot create: " + errno_text());
    if (!f.header.empty()) append_line(f, f.header);
  }
  const std::string whole = line + "\n";
  if (std::fwrite(whole.data(), 1, whole.size(), f.fp) != whole.size() || std::fflush(f.fp) != 0) {
    throw WriteError(f.path.string() + ": write failed: " + errno_text());
  }
}

void RobotcarWriter::write_png(const fs::path& file, const cv::Mat& img) {
  if (img.empty() || img.type() != CV_8UC1) {
    throw WriteError(file.string() + ": expected a non-empty 8-bit single-channel image");
  }
  // Reserve once for an uncompressed frame plus headers: no reallocation while encoding.
  const std::size_t raw = static_cast<std::size_t>(img.rows) * (static_cast<std::size_t>(img.cols) + 1) + 4096;
  if (png_buf_.capacity() < raw) png_buf_.reserve(raw + raw / 8);
  if (!encode_png(img, std::clamp(options_.png_compression, 0, 9), png_buf_)) {
    throw WriteError(file.string() + ": PNG encoding failed");
  }
  write_file_atomic(file, png_buf_, options_.fsync);
}

void RobotcarWriter::write_ldmrs(Timestamp t, std::span<const Eigen::Vector3d> points_m) {
  check_increasing(ldmrs_, t);
  std::vector<unsigned char> bytes;
  bytes.reserve(points_m.size() * robotcar::kLdmrsPointBytes);
  for (const Eigen::Vector3d& p : points_m) {
    append_f64_le(bytes, p.x());
    append_f64_le(bytes, p.y());
    append_f64_le(bytes, p.z());
  }
  const std::string ts = std::to_string(to_micros(t));
  write_file_atomic(root_ / robotcar::kLdmrsDir / (ts + ".bin"), bytes, options_.fsync);
  append_line(ldmrs_, ts + " " + std::to_string(options_.chunk));
  ++ldmrs_.count;
}

void RobotcarWriter::write_ldmrs(const LaserScan& scan) {
  std::vector<Eigen::Vector3d> pts;
  pts.reserve(scan.points.size());
  for (const LaserPoint& p : scan.points) pts.emplace_back(p.x_m, p.y_m, p.z_m);
  write_ldmrs(scan.stamp, pts);
}

void RobotcarWriter::write_stereo(Timestamp t, const cv::Mat& left, const cv::Mat& right) {
  check_increasing(stereo_, t);
  const std::string ts = std::to_string(to_micros(t));
  write_png(root_ / robotcar::kStereoLeftDir / (ts + ".png"), left);
  write_png(root_ / robotcar::kStereoRightDir / (ts + ".png"), right);
  append_line(stereo_, ts + " " + std::to_string(options_.chunk));
  ++stereo_.count;
}

void RobotcarWriter::write_stereo(const StereoPair& pair) { write_stereo(pair.stamp, pair.left, pair.right); }

void RobotcarWriter::write_ins(const InsPose& p) {
  check_increasing(ins_, p.stamp);
  const LatLon ll = utm_to_latlon(p.northing_m, p.easting_m, options_.utm_zone);
  const std::string status = p.solution_good ? std::string(robotcar::kInsSolutionGood) : "INS_SOLUTION_FREE";
  append_line(ins_, fmt("%lld,%s,%.10f,%.10f,%.6f,%.6f,%.6f,%.6f,%d%c,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f",
                        static_cast<long long>(to_micros(p.stamp)), status.c_str(), ll.latitude_deg,
                        ll.longitude_deg, -p.down_m, p.northing_m, p.easting_m, p.down_m, options_.utm_zone,
                        options_.utm_band, p.vel_north_mps, p.vel_east_mps, p.vel_down_mps, p.roll_rad,
                        p.pitch_rad, p.yaw_rad));
  ++ins_.count;
}

void RobotcarWriter::write_vo(Timestamp source, Timestamp destination, const robotcar::XyzRpy& r) {
  check_increasing(vo_, source);
  append_line(vo_, fmt("%lld,%lld,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f", static_cast<long long>(to_micros(source)),
                       static_cast<long long>(to_micros(destination)), r.x_m, r.y_m, r.z_m, r.roll_rad,
                       r.pitch_rad, r.yaw_rad));
  ++vo_.count;
}

void RobotcarWriter::flush() {
  for (LineFile* f : {&ldmrs_, &stereo_, &ins_, &vo_}) {
    if (f->fp == nullptr) continue;
    if (std::fflush(f->fp) != 0 || (options_.fsync && ::fsync(::fileno(f->fp)) != 0)) {
      throw WriteError(f->path.string() + ": flush failed: " + errno_text());
    }
  }
}

void RobotcarWriter::close_file(LineFile& f) {
  if (f.fp == nullptr) return;
  std::FILE* fp = f.fp;
  f.fp = nullptr;
  const bool synced = !options_.fsync || (std::fflush(fp) == 0 && ::fsync(::fileno(fp)) == 0);
  if (std::fclose(fp) != 0 || !synced) throw WriteError(f.path.string() + ": close failed: " + errno_text());
}

void RobotcarWriter::close() {
  // Close all four even when one fails, then report the first failure.
  std::string first_error;
  for (LineFile* f : {&ldmrs_, &stereo_, &ins_, &vo_}) {
    try {
      close_file(*f);
    } catch (const WriteError& e) {
      if (first_error.empty()) first_error = e.what();
    }
  }
  if (!first_error.empty()) throw WriteError(first_error);
}

}  // namespace evigrid::drivers::record
