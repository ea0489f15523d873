// RobotCar log reader: a written log reads back exactly; each documented fault gives its error or
// counted skip naming the file and line (or byte offset).
#include <gtest/gtest.h>

#include <cerrno>
#include <cstring>
#include <sstream>

#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>

#include "drivers/replay/robotcar_reader.hpp"
#include "tests/drivers/replay/log_fixture.hpp"

namespace evigrid::drivers::replay {
namespace {
namespace fs = std::filesystem;
using evigrid::testing::has_diagnostic;
using evigrid::testing::TempDir;

TEST(RobotcarReader, ReadsBackWhatTheWriterWrote) {
  TempDir dir("reader_roundtrip");
  testing::write_fixture_log(dir.path);
  RobotcarLog log = RobotcarLog::open(dir.path);
  ASSERT_EQ(log.ldmrs_stamps().size(), 5U);
  ASSERT_EQ(log.stereo_stamps().size(), 6U);
  ASSERT_EQ(log.ins().size(), 30U);
  EXPECT_EQ(to_micros(log.ldmrs_stamps()[2]), testing::fixture_scan_us(2));
  EXPECT_EQ(to_micros(log.stereo_stamps()[3]), testing::fixture_pair_us(3));

  LaserScan scan;
  ASSERT_EQ(log.read_ldmrs(3, scan), ReadStatus::kOk);
  const auto pts = testing::fixture_points(3);
  ASSERT_EQ(scan.points.size(), pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    EXPECT_FLOAT_EQ(scan.points[i].x_m, static_cast<float>(pts[i].x()));
    EXPECT_FLOAT_EQ(scan.points[i].y_m, static_cast<float>(pts[i].y()));
    EXPECT_FLOAT_EQ(scan.points[i].z_m, static_cast<float>(pts[i].z()));
    EXPECT_EQ(scan.points[i].layer, static_cast<int>(i)) << "layer from elevation";
  }
  EXPECT_EQ(to_micros(scan.stamp), testing::fixture_scan_us(3));
  EXPECT_EQ(scan.seq, 3U);

  StereoPair pair;
  ASSERT_EQ(log.read_stereo(4, pair), ReadStatus::kOk);
  EXPECT_EQ(pair.format, PixelFormat::kBayerGB8);
  EXPECT_EQ(cv::countNonZero(pair.left != testing::fixture_image(4, false)), 0);
  EXPECT_EQ(cv::countNonZero(pair.right != testing::fixture_image(4, true)), 0);
  EXPECT_EQ(to_micros(pair.stamp), testing::fixture_pair_us(4));

  const InsPose& in = log.ins()[7];
  const InsPose ex = testing::fixture_ins(7);
  EXPECT_EQ(in.stamp, ex.stamp);
  EXPECT_NEAR(in.northing_m, ex.northing_m, 1e-6);
  EXPECT_NEAR(in.easting_m, ex.easting_m, 1e-6);
  EXPECT_NEAR(in.down_m, ex.down_m, 1e-6);
  EXPECT_NEAR(in.roll_rad, ex.roll_rad, 1e-6);
  EXPECT_NEAR(in.yaw_rad, ex.yaw_rad, 1e-6);
  EXPECT_NEAR(in.vel_north_mps, ex.vel_north_mps, 1e-6);
  EXPECT_TRUE(in.solution_good);

  const Calibration& c = log.calibration();
  EXPECT_NEAR(c.baseline_m, 0.239983, 1e-12);
  EXPECT_NEAR(c.left.fx_px, 983.044006, 1e-9);
  EXPECT_NEAR(c.T_vehicle_ldmrs.translation().x(), 1.5349, 1e-12);
  EXPECT_NEAR(c.T_vehicle_ins.translation().z(), 1.1948, 1e-12);
  EXPECT_FALSE(c.has_lut());
  EXPECT_TRUE(log.diagnostics().empty());
  EXPECT_EQ(log.ldmrs_stats().read, 1U);
  EXPECT_EQ(log.stereo_stats().read, 1U);
}

TEST(RobotcarReader, ListedButMissingFilesAreSkippedAndCounted) {
  TempDir dir("reader_missing");
  testing::write_fixture_log(dir.path);
  RobotcarLog probe = RobotcarLog::open(dir.path);
  fs::remove(probe.ldmrs_file(1));
  fs::remove(probe.stereo_file(2, true));  // only the right image of a pair absent
  RobotcarLog log = RobotcarLog::open(dir.path);
  LaserScan scan;
  StereoPair pair;
  std::string why;
  EXPECT_EQ(log.read_ldmrs(1, scan, &why), ReadStatus::kMissing);
  EXPECT_NE(why.find(std::to_string(testing::fixture_scan_us(1)) + ".bin"), std::string::npos) << why;
  EXPECT_EQ(log.read_ldmrs(2, scan), ReadStatus::kOk);
  EXPECT_EQ(log.read_stereo(2, pair), ReadStatus::kMissing);
  EXPECT_EQ(log.read_stereo(3, pair), ReadStatus::kOk);
  EXPECT_EQ(log.ldmrs_stats().skipped_missing, 1U);
  EXPECT_EQ(log.ldmrs_stats().skipped_bad, 0U);
  EXPECT_EQ(log.stereo_stats().skipped_missing, 1U);
  EXPECT_TRUE(has_diagnostic(log.diagnostics(), {"stereo/right/" + std::to_string(testing::fixture_pair_us(2))}));
}

TEST(RobotcarReader, BinNotAMultipleOf24IsSkippedNamingFileAndByteOffset) {
  TempDir dir("reader_bin24");
  testing::write_fixture_log(dir.path);
  RobotcarLog log = RobotcarLog::open(dir.path);
  {
    std::ofstream out(log.ldmrs_file(0), std::ios::binary | std::ios::app);
    out.write("12345", 5);  // 4 points = 96 bytes, + 5
  }
  LaserScan scan;
  std::string why;
  EXPECT_EQ(log.read_ldmrs(0, scan, &why), ReadStatus::kBad);
  EXPECT_EQ(log.ldmrs_stats().skipped_bad, 1U);
  EXPECT_TRUE(has_diagnostic(log.diagnostics(), {log.ldmrs_file(0).string(), "byte offset 96", "size 101",
                                                 "not a multiple of 24"}))
      << why;
  EXPECT_EQ(log.read_ldmrs(1, scan), ReadStatus::kOk) << "the next scan still reads";
}

TEST(RobotcarReader, TruncatedPngIsSkippedNamingTheFile) {
  TempDir dir("reader_png");
  testing::write_fixture_log(dir.path);
  RobotcarLog log = RobotcarLog::open(dir.path);
  const fs::path left = log.stereo_file(1, false);
  const std::string png = testing::read_text(left);
  testing::write_text(left, png.substr(0, png.size() / 2));
  const fs::path garbage = log.stereo_file(2, true);
  testing::write_text(garbage, "definitely not a PNG");
  StereoPair pair;
  EXPECT_EQ(log.read_stereo(1, pair), ReadStatus::kBad);
  EXPECT_EQ(log.read_stereo(2, pair), ReadStatus::kBad);
  EXPECT_EQ(log.read_stereo(3, pair), ReadStatus::kOk);
  EXPECT_EQ(log.stereo_stats().skipped_bad, 2U);
  EXPECT_TRUE(has_diagnostic(log.diagnostics(), {left.string(), "PNG"}));
  EXPECT_TRUE(has_diagnostic(log.diagnostics(), {garbage.string(), "PNG"}));
}

TEST(RobotcarReader, OutOfOrderTimestampLinesAreSortedRepeatsAndJunkSkippedNamingFileAndLine) {
  TempDir dir("reader_order");
  testing::write_fixture_log(dir.path);
  // Line 3 goes back in time (lines 2 and 3 swapped), line 4 repeats line 2, line 6 is not a number.
  const auto t = [](int k) { return std::to_string(testing::fixture_scan_us(k)); };
  testing::write_text(dir.path / "ldmrs.timestamps",
                      t(0) + " 1\n" + t(2) + " 1\n" + t(1) + " 1\n" + t(2) + " 1\n" + t(3) + " 1\nabc 1\n" + t(4) +
                          " 1\n");
  RobotcarLog log = RobotcarLog::open(dir.path);
  ASSERT_EQ(log.ldmrs_stamps().size(), 5U) << "every sample listed once is kept, in time order";
  for (int k = 0; k < 5; ++k) EXPECT_EQ(to_micros(log.ldmrs_stamps()[static_cast<std::size_t>(k)]), testing::fixture_scan_us(k));
  EXPECT_EQ(log.ldmrs_stats().skipped_lines, 2U);
  EXPECT_EQ(log.ldmrs_stats().reordered, 1U);
  const std::string f = (dir.path / "ldmrs.timestamps").string();
  EXPECT_TRUE(has_diagnostic(log.diagnostics(), {f + ":3:", "listed after a later one (line 2", "put in its place"}));
  EXPECT_TRUE(has_diagnostic(log.diagnostics(), {f + ":4:", "repeats line 2"}));
  EXPECT_TRUE(has_diagnostic(log.diagnostics(), {f + ":6:", "expected '<timestamp> <chunk>'"}));
}

TEST(RobotcarReader, SwappedStereoLinesLoseNoFrame) {
  TempDir dir("reader_swap");
  testing::write_fixture_log(dir.path);
  const auto t = [](int k) { return std::to_string(testing::fixture_pair_us(k)) + " 1\n"; };
  testing::write_text(dir.path / "stereo.timestamps", t(0) + t(1) + t(3) + t(2) + t(4) + t(5));
  RobotcarLog log = RobotcarLog::open(dir.path);
  ASSERT_EQ(log.stereo_stamps().size(), 6U);
  EXPECT_EQ(to_micros(log.stereo_stamps()[2]), testing::fixture_pair_us(2));
  EXPECT_EQ(to_micros(log.stereo_stamps()[3]), testing::fixture_pair_us(3));
  EXPECT_EQ(log.stereo_stats().skipped_lines, 0U);
  EXPECT_EQ(log.stereo_stats().reordered, 1U);
  EXPECT_TRUE(has_diagnostic(log.diagnostics(), {(dir.path / "stereo.timestamps").string() + ":4:", "put in its place"}));
  StereoPair pair;
  for (std::size_t k = 0; k < 6; ++k) EXPECT_EQ(log.read_stereo(k, pair), ReadStatus::kOk) << k;

  // A stamp that jumped 2 s ahead is skipped alone; the lines after it are neither lost nor blamed.
  testing::write_text(dir.path / "stereo.timestamps", t(0) + t(1) + std::to_string(testing::fixture_pair_us(2) + 2'000'000) +
                                                          " 1\n" + t(3) + t(4) + t(5));
  const RobotcarLog jumped = RobotcarLog::open(dir.path);
  ASSERT_EQ(jumped.stereo_stamps().size(), 5U);
  EXPECT_EQ(to_micros(jumped.stereo_stamps()[2]), testing::fixture_pair_us(3));
  EXPECT_EQ(jumped.stereo_stats().skipped_lines, 1U);
  EXPECT_EQ(jumped.stereo_stats().reordered, 0U);
  EXPECT_TRUE(has_diagnostic(jumped.diagnostics(), {(dir.path / "stereo.timestamps").string() + ":3:", "jumps ahead"}));
}

TEST(RobotcarReader, OneInsStampThatJumpsAheadCostsThatRowOnly) {
  TempDir dir("reader_jump");
  testing::write_fixture_log(dir.path, {.ins_rows = 200});
  const fs::path ins = dir.path / "gps/ins.csv";
  std::istringstream in(testing::read_text(ins));
  std::string text, line;
  for (int line_no = 1; std::getline(in, line); ++line_no) {
    if (line_no == 4) {  // fixture row 3, +2 s
      const std::size_t comma = line.find(',');
      line = std::to_string(std::stoll(line.substr(0, comma)) + 2'000'000) + line.substr(comma);
    }
    text += line + "\n";
  }
  testing::write_text(ins, text);
  const RobotcarLog log = RobotcarLog::open(dir.path);
  EXPECT_EQ(log.ins().size(), 199U);
  EXPECT_EQ(log.ins_stats().skipped_lines, 1U);
  EXPECT_EQ(log.ins_gaps(), 0U);
  EXPECT_EQ(log.ins()[3].stamp, testing::fixture_ins(4).stamp);
  EXPECT_TRUE(has_diagnostic(log.diagnostics(), {ins.string() + ":4:", "jumps ahead", "row skipped"}));
}

TEST(RobotcarReader, MalformedInsRowsAreSkippedNamingFileAndLine) {
  TempDir dir("reader_ins");
  testing::write_fixture_log(dir.path);
  const fs::path ins = dir.path / "gps/ins.csv";
  std::istringstream in(testing::read_text(ins));
  std::string text, line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line_no == 4) line = line.substr(0, line.rfind(','));  // 14 columns
    if (line_no == 6) line.replace(line.find("INS_SOLUTION_GOOD,") + 18, 4, "x.yz");  // latitude not a number
    if (line_no == 8) line += ",extra";
    text += line + "\n";
  }
  testing::write_text(ins, text);
  RobotcarLog log = RobotcarLog::open(dir.path);
  EXPECT_EQ(log.ins().size(), 27U);
  EXPECT_EQ(log.ins_stats().skipped_lines, 3U);
  EXPECT_TRUE(has_diagnostic(log.diagnostics(), {ins.string() + ":4:", "15 columns, found 14"}));
  EXPECT_TRUE(has_diagnostic(log.diagnostics(), {ins.string() + ":6:", "column 2 (latitude, counted from 0", "'x.yz", "not a number"}));
  EXPECT_TRUE(has_diagnostic(log.diagnostics(), {ins.string() + ":8:", "15 columns, found more"}));
  // Row 4 of the file is fixture row 2: it is gone, row 3 follows row 1.
  EXPECT_EQ(log.ins()[1].stamp, testing::fixture_ins(1).stamp);
  EXPECT_EQ(log.ins()[2].stamp, testing::fixture_ins(3).stamp);
}

TEST(RobotcarReader, InsGapIsReportedNamingBothLinesAndRowsAreKept) {
  TempDir dir("reader_gap");
  testing::write_fixture_log(dir.path, {.scans = 1, .pairs = 1, .ins_rows = 0});
  {
    record::RobotcarWriter w(dir.path / "tmp");
    w.write_ins(testing::fixture_ins(0));
    w.write_ins(testing::fixture_ins(1));
    w.write_ins(testing::fixture_ins(20));  // 380 ms after the previous row
    w.write_ins(testing::fixture_ins(21));
  }
  fs::create_directories(dir.path / "gps");
  fs::copy_file(dir.path / "tmp/gps/ins.csv", dir.path / "gps/ins.csv", fs::copy_options::overwrite_existing);
  RobotcarLog log = RobotcarLog::open(dir.path);
  EXPECT_EQ(log.ins().size(), 4U);
  EXPECT_EQ(log.ins_gaps(), 1U);
  EXPECT_TRUE(has_diagnostic(log.diagnostics(), {"gps/ins.csv:3-4:", "INS gap of 0.38"}));

  RobotcarLog::Options wide;
  wide.ins_gap_warn = Micros{500'000};
  EXPECT_EQ(RobotcarLog::open(dir.path, wide).ins_gaps(), 0U) << "ins_gap_warn decides what is a gap";
}

TEST(RobotcarReader, WrongInsHeaderIsAnErrorNamingLineOne) {
  TempDir dir("reader_header");
  testing::write_fixture_log(dir.path);
  const fs::path ins = dir.path / "gps/ins.csv";
  std::string text = testing::read_text(ins);
  text.replace(0, 9, "time");
  testing::write_text(ins, text);
  try {
    (void)RobotcarLog::open(dir.path);
    FAIL() << "expected LogError";
  } catch (const LogError& e) {
    EXPECT_NE(std::string(e.what()).find(ins.string() + ":1:"), std::string::npos) << e.what();
  }
}

TEST(RobotcarReader, CalibrationIsFoundThroughTheConfiguredFolder) {
  TempDir dir("reader_calib");
  TempDir sdk("reader_sdk");
  testing::write_fixture_log(dir.path, {.calibration = false});
  try {
    (void)RobotcarLog::open(dir.path);
    FAIL() << "expected LogError";
  } catch (const LogError& e) {
    EXPECT_NE(std::string(e.what()).find("extrinsics/ldmrs.txt"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("calibration_dir"), std::string::npos) << e.what();
  }
  robotcar::XyzRpy ldmrs = robotcar::kLdmrsExtrinsics;
  ldmrs.x_m = 2.5;
  record::write_robotcar_calibration(sdk.path, ldmrs);
  RobotcarLog::Options opt;
  opt.calibration_dir = sdk.path;
  const RobotcarLog log = RobotcarLog::open(dir.path, opt);
  EXPECT_DOUBLE_EQ(log.calibration().T_vehicle_ldmrs.translation().x(), 2.5);
}

TEST(RobotcarReader, MalformedCalibrationNamesFileAndLine) {
  TempDir dir("reader_badcal");
  testing::write_fixture_log(dir.path);
  testing::write_text(dir.path / "models/stereo_wide_left.txt", "983 983 643 493\n0 0 1 0\n1 0 zero 0\n0 1 0 0\n0 0 0 1\n");
  try {
    (void)RobotcarLog::open(dir.path);
    FAIL() << "expected LogError";
  } catch (const LogError& e) {
    EXPECT_NE(std::string(e.what()).find("stereo_wide_left.txt:3:"), std::string::npos) << e.what();
  }
}

TEST(RobotcarReader, LoadsDistortionLutsAsRemapMaps) {
  TempDir dir("reader_lut");
  testing::write_fixture_log(dir.path);
  const cv::Size size(4, 3);
  std::vector<double> xs, ys;
  for (int i = 0; i < size.area(); ++i) {
    xs.push_back(0.5 + i);
    ys.push_back(100.25 - i);
  }
  record::write_distortion_lut(dir.path / "models/stereo_wide_left_distortion_lut.bin", xs, ys);
  record::write_distortion_lut(dir.path / "models/stereo_wide_right_distortion_lut.bin", ys, xs);
  RobotcarLog::Options opt;
  opt.image_size = size;
  const RobotcarLog log = RobotcarLog::open(dir.path, opt);
  ASSERT_TRUE(log.calibration().has_lut());
  const Calibration& c = log.calibration();
  EXPECT_EQ(c.left_map_x.size(), size);
  EXPECT_EQ(c.left_map_x.type(), CV_32FC1);
  EXPECT_FLOAT_EQ(c.left_map_x.at<float>(1, 2), 6.5F);     // row-major: index 1*4+2 = 6
  EXPECT_FLOAT_EQ(c.left_map_y.at<float>(1, 2), 94.25F);
  EXPECT_FLOAT_EQ(c.right_map_x.at<float>(0, 0), 100.25F);
  // The default size (1280 x 960) does not match this LUT: an error naming the file.
  try {
    (void)RobotcarLog::open(dir.path);
    FAIL() << "expected LogError";
  } catch (const LogError& e) {
    EXPECT_NE(std::string(e.what()).find("stereo_wide_left_distortion_lut.bin"), std::string::npos) << e.what();
  }
}

TEST(RobotcarReader, AFolderThatIsNoLogIsAnError) {
  TempDir dir("reader_nolog");
  EXPECT_THROW((void)RobotcarLog::open(dir.path), LogError);
  EXPECT_THROW((void)RobotcarLog::open(dir.path / "absent"), LogError);
}

TEST(RobotcarReader, ReadsVisualOdometryRows) {
  TempDir dir("reader_vo");
  testing::write_fixture_log(dir.path);
  {
    record::RobotcarWriter w(dir.path / "vo_tmp");
    w.write_vo(from_micros(testing::kT0us + 62'500), from_micros(testing::kT0us), {0.3, 0.01, 0.0, 0.0, 0.0, 0.002});
    w.write_vo(from_micros(testing::kT0us + 125'000), from_micros(testing::kT0us + 62'500), {0.31, 0.0, 0.0, 0.0, 0.0, 0.0});
  }
  fs::create_directories(dir.path / "vo");
  fs::copy_file(dir.path / "vo_tmp/vo/vo.csv", dir.path / "vo/vo.csv");
  const RobotcarLog log = RobotcarLog::open(dir.path);
  ASSERT_EQ(log.vo().size(), 2U);
  EXPECT_NEAR(log.vo()[0].relative.x_m, 0.3, 1e-9);
  EXPECT_NEAR(log.vo()[0].relative.yaw_rad, 0.002, 1e-9);
  EXPECT_EQ(to_micros(log.vo()[1].destination), testing::kT0us + 62'500);
}

TEST(RobotcarReader, AbsentInsCsvIsAWarningNamingThePathAndWhatItMeans) {
  TempDir dir("reader_noins");
  testing::write_fixture_log(dir.path);
  fs::remove(dir.path / "gps/ins.csv");
  const RobotcarLog log = RobotcarLog::open(dir.path);
  EXPECT_TRUE(log.ins().empty());
  ASSERT_EQ(log.missing_streams().size(), 1U);
  EXPECT_TRUE(has_diagnostic(log.missing_streams(), {(dir.path / "gps/ins.csv").string(), "absent",
                                                    "vo/vo.csv absent too", "no poses: nothing can be mapped"}));
  EXPECT_TRUE(has_diagnostic(log.diagnostics(), {(dir.path / "gps/ins.csv").string(), "absent"}));
}

TEST(RobotcarReader, AbsentStereoIndexIsAWarningNamingBothPlacesLookedAt) {
  TempDir dir("reader_nostereoidx");
  testing::write_fixture_log(dir.path);
  fs::remove(dir.path / "stereo.timestamps");
  const RobotcarLog log = RobotcarLog::open(dir.path);
  EXPECT_TRUE(log.stereo_stamps().empty());
  ASSERT_EQ(log.missing_streams().size(), 1U);
  EXPECT_TRUE(has_diagnostic(log.missing_streams(),
                             {(dir.path / "stereo/stereo.timestamps").string(), (dir.path / "stereo.timestamps").string(),
                              "no stereo pairs", "stereo/left/ holds PNGs"}));
}

TEST(RobotcarReader, StereoIndexInsideTheStereoFolderIsFoundAsTheSdkDoes) {
  TempDir dir("reader_stereoidx");
  testing::write_fixture_log(dir.path);
  fs::rename(dir.path / "stereo.timestamps", dir.path / "stereo/stereo.timestamps");
  RobotcarLog log = RobotcarLog::open(dir.path);
  ASSERT_EQ(log.stereo_stamps().size(), 6U);
  EXPECT_TRUE(log.missing_streams().empty());
  StereoPair pair;
  EXPECT_EQ(log.read_stereo(2, pair), ReadStatus::kOk);
}

TEST(RobotcarReader, ZeroPaddedStampsFindFilesAsWrittenOrUnderTheIntegerName) {
  TempDir dir("reader_padded");
  testing::write_fixture_log(dir.path);
  // One release zero-pads the stamps. Scan 1 and pair 2 are stored under the padded name (as
  // play_images.py would look for them), the others under the integer one (build_pointcloud.py).
  std::string ldmrs, stereo;
  for (int k = 0; k < 5; ++k) ldmrs += "0" + std::to_string(testing::fixture_scan_us(k)) + " 1\n";
  for (int k = 0; k < 6; ++k) stereo += "00" + std::to_string(testing::fixture_pair_us(k)) + " 1\n";
  testing::write_text(dir.path / "ldmrs.timestamps", ldmrs);
  testing::write_text(dir.path / "stereo.timestamps", stereo);
  const std::string scan1 = std::to_string(testing::fixture_scan_us(1));
  fs::rename(dir.path / "ldmrs" / (scan1 + ".bin"), dir.path / "ldmrs" / ("0" + scan1 + ".bin"));
  const std::string pair2 = std::to_string(testing::fixture_pair_us(2));
  for (const char* side : {"left", "right"}) {
    fs::rename(dir.path / "stereo" / side / (pair2 + ".png"), dir.path / "stereo" / side / ("00" + pair2 + ".png"));
  }
  RobotcarLog log = RobotcarLog::open(dir.path);
  ASSERT_EQ(log.ldmrs_stamps().size(), 5U);
  EXPECT_EQ(to_micros(log.ldmrs_stamps()[1]), testing::fixture_scan_us(1));
  LaserScan scan;
  for (std::size_t k = 0; k < 5; ++k) EXPECT_EQ(log.read_ldmrs(k, scan), ReadStatus::kOk) << k;
  StereoPair pair;
  for (std::size_t k = 0; k < 6; ++k) EXPECT_EQ(log.read_stereo(k, pair), ReadStatus::kOk) << k;
  EXPECT_EQ(cv::countNonZero(pair.left != testing::fixture_image(5, false)), 0);
  EXPECT_EQ(log.ldmrs_file(1).filename().string(), "0" + scan1 + ".bin");
  EXPECT_EQ(log.ldmrs_file(2).filename().string(), std::to_string(testing::fixture_scan_us(2)) + ".bin");
  EXPECT_TRUE(log.diagnostics().empty());
  // Absent under both names: reported under the name as listed.
  fs::remove(dir.path / "ldmrs" / ("0" + scan1 + ".bin"));
  std::string why;
  EXPECT_EQ(log.read_ldmrs(1, scan, &why), ReadStatus::kMissing);
  EXPECT_NE(why.find("/0" + scan1 + ".bin"), std::string::npos) << why;
}

/// Captures what spdlog's default logger writes while it lives.
struct CapturedLog {
  std::ostringstream text;
  std::shared_ptr<spdlog::logger> previous = spdlog::default_logger();
  CapturedLog() {
    spdlog::set_default_logger(
        std::make_shared<spdlog::logger>("captured", std::make_shared<spdlog::sinks::ostream_sink_st>(text)));
  }
  ~CapturedLog() { spdlog::set_default_logger(previous); }
  CapturedLog(const CapturedLog&) = delete;
  CapturedLog& operator=(const CapturedLog&) = delete;
};

TEST(RobotcarReader, EachStreamHasItsOwnLogBudgetAndTheSummaryNamesTheFirstOfEachKind) {
  TempDir dir("reader_budget");
  testing::write_fixture_log(dir.path);
  std::string index;
  for (int k = 0; k < 30; ++k) index += "junk " + std::to_string(k) + "\n";
  index += testing::read_text(dir.path / "ldmrs.timestamps");
  testing::write_text(dir.path / "ldmrs.timestamps", index);
  const fs::path ins = dir.path / "gps/ins.csv";
  std::string text = testing::read_text(ins);
  text += "1,2,3\n";  // after 30 junk index lines: its warning must still be logged
  testing::write_text(ins, text);
  CapturedLog captured;
  const RobotcarLog log = RobotcarLog::open(dir.path);
  EXPECT_EQ(log.ldmrs_stats().skipped_lines, 30U);
  EXPECT_NE(captured.text.str().find(ins.string() + ":32:"), std::string::npos) << captured.text.str();
  EXPECT_EQ(captured.text.str().find("junk 25"), std::string::npos) << "20 per stream logged";
  EXPECT_NE(captured.text.str().find("further ldmrs faults are counted but not logged"), std::string::npos);
  const auto& summary = log.fault_summary();
  ASSERT_EQ(summary.size(), 2U);
  EXPECT_EQ(summary[0].stream, LogStream::kLdmrs);
  EXPECT_EQ(summary[0].kind, "unparsable line");
  EXPECT_EQ(summary[0].count, 30U);
  EXPECT_NE(summary[0].first.find((dir.path / "ldmrs.timestamps").string() + ":1:"), std::string::npos);
  EXPECT_EQ(summary[1].stream, LogStream::kIns);
  EXPECT_EQ(summary[1].count, 1U);
  EXPECT_NE(summary[1].first.find(ins.string() + ":32:"), std::string::npos);
}

TEST(RobotcarReader, AbsentChunkIsReportedOncePerChunkNumberWithItsFileCount) {
  TempDir dir("reader_chunk");
  testing::write_fixture_log(dir.path);
  std::string index;
  for (int k = 0; k < 5; ++k) index += std::to_string(testing::fixture_scan_us(k)) + (k < 2 ? " 1\n" : " 2\n");
  testing::write_text(dir.path / "ldmrs.timestamps", index);
  RobotcarLog log = RobotcarLog::open(dir.path);
  for (std::size_t k = 2; k < 5; ++k) fs::remove(log.ldmrs_file(k));
  LaserScan scan;
  for (std::size_t k = 0; k < 5; ++k) (void)log.read_ldmrs(k, scan);
  EXPECT_EQ(log.ldmrs_stats().skipped_missing, 3U);
  int lines = 0;
  for (const std::string& d : log.diagnostics()) lines += d.find("chunk 2 not found") != std::string::npos ? 1 : 0;
  EXPECT_EQ(lines, 1) << "once per chunk, not per file";
  ASSERT_EQ(log.fault_summary().size(), 1U);
  EXPECT_EQ(log.fault_summary()[0].kind, "chunk 2 not found");
  EXPECT_EQ(log.fault_summary()[0].count, 3U);
  EXPECT_NE(log.fault_summary()[0].first.find(log.ldmrs_file(2).string()), std::string::npos);
}

TEST(RobotcarReader, VoRowWithABadNumberNamesTheColumnCountedFromZero) {
  TempDir dir("reader_vo_col");
  testing::write_fixture_log(dir.path);
  fs::create_directories(dir.path / "vo");
  const fs::path vo = dir.path / "vo/vo.csv";
  testing::write_text(vo, std::string(robotcar::kVoHeader) + "\n" +
                              "1400000000062500,1400000000000000,0.375,0,0.01,0.001,0.002,0.0125\n"
                              "1400000000162500,1400000000062500,0.3,abc,0,0,0,-0.01\n"
                              "1400000000225000,1400000000162500,-0.125,0,0,0\n");
  const RobotcarLog log = RobotcarLog::open(dir.path);
  ASSERT_EQ(log.vo().size(), 1U);
  EXPECT_EQ(log.vo()[0].line, 2U);
  EXPECT_EQ(log.vo_stats().skipped_lines, 2U);
  EXPECT_TRUE(has_diagnostic(log.diagnostics(), {vo.string() + ":3:", "column 3 (y, counted from 0)", "'abc'"}));
  EXPECT_TRUE(has_diagnostic(log.diagnostics(), {vo.string() + ":4:", "expected 8 columns, found 6"}));
}

TEST(RobotcarReader, VoCsvWithoutHeaderKeepsItsFirstRowAndSaysSo) {
  TempDir dir("reader_vo_nohdr");
  testing::write_fixture_log(dir.path);
  fs::create_directories(dir.path / "vo");
  const fs::path vo = dir.path / "vo/vo.csv";
  testing::write_text(vo, "1400000000062500,1400000000000000,0.375,0,0.01,0.001,0.002,0.0125\n"
                          "1400000000162500,1400000000062500,0.3,0.4,0,0,0,-0.01\n");
  const RobotcarLog log = RobotcarLog::open(dir.path);
  ASSERT_EQ(log.vo().size(), 2U);
  EXPECT_EQ(to_micros(log.vo()[0].source), 1400000000062500);
  EXPECT_TRUE(has_diagnostic(log.diagnostics(), {vo.string() + ":1:", "no header", "read as a row"}));
  // A header in another spelling (releases differ) is still a header.
  testing::write_text(vo, "source,destination,x,y,z,r,p,y\n1400000000062500,1400000000000000,0.375,0,0.01,0.001,0.002,0.0125\n");
  const RobotcarLog other = RobotcarLog::open(dir.path);
  EXPECT_EQ(other.vo().size(), 1U);
  EXPECT_TRUE(other.diagnostics().empty());
}

TEST(RobotcarReader, PairOfAnotherSizeIsACountedSkipNamingTheFile) {
  TempDir dir("reader_size");
  testing::write_fixture_log(dir.path);
  {
    record::RobotcarWriter w(dir.path / "tmp");
    w.write_stereo(from_micros(testing::fixture_pair_us(3)), testing::fixture_image(3, false, {20, 10}),
                   testing::fixture_image(3, true, {20, 10}));
  }
  RobotcarLog log = RobotcarLog::open(dir.path);
  for (const bool right : {false, true}) {
    const fs::path name = log.stereo_file(3, right).filename();
    fs::copy_file(dir.path / "tmp" / (right ? "stereo/right" : "stereo/left") / name, log.stereo_file(3, right),
                  fs::copy_options::overwrite_existing);
  }
  StereoPair pair;
  EXPECT_EQ(log.read_stereo(0, pair), ReadStatus::kOk);
  std::string why;
  EXPECT_EQ(log.read_stereo(3, pair, &why), ReadStatus::kBad);
  EXPECT_EQ(log.read_stereo(4, pair), ReadStatus::kOk);
  EXPECT_EQ(log.stereo_stats().skipped_bad, 1U);
  EXPECT_TRUE(has_diagnostic(log.diagnostics(), {log.stereo_file(3, false).string(), "image 20x10, expected 16x12",
                                                 log.stereo_file(0, false).string()}))
      << why;
  ASSERT_EQ(log.fault_summary().size(), 1U);
  EXPECT_EQ(log.fault_summary()[0].kind, "wrong image size");

  // With distortion LUTs the images must have their size (Options::image_size).
  const cv::Size lut_size(8, 6);
  std::vector<double> xs(static_cast<std::size_t>(lut_size.area()), 1.0);
  record::write_distortion_lut(dir.path / "models/stereo_wide_left_distortion_lut.bin", xs, xs);
  record::write_distortion_lut(dir.path / "models/stereo_wide_right_distortion_lut.bin", xs, xs);
  RobotcarLog::Options opt;
  opt.image_size = lut_size;
  RobotcarLog with_lut = RobotcarLog::open(dir.path, opt);
  EXPECT_EQ(with_lut.read_stereo(0, pair, &why), ReadStatus::kBad);
  EXPECT_NE(why.find("image 16x12, expected 8x6 (the distortion LUTs' size"), std::string::npos) << why;
}

TEST(RobotcarReader, ZeroByteBinIsAnEmptyScanCountedAndNamedOnce) {
  TempDir dir("reader_empty");
  testing::write_fixture_log(dir.path);
  RobotcarLog log = RobotcarLog::open(dir.path);
  testing::write_text(log.ldmrs_file(1), "");
  testing::write_text(log.ldmrs_file(3), "");
  LaserScan scan;
  EXPECT_EQ(log.read_ldmrs(1, scan), ReadStatus::kOk);
  EXPECT_TRUE(scan.points.empty());
  EXPECT_EQ(log.read_ldmrs(2, scan), ReadStatus::kOk);
  EXPECT_EQ(log.read_ldmrs(3, scan), ReadStatus::kOk);
  EXPECT_EQ(log.ldmrs_stats().read, 3U);
  EXPECT_EQ(log.ldmrs_stats().empty, 2U);
  ASSERT_EQ(log.diagnostics().size(), 1U);
  EXPECT_TRUE(has_diagnostic(log.diagnostics(), {log.ldmrs_file(1).string(), "0 bytes", "empty scan"}));
  ASSERT_EQ(log.fault_summary().size(), 1U);
  EXPECT_EQ(log.fault_summary()[0].count, 2U);
}

TEST(RobotcarReader, InsHeaderAfterAByteOrderMarkIsAcceptedAndAWrongOneShownAsFound) {
  TempDir dir("reader_bom");
  testing::write_fixture_log(dir.path);
  const fs::path ins = dir.path / "gps/ins.csv";
  const std::string text = testing::read_text(ins);
  testing::write_text(ins, "\xEF\xBB\xBF" + text);
  EXPECT_EQ(RobotcarLog::open(dir.path).ins().size(), 30U);
  testing::write_text(ins, "\xFF\xFE" + text);  // UTF-16's mark: not ours, shown as found
  try {
    (void)RobotcarLog::open(dir.path);
    FAIL() << "expected LogError";
  } catch (const LogError& e) {
    EXPECT_NE(std::string(e.what()).find(ins.string() + ":1:"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("found '\\xFF\\xFEtimestamp,"), std::string::npos) << e.what();
  }
}

TEST(RobotcarReader, TrailingCommaOnEveryInsRowIsReportedOnceAndTheRowsKept) {
  TempDir dir("reader_comma");
  testing::write_fixture_log(dir.path);
  const fs::path ins = dir.path / "gps/ins.csv";
  std::istringstream in(testing::read_text(ins));
  std::string text, line;
  for (int line_no = 1; std::getline(in, line); ++line_no) text += line + (line_no > 1 ? ",\n" : "\n");
  testing::write_text(ins, text);
  const RobotcarLog log = RobotcarLog::open(dir.path);
  EXPECT_EQ(log.ins().size(), 30U);
  EXPECT_EQ(log.ins_stats().skipped_lines, 0U);
  ASSERT_EQ(log.diagnostics().size(), 1U);
  EXPECT_TRUE(has_diagnostic(log.diagnostics(), {ins.string() + ":2:", "ends with a comma"}));
  ASSERT_EQ(log.fault_summary().size(), 1U);
  EXPECT_EQ(log.fault_summary()[0].count, 30U);
}

TEST(RobotcarReader, DirectoryInPlaceOfABinGivesTheOsError) {
  TempDir dir("reader_dir");
  testing::write_fixture_log(dir.path);
  RobotcarLog log = RobotcarLog::open(dir.path);
  fs::remove(log.ldmrs_file(2));
  fs::create_directory(log.ldmrs_file(2));
  LaserScan scan;
  std::string why;
  EXPECT_EQ(log.read_ldmrs(2, scan, &why), ReadStatus::kBad);
  EXPECT_NE(why.find(log.ldmrs_file(2).string()), std::string::npos) << why;
  EXPECT_NE(why.find(std::strerror(EISDIR)), std::string::npos) << why;
  EXPECT_EQ(log.read_ldmrs(3, scan), ReadStatus::kOk);
}

}  // namespace
}  // namespace evigrid::drivers::replay
