// RobotCar log reader: indexing, ins.csv/vo.csv parsing, calibration, and the per-sample reads.
// The error policy is documented in robotcar_reader.hpp.
#include "drivers/replay/robotcar_reader.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <string_view>
#include <thread>
#include <mutex>
#include <condition_variable>
#include <utility>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <png.h>
#include <spdlog/spdlog.h>

#include "drivers/common/distortion_lut.hpp"
#include "drivers/common/text_fields.hpp"
#include "evigrid/ldmrs_geometry.hpp"

namespace evigrid::drivers::replay {
namespace fs = std::filesystem;

namespace {

constexpr std::size_t kLoggedDiagnostics = 20;  // per stream, logged at warn level; the rest only counted
constexpr std::string_view kStereoDir = "stereo";  // parent of stereo/left|right (robotcar-format.md)

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r' || s.back() == '\n')) {
    s.remove_suffix(1);
  }
  return s;
}

bool parse_int(std::string_view s, std::int64_t& out) {
  s = trim(s);
  if (s.empty()) return false;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc{} && ptr == s.data() + s.size();
}

/// ins.csv's columns by number (robotcar-format.md counts them from 0).
constexpr std::string_view kInsColumnNames[] = {
    "timestamp",      "ins_status",    "latitude",      "longitude", "altitude", "northing", "easting", "down",
    "utm_zone",       "velocity_north", "velocity_east", "velocity_down", "roll",   "pitch",    "yaw"};

/// `s` with bytes outside printable ASCII written as \xNN, so a message shows what the file holds.
std::string printable(std::string_view s) {
  std::string out;
  for (const char ch : s) {
    const auto b = static_cast<unsigned char>(ch);
    if (b >= 0x20 && b < 0x7F) {
      out += ch;
    } else {
      static constexpr char kHex[] = "0123456789ABCDEF";
      out += "\\x";
      out += kHex[b >> 4U];
      out += kHex[b & 0xFU];
    }
  }
  return out;
}

/// `line` without a UTF-8 byte order mark (an editor's export may start the file with one).
std::string_view without_bom(std::string_view line) {
  if (line.starts_with("\xEF\xBB\xBF")) line.remove_prefix(3);
  return line;
}

/// The digit count of a zero-padded timestamp token as written (one release pads them), else 0.
std::uint8_t written_width(std::string_view token) {
  token = trim(token);
  if (token.size() < 2 || token.front() != '0' || token.size() > 23) return 0;
  return static_cast<std::uint8_t>(token.size());
}

bool parse_double(std::string_view s, double& out) {
  s = trim(s);
  if (s.empty()) return false;
  if (s.front() == '+') s.remove_prefix(1);
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc{} && ptr == s.data() + s.size() && std::isfinite(out);
}

/// Splits on `sep` into at most `max_fields` + 1 fields (the extra one signals too many columns).
std::size_t split(std::string_view line, char sep, std::string_view* fields, std::size_t max_fields) {
  std::size_t n = 0;
  while (n <= max_fields) {
    const std::size_t pos = line.find(sep);
    if (n == max_fields) return n + 1;
    fields[n++] = line.substr(0, pos);
    if (pos == std::string_view::npos) return n;
    line.remove_prefix(pos + 1);
  }
  return n;
}

using robotcar::f64_le;

std::string loc(const fs::path& file, std::size_t line) { return file.string() + ":" + std::to_string(line); }

/// Reads `count` numbers from one line of a calibration file.
void numbers_on_line(const fs::path& file, std::size_t line_no, const std::string& line, std::size_t count,
                     double* out, const char* expected) {
  const auto tok = split_blank(line);
  if (tok.size() != count) {
    throw LogError(loc(file, line_no) + ": expected " + expected + " (" + std::to_string(count) +
                   " numbers), found " + std::to_string(tok.size()) + " fields");
  }
  for (std::size_t i = 0; i < count; ++i) {
    if (!parse_double(tok[i], out[i])) {
      throw LogError(loc(file, line_no) + ": '" + std::string(tok[i]) + "' is not a number");
    }
  }
}

std::vector<std::string> non_empty_lines(const fs::path& file, const char* what) {
  std::ifstream in(file);
  if (!in) {
    throw LogError(file.string() + ": cannot open " + what +
                   " (for a downloaded RobotCar log set replay.calibration_dir to the SDK folder)");
  }
  std::vector<std::string> lines;
  std::string line;
  while (std::getline(in, line)) {
    if (!trim(line).empty()) lines.push_back(line);
  }
  return lines;
}

/// A camera's distortion LUT when the log has one (none: the maps stay empty).
void load_lut(const fs::path& file, cv::Size size, cv::Mat& map_x, cv::Mat& map_y) {
  std::error_code ec;
  if (!fs::exists(file, ec)) return;
  try {
    read_distortion_lut(file, size, map_x, map_y);
  } catch (const std::runtime_error& e) {
    throw LogError(e.what());
  }
}

}  // namespace

// --- calibration ----------------------------------------------------------------------------------

robotcar::XyzRpy read_extrinsics(const fs::path& file) {
  const auto lines = non_empty_lines(file, "extrinsics");
  if (lines.empty()) throw LogError(file.string() + ":1: empty; expected 'x y z roll pitch yaw'");
  double v[6];
  numbers_on_line(file, 1, lines[0], 6, v, "'x y z roll pitch yaw'");
  return robotcar::XyzRpy{v[0], v[1], v[2], v[3], v[4], v[5]};
}

robotcar::CameraModel read_camera_model(const fs::path& file) {
  const auto lines = non_empty_lines(file, "camera model");
  if (lines.size() < 5) {
    throw LogError(file.string() + ":" + std::to_string(lines.size() + 1) +
                   ": expected 'fx fy cx cy' and four rows of G_camera_image, file ends early");
  }
  robotcar::CameraModel m;
  double k[4];
  numbers_on_line(file, 1, lines[0], 4, k, "'fx fy cx cy'");
  m.fx_px = k[0];
  m.fy_px = k[1];
  m.cx_px = k[2];
  m.cy_px = k[3];
  for (int r = 0; r < 4; ++r) {
    double row[4];
    numbers_on_line(file, static_cast<std::size_t>(r) + 2, lines[static_cast<std::size_t>(r) + 1], 4, row,
                    "a row of G_camera_image");
    for (int c = 0; c < 4; ++c) m.G_camera_image(r, c) = row[c];
  }
  if (!(m.fx_px > 0.0 && m.fy_px > 0.0)) throw LogError(file.string() + ":1: focal lengths must be positive");
  return m;
}

Calibration load_calibration(const fs::path& folder, cv::Size image_size) {
  Calibration c;
  c.folder = folder;
  const fs::path ext = folder / robotcar::kExtrinsicsDir;
  const fs::path models = folder / robotcar::kModelsDir;
  c.ldmrs_xyzrpy = read_extrinsics(ext / "ldmrs.txt");
  c.ins_xyzrpy = read_extrinsics(ext / "ins.txt");
  c.T_vehicle_ldmrs = c.ldmrs_xyzrpy.pose();
  c.T_vehicle_ins = c.ins_xyzrpy.pose();
  std::error_code ec;
  if (fs::exists(ext / "stereo.txt", ec)) c.T_vehicle_stereo = read_extrinsics(ext / "stereo.txt").pose();
  c.left = read_camera_model(models / "stereo_wide_left.txt");
  c.right = read_camera_model(models / "stereo_wide_right.txt");
  c.baseline_m = c.right.G_camera_image(1, 3) - c.left.G_camera_image(1, 3);
  if (!(c.baseline_m > 0.0)) {
    throw LogError((models / "stereo_wide_right.txt").string() +
                   ":3: the right camera must sit to the right of the left one (positive baseline)");
  }
  load_lut(models / "stereo_wide_left_distortion_lut.bin", image_size, c.left_map_x, c.left_map_y);
  load_lut(models / "stereo_wide_right_distortion_lut.bin", image_size, c.right_map_x, c.right_map_y);
  if (c.left_map_x.empty() != c.right_map_x.empty()) {
    throw LogError(models.string() + ": a distortion LUT for only one of the two wide cameras");
  }
  return c;
}

// --- indexing -------------------------------------------------------------------------------------

namespace {
/// Why row i of a table whose stamps must increase strictly is dropped (nullptr: kept), given the
/// last kept stamp. A row at or before the last kept one goes; so does a row later than the two
/// rows after it while the next one is after the last kept row: a single stamp that jumped ahead (a
/// typo, a clock glitch) then costs that row only, not every row up to the time it jumped to. The
/// rows of a table (unlike index lines) carry their values, so a misplaced row is dropped, not moved.
const char* order_fault(const std::vector<std::int64_t>& ts, std::size_t i, std::int64_t last) {
  if (ts[i] <= last) return "does not increase";
  if (i + 1 < ts.size() && ts[i + 1] < ts[i] && ts[i + 1] > last && (i + 2 >= ts.size() || ts[i + 2] < ts[i])) {
    return "jumps ahead of the rows after it";
  }
  return nullptr;
}
}  // namespace

const char* to_string(LogStream s) {
  switch (s) {
    case LogStream::kLdmrs: return "ldmrs";
    case LogStream::kStereo: return "stereo";
    case LogStream::kIns: return "ins";
    case LogStream::kVo: return "vo";
  }
  return "?";
}

bool RobotcarLog::tally(LogStream s, std::string_view kind, const std::string& message, bool counts_files) {
  for (FaultKind& f : faults_) {
    if (f.stream == s && f.kind == kind) {
      ++f.count;
      return false;
    }
  }
  faults_.push_back(FaultKind{s, std::string(kind), 1, message, counts_files});
  return true;
}

void RobotcarLog::note(LogStream s, std::string_view kind, const std::string& message) {
  tally(s, kind, message);
  if (diagnostics_.size() < options_.max_diagnostics) diagnostics_.push_back(message);
  // One budget per stream: a flood of bad index lines must not hide the first fault of another
  // stream (fault_summary() keeps the first of each kind anyway).
  static_assert(kLoggedDiagnostics > 0);
  std::size_t& logged = logged_[static_cast<std::size_t>(s)];
  if (logged < kLoggedDiagnostics) {
    spdlog::warn("replay: {}", message);
    if (++logged == kLoggedDiagnostics) {
      spdlog::warn("replay: further {} faults are counted but not logged (summary at the end)", to_string(s));
    }
  }
}

void RobotcarLog::missing(LogStream s, const std::string& message) {
  // Always logged and kept, outside the rate limit: an absent stream is one line, and the reason a
  // replay maps nothing (the RobotCar GPS/INS is a separate download).
  tally(s, "file absent", message);
  missing_streams_.push_back(message);
  if (diagnostics_.size() < options_.max_diagnostics) diagnostics_.push_back(message);
  spdlog::warn("replay: {}", message);
}

void RobotcarLog::note_first(LogStream s, std::string_view kind, const std::string& first, bool counts_files,
                             const std::string& message) {
  if (!tally(s, kind, first, counts_files)) return;
  if (diagnostics_.size() < options_.max_diagnostics) diagnostics_.push_back(message);
  spdlog::warn("replay: {}: {}", to_string(s), message);
}

void RobotcarLog::missing_sample(LogStream s, std::uint32_t chunk, const std::string& why) {
  // As the SDK does, once per download chunk that is absent, not once per file; the summary
  // counts the files.
  const std::string kind = chunk == 0 ? std::string("listed but absent (no chunk number)")
                                      : "chunk " + std::to_string(chunk) + " not found";
  note_first(s, kind, why, /*counts_files=*/true, kind + " (first: " + why + ")");
}

void RobotcarLog::index_timestamps(LogStream stream, const fs::path& file, SampleIndex& out, StreamStats& stats) {
  std::ifstream in(file);
  if (!in) return;  // absent: the stream is empty (open() reports it)
  std::string line;
  std::size_t line_no = 0;
  struct Entry {
    std::int64_t ts;
    std::size_t line;
    std::uint8_t width;
    std::uint32_t chunk;
  };
  std::vector<Entry> entries;
  std::int64_t latest = INT64_MIN;
  std::size_t latest_line = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (trim(line).empty()) continue;
    const auto tok = split_blank(line);
    std::int64_t ts = 0;
    std::int64_t chunk = 0;
    if (tok.empty() || tok.size() > 2 || !parse_int(tok[0], ts) || (tok.size() == 2 && !parse_int(tok[1], chunk))) {
      ++stats.skipped_lines;
      note(stream, "unparsable line", loc(file, line_no) + ": expected '<timestamp> <chunk>', got '" + std::string(trim(line)) +
           "': line skipped");
      continue;
    }
    const auto chunk_no = chunk > 0 && chunk <= INT32_MAX ? static_cast<std::uint32_t>(chunk) : 0U;
    entries.push_back(Entry{ts, line_no, written_width(tok[0]), chunk_no});
  }
  // A single stamp that jumped ahead of the two lines after it is skipped, as in the tables (else
  // sorting would report every line up to the time it jumped to, and stretch the log to it). Any
  // other line listed out of order (a swapped pair) still names its file: it is sorted into place
  // instead of refused, and reported. Stable, so of equal stamps the first listed is kept.
  std::vector<std::int64_t> stamps(entries.size());
  for (std::size_t i = 0; i < entries.size(); ++i) stamps[i] = entries[i].ts;
  std::size_t kept = 0;
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const Entry& e = entries[i];
    if (i + 2 < entries.size() && e.ts > latest && order_fault(stamps, i, latest) != nullptr) {
      ++stats.skipped_lines;
      note(stream, "jumped ahead", loc(file, e.line) + ": timestamp " + std::to_string(e.ts) +
                                       " jumps ahead of the lines after it: line skipped");
      continue;
    }
    if (e.ts < latest) {
      ++stats.reordered;
      note(stream, "listed out of order", loc(file, e.line) + ": timestamp " + std::to_string(e.ts) +
                                              " is listed after a later one (line " + std::to_string(latest_line) +
                                              ": " + std::to_string(latest) + "): put in its place");
    } else if (e.ts > latest) {
      latest = e.ts;
      latest_line = e.line;
    }
    entries[kept++] = e;
  }
  entries.resize(kept);
  std::stable_sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) { return a.ts < b.ts; });
  std::size_t kept_line = 0;
  for (const Entry& e : entries) {
    if (!out.stamps.empty() && to_micros(out.stamps.back()) == e.ts) {
      ++stats.skipped_lines;
      note(stream, "repeated stamp", loc(file, e.line) + ": timestamp " + std::to_string(e.ts) + " repeats line " + std::to_string(kept_line) +
           ": line skipped");
      continue;
    }
    kept_line = e.line;
    out.stamps.push_back(from_micros(e.ts));
    out.widths.push_back(e.width);
    out.chunks.push_back(e.chunk);
  }
  stats.listed = out.stamps.size();
}

void RobotcarLog::load_ins(const fs::path& file) {
  std::ifstream in(file);
  if (!in) return;
  std::string line;
  std::size_t line_no = 1;
  const bool got = static_cast<bool>(std::getline(in, line));
  // A byte order mark (a spreadsheet's export) is dropped; a trailing comma is reported with the rows.
  std::string_view header = trim(without_bom(line));
  const bool header_comma = header.ends_with(',');
  if (header_comma) header.remove_suffix(1);
  if (!got || header != robotcar::kInsHeader) {
    throw LogError(loc(file, 1) + ": expected the 15-column header '" + std::string(robotcar::kInsHeader) +
                   "', found " + (got ? "'" + printable(line.substr(0, 200)) + "'" : std::string("an empty file")));
  }
  static constexpr const char* kTrailingComma =
      ": the line ends with a comma (an empty 16th column): ignored; further such lines are only counted";
  std::size_t trailing_commas = 0;
  if (header_comma) {
    ++trailing_commas;
    note(LogStream::kIns, "trailing comma", loc(file, 1) + kTrailingComma);
  }
  std::vector<std::int64_t> stamps;  // of the rows that parse, in file order
  std::vector<std::size_t> lines;
  std::vector<InsPose> rows;
  std::string_view f[robotcar::kInsColumns + 1];
  while (std::getline(in, line)) {
    ++line_no;
    std::string_view row = trim(line);
    if (row.empty()) continue;
    std::size_t n = split(row, ',', f, robotcar::kInsColumns);
    if (n > static_cast<std::size_t>(robotcar::kInsColumns) && row.back() == ',' &&
        split(row.substr(0, row.size() - 1), ',', f, robotcar::kInsColumns) ==
            static_cast<std::size_t>(robotcar::kInsColumns)) {
      // An exporter that ends every row with a comma: the data are intact, said once, not per row.
      row.remove_suffix(1);
      n = static_cast<std::size_t>(robotcar::kInsColumns);
      if (trailing_commas++ == 0) {
        note(LogStream::kIns, "trailing comma", loc(file, line_no) + kTrailingComma);
      } else {
        tally(LogStream::kIns, "trailing comma", std::string());
      }
    }
    const auto bad = [&](const std::string& why) {
      ++ins_stats_.skipped_lines;
      note(LogStream::kIns, "bad row", loc(file, line_no) + ": " + why + ": row skipped");
    };
    if (n != static_cast<std::size_t>(robotcar::kInsColumns)) {
      bad("expected 15 columns, found " + (n > static_cast<std::size_t>(robotcar::kInsColumns)
                                                ? std::string("more")
                                                : std::to_string(n)));
      continue;
    }
    std::int64_t ts = 0;
    double v[15];
    bool ok = parse_int(f[0], ts);
    int bad_col = ok ? -1 : 0;
    for (int c = 2; ok && c < 15; ++c) {
      if (c == 8) continue;  // utm_zone (text)
      if (!parse_double(f[c], v[c])) {
        ok = false;
        bad_col = c;
      }
    }
    if (!ok) {
      bad("column " + std::to_string(bad_col) + " (" + std::string(kInsColumnNames[bad_col]) +
          ", counted from 0 as in robotcar-format.md) ('" + std::string(trim(f[bad_col])) + "') is not a number");
      continue;
    }
    InsPose p;
    p.stamp = from_micros(ts);
    p.solution_good = trim(f[1]) == robotcar::kInsSolutionGood;
    p.northing_m = v[5];
    p.easting_m = v[6];
    p.down_m = v[7];
    p.vel_north_mps = v[9];
    p.vel_east_mps = v[10];
    p.vel_down_mps = v[11];
    p.roll_rad = v[12];
    p.pitch_rad = v[13];
    p.yaw_rad = v[14];
    stamps.push_back(ts);
    lines.push_back(line_no);
    rows.push_back(p);
  }
  std::int64_t last = INT64_MIN;
  std::size_t last_line = 0;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const std::int64_t ts = stamps[i];
    if (const char* fault = order_fault(stamps, i, last)) {
      ++ins_stats_.skipped_lines;
      note(LogStream::kIns, "out of order", loc(file, lines[i]) + ": timestamp " + std::to_string(ts) + " " + fault + " (last kept: line " +
           std::to_string(last_line) + ", " + std::to_string(last) + "): row skipped");
      continue;
    }
    if (last != INT64_MIN && Micros{ts - last} > options_.ins_gap_warn) {
      ++ins_gaps_;
      note(LogStream::kIns, "INS gap", file.string() + ":" + std::to_string(last_line) + "-" + std::to_string(lines[i]) + ": INS gap of " +
           std::to_string(static_cast<double>(ts - last) * 1e-6) + " s (rows kept; no pose inside the gap "
           "beyond poses.max_gap)");
    }
    last = ts;
    last_line = lines[i];
    rows[i].seq = ins_.size();
    ins_.push_back(rows[i]);
  }
  ins_stats_.listed = ins_.size();
  ins_stats_.read = ins_.size();
}

void RobotcarLog::load_vo(const fs::path& file) {
  std::ifstream in(file);
  if (!in) return;
  std::string line;
  std::size_t line_no = 0;
  std::string_view f[robotcar::kVoColumns + 1];
  static constexpr const char* kColumn[] = {"source_timestamp", "destination_timestamp", "x", "y", "z",
                                            "roll", "pitch", "yaw"};
  std::vector<std::int64_t> stamps;  // sources of the rows that parse, in file order
  std::vector<VoRow> rows;           // (each with its line)
  while (std::getline(in, line)) {
    ++line_no;
    const std::string_view row = trim(line_no == 1 ? without_bom(line) : std::string_view(line));
    if (line_no == 1) {
      // The header's spelling varies between releases, so any non-numeric first line is taken as
      // the header; a first line that starts with a number is a row of a file without one, kept
      // (and reported: the file is not as the dataset writes it).
      std::int64_t probe = 0;
      if (!parse_int(row.substr(0, row.find(',')), probe)) continue;
      note(LogStream::kVo, "no header", loc(file, 1) + ": no header '" + std::string(robotcar::kVoHeader) +
                                            "': line 1 read as a row");
    }
    if (row.empty()) continue;
    std::int64_t src = 0;
    std::int64_t dst = 0;
    double v[6];
    const std::size_t n = split(row, ',', f, robotcar::kVoColumns);
    std::string why;
    if (n != static_cast<std::size_t>(robotcar::kVoColumns)) {
      why = "expected 8 columns, found " + (n > static_cast<std::size_t>(robotcar::kVoColumns) ? std::string("more")
                                                                                          : std::to_string(n));
    } else {
      for (int c = 0; why.empty() && c < 8; ++c) {
        const bool ok = c == 0 ? parse_int(f[0], src) : c == 1 ? parse_int(f[1], dst) : parse_double(f[c], v[c - 2]);
        if (!ok) {
          why = "column " + std::to_string(c) + " (" + kColumn[c] + ", counted from 0) ('" +
                std::string(trim(f[c])) + "') is not " + (c < 2 ? "an integer timestamp" : "a number");
        }
      }
    }
    if (!why.empty()) {
      ++vo_stats_.skipped_lines;
      note(LogStream::kVo, "bad row", loc(file, line_no) + ": " + why + ": row skipped");
      continue;
    }
    stamps.push_back(src);
    rows.push_back(VoRow{from_micros(src), from_micros(dst), robotcar::XyzRpy{v[0], v[1], v[2], v[3], v[4], v[5]},
                         line_no});
  }
  std::int64_t last = INT64_MIN;
  std::size_t last_line = 0;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (const char* fault = order_fault(stamps, i, last)) {
      ++vo_stats_.skipped_lines;
      note(LogStream::kVo, "out of order", loc(file, rows[i].line) + ": source timestamp " + std::to_string(stamps[i]) + " " + fault + " (last kept: line " +
           std::to_string(last_line) + "): row skipped");
      continue;
    }
    last = stamps[i];
    last_line = rows[i].line;
    vo_.push_back(rows[i]);
  }
  vo_stats_.listed = vo_.size();
  vo_stats_.read = vo_.size();
}

fs::path RobotcarLog::stereo_timestamps_file(const fs::path& folder) {
  // The SDK's play_images.py looks for <camera>.timestamps next to the camera folders
  // (stereo/stereo.timestamps) first, then in the log root (where the downloads put it); so do we.
  std::error_code ec;
  const fs::path inside = folder / kStereoDir / robotcar::kStereoTimestamps;
  if (fs::is_regular_file(inside, ec)) return inside;
  return folder / robotcar::kStereoTimestamps;
}

namespace {
/// True when `dir` holds at least one file ending in `ext`.
bool has_file_with_extension(const fs::path& dir, std::string_view ext) {
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    if (it->path().extension() == ext) return true;
  }
  return false;
}
}  // namespace

void RobotcarLog::report_missing_streams(const fs::path& stereo_index) {
  std::error_code ec;
  const fs::path ldmrs_index = folder_ / robotcar::kLdmrsTimestamps;
  if (!fs::exists(ldmrs_index, ec)) {
    missing(LogStream::kLdmrs, ldmrs_index.string() + ": absent: no LD-MRS scans are replayed" +
            (has_file_with_extension(folder_ / robotcar::kLdmrsDir, ".bin")
                 ? std::string(" (") + std::string(robotcar::kLdmrsDir) + "/ holds .bin files, but without the index "
                   "they have no listed time)"
                 : std::string()));
  }
  if (!fs::exists(stereo_index, ec)) {
    missing(LogStream::kStereo, (folder_ / kStereoDir / robotcar::kStereoTimestamps).string() + " and " +
            stereo_index.string() + ": both absent: no stereo pairs are replayed" +
            (has_file_with_extension(folder_ / robotcar::kStereoLeftDir, ".png")
                 ? std::string(" (") + std::string(robotcar::kStereoLeftDir) + "/ holds PNGs, but without the index "
                   "they have no listed time)"
                 : std::string()));
  }
  const fs::path ins = folder_ / robotcar::kInsCsv;
  const fs::path vo = folder_ / robotcar::kVoCsv;
  if (!fs::exists(ins, ec)) {
    // vo.csv is optional beside ins.csv, so its absence alone is no warning.
    missing(LogStream::kIns, ins.string() + ": absent (the GPS/INS is a separate download): no INS poses" +
            (fs::exists(vo, ec) ? std::string("; poses come from ") + vo.string() + " only"
                                : std::string(" and ") + vo.string() + " absent too: no poses: nothing can be mapped"));
  }
}

RobotcarLog RobotcarLog::open(const fs::path& folder, const Options& options) {
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) throw LogError(folder.string() + ": not a folder");
  const bool any = fs::exists(stereo_timestamps_file(folder), ec) ||
                   fs::exists(folder / robotcar::kLdmrsTimestamps, ec) || fs::exists(folder / robotcar::kInsCsv, ec);
  if (!any) {
    throw LogError(folder.string() + ": not a RobotCar log folder (no stereo.timestamps, ldmrs.timestamps or gps/ins.csv)");
  }
  RobotcarLog log;
  log.folder_ = folder;
  log.folder_string_ = folder.string();
  log.path_.reserve(log.folder_string_.size() + 64);  // data_path() never reallocates it
  log.dir_.reserve(log.folder_string_.size() + 64);
  log.buffer_.reserve(std::size_t{4} << 20);  // a 1280x960 8-bit PNG is at most ~1.3 MB
  log.options_ = options;
  log.calibration_ = load_calibration(options.calibration_dir.empty() ? folder : options.calibration_dir,
                                     options.image_size);
  log.index_timestamps(LogStream::kLdmrs, folder / robotcar::kLdmrsTimestamps, log.ldmrs_, log.ldmrs_stats_);
  const fs::path stereo_index = stereo_timestamps_file(folder);
  log.index_timestamps(LogStream::kStereo, stereo_index, log.stereo_, log.stereo_stats_);
  log.load_ins(folder / robotcar::kInsCsv);
  log.load_vo(folder / robotcar::kVoCsv);
  log.report_missing_streams(stereo_index);
  return log;
}

std::optional<Timestamp> RobotcarLog::first_stamp() const {
  std::optional<Timestamp> t;
  const auto consider = [&](Timestamp s) {
    if (!t || s < *t) t = s;
  };
  if (!ins_.empty()) consider(ins_.front().stamp);
  if (!ldmrs_.stamps.empty()) consider(ldmrs_.stamps.front());
  if (!stereo_.stamps.empty()) consider(stereo_.stamps.front());
  return t;
}

std::optional<Timestamp> RobotcarLog::last_stamp() const {
  std::optional<Timestamp> t;
  const auto consider = [&](Timestamp s) {
    if (!t || s > *t) t = s;
  };
  if (!ins_.empty()) consider(ins_.back().stamp);
  if (!ldmrs_.stamps.empty()) consider(ldmrs_.stamps.back());
  if (!stereo_.stamps.empty()) consider(stereo_.stamps.back());
  return t;
}

// --- reading samples ------------------------------------------------------------------------------

namespace {
bool absent(const std::string& file) {
  struct stat st {};
  return ::stat(file.c_str(), &st) != 0 && errno == ENOENT;
}

/// <dir>/<stamp><ext> into `path` (its capacity reused): the stamp zero-padded to `width` digits as
/// the index wrote it (play_images.py names files by the token as written); when that file is absent
/// but the integer form exists (build_pointcloud.py uses str(int(token))), the integer form.
void sample_path(std::string& path, std::string_view dir_prefix, Timestamp t, std::uint8_t width,
                 std::string_view ext) {
  path.assign(dir_prefix);
  char digits[24];
  const auto r = std::to_chars(digits, digits + sizeof(digits), to_micros(t));
  const auto n = static_cast<std::size_t>(r.ptr - digits);
  const std::size_t stamp_at = path.size();
  const std::size_t w = width;
  const std::size_t pad = w > n ? w - n : 0;
  path.append(pad, '0');
  path.append(digits, r.ptr);
  path += ext;
  if (pad == 0 || !absent(path)) return;  // unpadded (the usual case): no extra system call
  path.erase(stamp_at, pad);
  if (absent(path)) path.insert(stamp_at, pad, '0');  // neither exists: report the name as listed
}
}  // namespace

fs::path RobotcarLog::ldmrs_file(std::size_t index) const {
  std::string p;
  sample_path(p, (folder_ / robotcar::kLdmrsDir).string() + "/", ldmrs_.stamps.at(index), ldmrs_.widths.at(index),
              ".bin");
  return p;
}

fs::path RobotcarLog::stereo_file(std::size_t index, bool right) const {
  std::string p;
  sample_path(p, (folder_ / (right ? robotcar::kStereoRightDir : robotcar::kStereoLeftDir)).string() + "/",
              stereo_.stamps.at(index), stereo_.widths.at(index), ".png");
  return p;
}

void RobotcarLog::data_path(std::string_view dir, Timestamp t, std::uint8_t width, std::string_view ext) {
  // Into buffers reserved at open(): building a fs::path per frame would allocate.
  dir_.assign(folder_string_);
  dir_ += '/';
  dir_ += dir;
  dir_ += '/';
  sample_path(path_, dir_, t, width, ext);
}

namespace {
/// The whole file into `bytes` (capacity reused).
bool read_whole_file(const std::string& file, std::vector<unsigned char>& bytes, std::string& why, bool& missing) {
  missing = false;
  const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    missing = errno == ENOENT;
    why = file + (missing ? ": listed but absent (chunk not downloaded?)" : ": cannot open: " +
                                                                                     std::string(std::strerror(errno)));
    return false;
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    why = file + ": cannot stat: " + std::strerror(errno);
    ::close(fd);
    return false;
  }
  bytes.resize(static_cast<std::size_t>(st.st_size));
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::read(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      // The OS error says what is wrong (a directory in place of a file: "Is a directory").
      why = file + ": byte offset " + std::to_string(done) + ": read failed: " +
            (n < 0 ? std::string(std::strerror(errno)) : std::string("the file ended early (shrank while read?)"));
      ::close(fd);
      return false;
    }
    done += static_cast<std::size_t>(n);
  }
  ::close(fd);
  return true;
}
}  // namespace

bool RobotcarLog::read_file(const std::string& file, std::string& why, bool& missing) {
  return read_whole_file(file, buffer_, why, missing);
}

ReadStatus RobotcarLog::read_ldmrs(std::size_t index, LaserScan& out, std::string* why_out) {
  data_path(robotcar::kLdmrsDir, ldmrs_.stamps.at(index), ldmrs_.widths.at(index), ".bin");
  const std::string& file = path_;
  std::string why;
  bool missing = false;
  ReadStatus status = ReadStatus::kOk;
  if (!read_file(file, why, missing)) {
    status = missing ? ReadStatus::kMissing : ReadStatus::kBad;
  } else if (buffer_.size() % robotcar::kLdmrsPointBytes != 0) {
    const std::size_t whole = buffer_.size() / robotcar::kLdmrsPointBytes * robotcar::kLdmrsPointBytes;
    why = file + ": byte offset " + std::to_string(whole) + ": size " + std::to_string(buffer_.size()) +
          " is not a multiple of 24 (" + std::to_string(buffer_.size() - whole) + " trailing bytes): scan skipped";
    status = ReadStatus::kBad;
  }
  if (status != ReadStatus::kOk) {
    if (status == ReadStatus::kMissing) {
      ++ldmrs_stats_.skipped_missing;
      missing_sample(LogStream::kLdmrs, ldmrs_.chunks[index], why);
    } else {
      ++ldmrs_stats_.skipped_bad;
      note(LogStream::kLdmrs, "corrupt file", why);
    }
    if (why_out != nullptr) *why_out = why;
    return status;
  }
  if (buffer_.empty()) {
    // The format allows an empty scan (no returns), so it is published; but a 0-byte file is as
    // likely an interrupted copy, so it is counted and the first one named.
    ++ldmrs_stats_.empty;
    note_first(LogStream::kLdmrs, "empty scan (0 bytes, published)", file, /*counts_files=*/true,
               file + ": 0 bytes: published as an empty scan (further ones only counted)");
  }
  const Timestamp t = ldmrs_.stamps[index];
  out.stamp = out.start = out.end = t;
  out.seq = index;
  out.scan_number = static_cast<std::uint32_t>(index);
  out.scanner_status = 0;
  out.scan_flags = 0;
  const std::size_t n = buffer_.size() / robotcar::kLdmrsPointBytes;
  out.points.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const unsigned char* p = buffer_.data() + i * robotcar::kLdmrsPointBytes;
    const double x = f64_le(p);
    const double y = f64_le(p + 8);
    const double z = f64_le(p + 16);
    LaserPoint& lp = out.points[i];
    lp = LaserPoint{};
    lp.x_m = static_cast<float>(x);
    lp.y_m = static_cast<float>(y);
    lp.z_m = static_cast<float>(z);
    lp.layer = layer_from_elevation(x, y, z);
  }
  ++ldmrs_stats_.read;
  return ReadStatus::kOk;
}

namespace {

// PNG decoding with libpng straight into the slot's image: no cv::imdecode temporary, and libpng's
// own memory (its structs, zlib's inflate state and window, row buffers) comes from an arena owned
// by the reader and reset for every image, so a frame allocates nothing once the arena exists.
struct PngArena {
  unsigned char* base = nullptr;
  std::size_t size = 0;
  std::size_t used = 0;
  std::uint64_t overflows = 0;  // requests the arena could not hold (served by malloc)
};

png_voidp arena_malloc(png_structp png, png_alloc_size_t n) {
  auto* a = static_cast<PngArena*>(png_get_mem_ptr(png));
  const std::size_t need = (static_cast<std::size_t>(n) + 63) & ~std::size_t{63};
  if (need <= a->size - a->used) {
    void* p = a->base + a->used;
    a->used += need;
    return p;
  }
  ++a->overflows;
  return std::malloc(static_cast<std::size_t>(n));
}

void arena_free(png_structp png, png_voidp p) {
  auto* a = static_cast<PngArena*>(png_get_mem_ptr(png));
  const auto* c = static_cast<const unsigned char*>(p);
  if (c >= a->base && c < a->base + a->size) return;  // released with the arena
  std::free(p);
}

struct PngSource {
  const unsigned char* data;
  std::size_t size;
  std::size_t pos;
};

void png_read_bytes(png_structp png, png_bytep out, png_size_t n) {
  auto* s = static_cast<PngSource*>(png_get_io_ptr(png));
  if (s->size - s->pos < n) png_error(png, "truncated");
  std::memcpy(out, s->data + s->pos, n);
  s->pos += n;
}

[[noreturn]] void png_on_error(png_structp png, png_const_charp /*message*/) { png_longjmp(png, 1); }
void png_on_warning(png_structp /*png*/, png_const_charp /*message*/) {}

enum class PngResult : std::uint8_t { kOk, kUndecodable, kNotGrey8 };

/// Decodes an 8-bit (or 1/2/4-bit, expanded) grey PNG into `into` (CV_8UC1, reused when the size
/// matches). `color_type`/`bit_depth` say what the file held when the result is kNotGrey8.
/// No C++ object with a destructor lives in this frame: libpng reports errors by longjmp.
PngResult decode_grey_png(const unsigned char* data, std::size_t size, PngArena& arena, cv::Mat& into,
                          int& color_type, int& bit_depth) {
  arena.used = 0;
  if (size < 8 || png_sig_cmp(data, 0, 8) != 0) return PngResult::kUndecodable;
  PngSource src{data, size, 0};
  png_structp png = png_create_read_struct_2(PNG_LIBPNG_VER_STRING, nullptr, png_on_error, png_on_warning, &arena,
                                             arena_malloc, arena_free);
  if (png == nullptr) return PngResult::kUndecodable;
  png_infop info = png_create_info_struct(png);
  if (info == nullptr) {
    png_destroy_read_struct(&png, nullptr, nullptr);
    return PngResult::kUndecodable;
  }
  if (setjmp(png_jmpbuf(png)) != 0) {
    png_destroy_read_struct(&png, &info, nullptr);
    return PngResult::kUndecodable;
  }
  png_set_read_fn(png, &src, png_read_bytes);
  png_read_info(png, info);
  png_uint_32 w = 0;
  png_uint_32 h = 0;
  int interlace = 0;
  png_get_IHDR(png, info, &w, &h, &bit_depth, &color_type, &interlace, nullptr, nullptr);
  if (color_type != PNG_COLOR_TYPE_GRAY || bit_depth > 8) {
    png_destroy_read_struct(&png, &info, nullptr);
    return PngResult::kNotGrey8;
  }
  if (bit_depth < 8) png_set_expand_gray_1_2_4_to_8(png);
  const int passes = png_set_interlace_handling(png);
  png_read_update_info(png, info);
  into.create(static_cast<int>(h), static_cast<int>(w), CV_8UC1);
  for (int pass = 0; pass < passes; ++pass) {
    for (int r = 0; r < into.rows; ++r) png_read_row(png, into.ptr<png_byte>(r), nullptr);
  }
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  return PngResult::kOk;
}

}  // namespace

namespace {
bool decode_png_bytes(const std::string& file, const std::vector<unsigned char>& bytes,
                      std::vector<unsigned char>& arena_bytes, cv::Mat& into, std::string& why,
                      std::uint64_t& overflows) {
  PngArena arena{arena_bytes.data(), arena_bytes.size(), 0, 0};
  int color_type = 0;
  int bit_depth = 0;
  const PngResult r = decode_grey_png(bytes.data(), bytes.size(), arena, into, color_type, bit_depth);
  overflows += arena.overflows;
  if (r == PngResult::kUndecodable) {
    why = file + ": truncated or undecodable PNG (" + std::to_string(bytes.size()) + " bytes)";
    return false;
  }
  if (r == PngResult::kNotGrey8) {
    why = file + ": expected an 8-bit single-channel image, got PNG colour type " + std::to_string(color_type) +
          " with bit depth " + std::to_string(bit_depth);
    return false;
  }
  return true;
}
}  // namespace

bool RobotcarLog::decode_png(const std::string& file, cv::Mat& into, std::string& why) {
  if (png_arena_.empty()) png_arena_.resize(kPngArenaBytes);  // once (the first frame)
  return decode_png_bytes(file, buffer_, png_arena_, into, why, png_arena_overflows_);
}

// The right image of a pair is read and decoded on a second thread while the caller does the left
// one (PNG decoding is most of the replay's CPU). Its buffers are its own and reserved once; the
// hand-off is a mutex and a condition variable: nothing is allocated per frame.
struct RobotcarLog::SideDecoder {
  std::mutex m;
  std::condition_variable cv;
  bool job = false;
  bool done = false;
  bool stop = false;
  std::string path;
  cv::Mat* into = nullptr;
  bool ok = false;
  bool missing = false;
  std::string why;
  std::vector<unsigned char> bytes;
  std::vector<unsigned char> arena;
  std::uint64_t overflows = 0;
  std::thread thread;

  SideDecoder() {
    path.reserve(4096);
    bytes.reserve(std::size_t{4} << 20);
    arena.resize(kPngArenaBytes);
    thread = std::thread([this] { run(); });
  }
  ~SideDecoder() {
    {
      const std::lock_guard<std::mutex> lock(m);
      stop = true;
    }
    cv.notify_all();
    thread.join();
  }
  void run() {
    std::unique_lock<std::mutex> lock(m);
    for (;;) {
      cv.wait(lock, [this] { return job || stop; });
      if (stop) return;
      job = false;
      lock.unlock();
      missing = false;
      ok = read_whole_file(path, bytes, why, missing) && decode_png_bytes(path, bytes, arena, *into, why, overflows);
      lock.lock();
      done = true;
      cv.notify_all();
    }
  }
  void start(const std::string& file, cv::Mat& dst) {
    {
      const std::lock_guard<std::mutex> lock(m);
      path.assign(file);
      into = &dst;
      done = false;
      job = true;
    }
    cv.notify_all();
  }
  void wait() {
    std::unique_lock<std::mutex> lock(m);
    cv.wait(lock, [this] { return done; });
  }
};

void RobotcarLog::destroy_side(SideDecoder* d) { delete d; }

ReadStatus RobotcarLog::read_stereo(std::size_t index, StereoPair& out, std::string* why_out) {
  std::string why;
  ReadStatus status = ReadStatus::kOk;
  if (!side_) side_ = std::unique_ptr<SideDecoder, void (*)(SideDecoder*)>(new SideDecoder, &destroy_side);
  data_path(robotcar::kStereoRightDir, stereo_.stamps.at(index), stereo_.widths.at(index), ".png");
  side_->start(path_, out.right);
  data_path(robotcar::kStereoLeftDir, stereo_.stamps.at(index), stereo_.widths.at(index), ".png");
  bool missing = false;
  if (!read_file(path_, why, missing)) {
    status = missing ? ReadStatus::kMissing : ReadStatus::kBad;
  } else if (!decode_png(path_, out.left, why)) {
    status = ReadStatus::kBad;
  }
  side_->wait();  // the left one's failure is reported first, as before
  png_arena_overflows_ += std::exchange(side_->overflows, 0);
  if (status == ReadStatus::kOk && !side_->ok) {
    status = side_->missing ? ReadStatus::kMissing : ReadStatus::kBad;
    why = side_->why;
  }
  if (status == ReadStatus::kOk && out.left.size() != out.right.size()) {
    why = side_->path + ": right image size differs from the left one";
    status = ReadStatus::kBad;
  }
  const char* bad_kind = "corrupt file";
  if (status == ReadStatus::kOk) {
    // With a LUT the images must have its size (Options::image_size) to be rectified at all; without
    // one, every pair must have the size of the first pair read, as the stereo stage is set up once.
    const bool lut = calibration_.has_lut();
    const cv::Size expected = lut ? options_.image_size : stereo_size_;
    if (expected.area() > 0 && out.left.size() != expected) {
      const auto wxh = [](cv::Size s) { return std::to_string(s.width) + "x" + std::to_string(s.height); };
      why = path_ + ": image " + wxh(out.left.size()) + ", expected " + wxh(expected) +
            (lut ? " (the distortion LUTs' size, replay image size)" : " (as the first pair read, " + first_pair_ + ")") +
            ": pair skipped";
      status = ReadStatus::kBad;
      bad_kind = "wrong image size";
    } else if (stereo_size_.area() == 0) {
      stereo_size_ = out.left.size();
      first_pair_ = path_;
    }
  }
  if (status != ReadStatus::kOk) {
    if (status == ReadStatus::kMissing) {
      ++stereo_stats_.skipped_missing;
      missing_sample(LogStream::kStereo, stereo_.chunks[index], why);
    } else {
      ++stereo_stats_.skipped_bad;
      note(LogStream::kStereo, bad_kind, why);
    }
    if (why_out != nullptr) *why_out = why;
    return status;
  }
  out.stamp = stereo_.stamps[index];
  out.seq = index;
  out.format = options_.stereo_format;
  out.exposure_us = 0;
  out.pair_skew_us = 0;
  ++stereo_stats_.read;
  return ReadStatus::kOk;
}

}  // namespace evigrid::drivers::replay
