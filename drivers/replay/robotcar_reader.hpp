// Reads a RobotCar log folder exactly as downloaded (robotcar-format.md) into core messages:
// stereo.timestamps + stereo/left|right/<ts>.png (raw Bayer GBRG), ldmrs.timestamps +
// ldmrs/<ts>.bin, gps/ins.csv, optionally vo/vo.csv; and the calibration (extrinsics/*.txt,
// models/*.txt, models/*_distortion_lut.bin) from a configurable folder.
//
// Error policy (documented, tested in tests/drivers/replay/test_robotcar_reader.cpp):
//  * an absent index or pose file (ldmrs.timestamps; stereo/stereo.timestamps and stereo.timestamps;
//    gps/ins.csv): the stream is empty, and a warning naming the path and what it means is always
//    logged and kept in missing_streams() (no poses at all when vo/vo.csv is absent too).
//  * fatal, LogError naming the file (and line): the folder has neither stereo.timestamps,
//    ldmrs.timestamps nor gps/ins.csv; ins.csv's header is not the 15-column one; a calibration file
//    is missing or malformed; a LUT whose size does not match the image size.
//  * counted skips, each logged (at most 20 per stream), kept in diagnostics() as "<file>:<line>: why"
//    and summarised per stream and kind with the first occurrence in fault_summary():
//    - index lines that do not parse (`skipped_lines`), in .timestamps, ins.csv and vo.csv;
//    - order: a .timestamps line listed out of order still names its file, so the index is sorted
//      (stable) and each such line reported (`reordered`); a repeated stamp is skipped, and so is a
//      single stamp later than the two lines after it (it jumped ahead; sorting it would stretch the
//      log to its time and blame every line up to it). In ins.csv
//      and vo.csv a row at or before the last kept one is skipped, and so is a row whose stamp is
//      later than both rows after it (a single stamp that jumped ahead costs that row only);
//    - a listed sample whose file is absent (chunk not downloaded): `skipped_missing`, reported once
//      per chunk number of the index ("chunk N not found", the summary counts the files); a file is
//      looked for under the stamp as written in the index (zero-padded in one release), then under
//      its integer form;
//    - a .bin whose size is not a multiple of 24 bytes ("<file>: byte offset N: ..."), a PNG that
//      is truncated or does not decode, left/right of different sizes, a pair whose size is not
//      Options::image_size when the distortion LUTs are loaded (else: not the first pair's size):
//      `skipped_bad`.
//  * a 0-byte .bin is an empty scan (the format allows it): read, counted in `empty`, the first named.
//  * INS gaps: consecutive ins.csv rows further apart than Options::ins_gap_warn are reported
//    (`ins_gaps`, with both line numbers); the rows are kept — PoseTrack decides which times have
//    no pose.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "drivers/common/robotcar_format.hpp"
#include "evigrid/geometry.hpp"
#include "evigrid/messages.hpp"
#include "evigrid/time.hpp"

namespace evigrid::drivers::replay {

/// A log or calibration file that cannot be used at all; the message names the file (and line).
class LogError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// What other parts need of the calibration: sensor -> vehicle poses, the wide pair's intrinsics
/// and baseline, and the rectification LUTs when the folder has them.
struct Calibration {
  Pose3 T_vehicle_ldmrs = Pose3::Identity();   // p_vehicle = T · p_ldmrs (extrinsics/ldmrs.txt)
  Pose3 T_vehicle_ins = Pose3::Identity();     // p_vehicle = T · p_ins (extrinsics/ins.txt)
  Pose3 T_vehicle_stereo = Pose3::Identity();  // extrinsics/stereo.txt (identity in the SDK)
  robotcar::XyzRpy ldmrs_xyzrpy;
  robotcar::XyzRpy ins_xyzrpy;
  robotcar::CameraModel left;   // models/stereo_wide_left.txt
  robotcar::CameraModel right;  // models/stereo_wide_right.txt
  double baseline_m = 0.0;      // right minus left camera-y translation of G_camera_image
  /// Rectification maps (CV_32FC1, image size) for cv::remap: source column / row per output
  /// pixel. Empty when models/stereo_wide_<side>_distortion_lut.bin is absent (images are then
  /// already rectified, as the simulator writes them).
  cv::Mat left_map_x, left_map_y, right_map_x, right_map_y;
  std::filesystem::path folder;  // where it was read from

  [[nodiscard]] bool has_lut() const { return !left_map_x.empty() && !right_map_x.empty(); }
};

/// Reads extrinsics/{ldmrs,ins}.txt (stereo.txt optional), models/stereo_wide_{left,right}.txt and
/// the LUTs when present. `image_size` is what a LUT must cover (XB3: 1280 x 960). Throws LogError.
Calibration load_calibration(const std::filesystem::path& folder,
                             cv::Size image_size = {robotcar::kXb3Width, robotcar::kXb3Height});
/// One extrinsics file: `x y z roll pitch yaw`. Throws LogError naming the file.
robotcar::XyzRpy read_extrinsics(const std::filesystem::path& file);
/// One camera model file: `fx fy cx cy`, then four rows of G_camera_image. Throws LogError.
robotcar::CameraModel read_camera_model(const std::filesystem::path& file);

/// One vo/vo.csv row: the transform from the source to the destination frame.
struct VoRow {
  Timestamp source;
  Timestamp destination;
  robotcar::XyzRpy relative;
  std::size_t line = 0;  // in vo/vo.csv (1-based), for messages about the row
};

/// Counts per stream.
struct StreamStats {
  std::uint64_t listed = 0;           // samples in the index (after skipped lines)
  std::uint64_t skipped_lines = 0;    // index lines refused (unparsable, repeated, out of order in a table)
  std::uint64_t reordered = 0;        // .timestamps lines listed out of order, put in their place (kept)
  std::uint64_t skipped_missing = 0;  // listed, file absent
  std::uint64_t skipped_bad = 0;      // file present but corrupt
  std::uint64_t read = 0;             // read successfully
  std::uint64_t empty = 0;            // of those, 0-byte .bin files (empty scans, allowed; warned once)
};

enum class ReadStatus : std::uint8_t { kOk, kMissing, kBad };

/// The reader's streams, for the per-stream log budget and the fault summary.
enum class LogStream : std::uint8_t { kLdmrs, kStereo, kIns, kVo };
inline constexpr std::size_t kLogStreams = 4;
const char* to_string(LogStream s);

/// One kind of fault of one stream: how often, and the first occurrence ("<file>:<line>: why").
struct FaultKind {
  LogStream stream = LogStream::kLdmrs;
  std::string kind;  // e.g. "unparsable line", "corrupt file", "chunk 3 not found"
  std::uint64_t count = 0;
  std::string first;
  bool counts_files = false;  // count is of files (absent chunks, empty scans), not of lines
};

class RobotcarLog {
 public:
  struct Options {
    /// Where extrinsics/ and models/ are; empty: the log folder itself (where `evigrid sim` writes
    /// them). For a downloaded RobotCar log point it at the SDK folder.
    std::filesystem::path calibration_dir;
    /// Pixel format the stereo PNGs hold (RobotCar: raw Bayer GBRG).
    PixelFormat stereo_format = PixelFormat::kBayerGB8;
    /// Consecutive INS rows further apart than this are reported as a gap [us].
    Micros ins_gap_warn{100'000};
    /// Image size a distortion LUT must cover (XB3: 1280 x 960).
    cv::Size image_size{robotcar::kXb3Width, robotcar::kXb3Height};
    /// How many diagnostic lines to keep (all are counted).
    std::size_t max_diagnostics = 200;
  };

  /// Indexes the log: parses the .timestamps files and loads ins.csv and vo.csv completely, and
  /// loads the calibration. Data files are opened only when read. Throws LogError.
  static RobotcarLog open(const std::filesystem::path& folder, const Options& options);
  static RobotcarLog open(const std::filesystem::path& folder) { return open(folder, Options{}); }

  [[nodiscard]] const std::filesystem::path& folder() const { return folder_; }
  [[nodiscard]] const Calibration& calibration() const { return calibration_; }
  [[nodiscard]] const std::vector<Timestamp>& ldmrs_stamps() const { return ldmrs_.stamps; }
  [[nodiscard]] const std::vector<Timestamp>& stereo_stamps() const { return stereo_.stamps; }
  [[nodiscard]] const std::vector<InsPose>& ins() const { return ins_; }
  [[nodiscard]] const std::vector<VoRow>& vo() const { return vo_; }
  /// The earliest stamp of any stream (INS, LD-MRS, stereo); none for an empty log.
  [[nodiscard]] std::optional<Timestamp> first_stamp() const;
  /// The latest stamp of any stream.
  [[nodiscard]] std::optional<Timestamp> last_stamp() const;

  /// Reads scan `index` into `out` (points in the scanner frame, x fwd / y right / z down, layer
  /// from layer_from_elevation; stamp = start = end = the listed time; seq = index). Reuses
  /// out.points' capacity. On kMissing / kBad, `out` is unspecified and the stats and diagnostics
  /// are updated; `why` (if given) receives the reason naming the file.
  ReadStatus read_ldmrs(std::size_t index, LaserScan& out, std::string* why = nullptr);
  /// Reads pair `index` into `out` (left/right CV_8UC1, reusing their buffers when the size matches).
  ReadStatus read_stereo(std::size_t index, StereoPair& out, std::string* why = nullptr);

  [[nodiscard]] const StreamStats& ldmrs_stats() const { return ldmrs_stats_; }
  [[nodiscard]] const StreamStats& stereo_stats() const { return stereo_stats_; }
  [[nodiscard]] const StreamStats& ins_stats() const { return ins_stats_; }
  [[nodiscard]] const StreamStats& vo_stats() const { return vo_stats_; }
  /// INS gaps longer than Options::ins_gap_warn.
  [[nodiscard]] std::uint64_t ins_gaps() const { return ins_gaps_; }
  /// One line per absent index or pose file (ldmrs.timestamps, stereo.timestamps, gps/ins.csv),
  /// naming the path looked for and what its absence means; also in diagnostics(), always logged.
  [[nodiscard]] const std::vector<std::string>& missing_streams() const { return missing_streams_; }
  /// Where the stereo index is read from: stereo/stereo.timestamps when it exists (the SDK's
  /// play_images.py looks there first), else <folder>/stereo.timestamps.
  static std::filesystem::path stereo_timestamps_file(const std::filesystem::path& folder);
  /// Every kind of fault met so far, per stream, with its count and first occurrence, in the order
  /// first met (for the summary at the end of a replay: later faults are not all logged).
  [[nodiscard]] const std::vector<FaultKind>& fault_summary() const { return faults_; }
  /// "<file>:<line>: reason" (or "<file>: byte offset N: reason"), in the order found.
  [[nodiscard]] const std::vector<std::string>& diagnostics() const { return diagnostics_; }

  [[nodiscard]] std::filesystem::path ldmrs_file(std::size_t index) const;
  [[nodiscard]] std::filesystem::path stereo_file(std::size_t index, bool right) const;

 private:
  RobotcarLog() = default;
  /// Counts `message` under (stream, kind); true when it is the first of that kind.
  bool tally(LogStream s, std::string_view kind, const std::string& message, bool counts_files = false);
  /// Counted under (stream, kind) with `first` as its first occurrence; `message` logged and kept
  /// for the first of the kind only (outside the stream's budget: one line per kind).
  void note_first(LogStream s, std::string_view kind, const std::string& first, bool counts_files,
                  const std::string& message);
  /// A counted fault: kept, summarised, logged within the stream's budget.
  void note(LogStream s, std::string_view kind, const std::string& message);
  void missing(LogStream s, const std::string& message);
  /// A listed sample without its file: reported once per download chunk.
  void missing_sample(LogStream s, std::uint32_t chunk, const std::string& why);
  void report_missing_streams(const std::filesystem::path& stereo_index);
  /// A data stream's samples as its .timestamps file lists them, in time order, one entry per index.
  struct SampleIndex {
    std::vector<Timestamp> stamps;
    // Digits of each stamp as the index wrote it when zero-padded (one release pads them), else 0.
    std::vector<std::uint8_t> widths;
    std::vector<std::uint32_t> chunks;  // download chunk per stamp (0: not given)
  };
  void index_timestamps(LogStream stream, const std::filesystem::path& file, SampleIndex& out, StreamStats& stats);
  void load_ins(const std::filesystem::path& file);
  void load_vo(const std::filesystem::path& file);
  /// path_ = <folder>/<dir>/<stamp in µs, zero-padded to `width` as listed><ext>, without allocating;
  /// the unpadded name when only that file exists.
  void data_path(std::string_view dir, Timestamp t, std::uint8_t width, std::string_view ext);
  bool read_file(const std::string& file, std::string& why, bool& missing);
  /// Decodes the PNG in buffer_ (read from `file`) into `into` with libpng.
  bool decode_png(const std::string& file, cv::Mat& into, std::string& why);

  std::filesystem::path folder_;
  Options options_;
  Calibration calibration_;
  SampleIndex ldmrs_, stereo_;
  std::vector<InsPose> ins_;
  std::vector<VoRow> vo_;
  StreamStats ldmrs_stats_, stereo_stats_, ins_stats_, vo_stats_;
  std::uint64_t ins_gaps_ = 0;
  std::vector<std::string> diagnostics_;
  std::vector<std::string> missing_streams_;
  std::vector<FaultKind> faults_;
  cv::Size stereo_size_;    // of the first pair read (what later pairs must have without a LUT)
  std::string first_pair_;  // its left file
  std::size_t logged_[kLogStreams] = {};  // faults logged per stream (LogStream)
  std::vector<unsigned char> buffer_;  // file bytes, reused between reads
  std::string folder_string_;          // folder_ as text, for data_path()
  std::string path_;                   // the data file being read (capacity reserved at open)
  std::string dir_;                    // its folder, for data_path()
  static constexpr std::size_t kPngArenaBytes = 512 * 1024;  // libpng + zlib state of one image (~50 KB)
  std::vector<unsigned char> png_arena_;
  std::uint64_t png_arena_overflows_ = 0;  // libpng requests beyond the arena (served by malloc)
  struct SideDecoder;  // decodes the right image of a pair on its own thread
  static void destroy_side(SideDecoder* d);
  std::unique_ptr<SideDecoder, void (*)(SideDecoder*)> side_{nullptr, &destroy_side};
};

}  // namespace evigrid::drivers::replay
