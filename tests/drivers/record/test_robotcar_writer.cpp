// RobotCar-format writer: the exact bytes and lines it writes, crash-safe renames, errors naming files.
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "drivers/record/robotcar_writer.hpp"
#include "tests/support/file_size_limit.hpp"
#include "tests/support/files.hpp"

namespace evigrid::drivers::record {
namespace {
namespace fs = std::filesystem;
using test::file_bytes;

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("evigrid_writer_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}

// An AtomicFile's temporary name: "<file>.saving.<pid>.<n>".
bool has_tmp_files(const fs::path& dir) {
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.path().filename().string().find(".saving.") != std::string::npos) return true;
  }
  return false;
}

TEST(RobotcarWriter, WritesLdmrsAsFloat64TriplesAndTimestampLines) {
  const fs::path dir = fresh_dir("ldmrs");
  {
    RobotcarWriter w(dir);
    const std::vector<Eigen::Vector3d> pts = {{1.5, -2.25, 0.125}, {10.0, 0.0, -0.5}};
    w.write_ldmrs(from_micros(1400000000000001), pts);
    w.write_ldmrs(from_micros(1400000000080001), std::span<const Eigen::Vector3d>{});
    w.close();
  }
  const std::string bin = file_bytes(dir / "ldmrs/1400000000000001.bin");
  ASSERT_EQ(bin.size(), 48U);
  double v[6];
  std::memcpy(v, bin.data(), 48);
  EXPECT_EQ(v[0], 1.5);
  EXPECT_EQ(v[1], -2.25);
  EXPECT_EQ(v[2], 0.125);
  EXPECT_EQ(v[3], 10.0);
  EXPECT_EQ(v[5], -0.5);
  EXPECT_EQ(fs::file_size(dir / "ldmrs/1400000000080001.bin"), 0U);
  EXPECT_EQ(file_bytes(dir / "ldmrs.timestamps"), "1400000000000001 1\n1400000000080001 1\n");
  EXPECT_FALSE(has_tmp_files(dir));
  fs::remove_all(dir);
}

TEST(RobotcarWriter, AFolderHoldingALogIsRefusedOrReplacedAsAskedAndNothingElseIsTouched) {
  const fs::path dir = fresh_dir("existing");
  const std::vector<Eigen::Vector3d> pts = {{1.0, 2.0, 3.0}};
  {
    RobotcarWriter first(dir);
    first.write_ldmrs(from_micros(1400000000000001), pts);
    first.write_ldmrs(from_micros(1400000000080001), pts);
    first.close();
  }
  std::ofstream(dir / "notes.txt") << "the user's";
  const std::string index = file_bytes(dir / "ldmrs.timestamps");
  // A second recording into it would overwrite the index and leave the first's scans unlisted.
  try {
    RobotcarWriter second(dir);
    FAIL() << "expected WriteError";
  } catch (const WriteError& e) {
    EXPECT_NE(std::string(e.what()).find(dir.string() + ": already holds a log (ldmrs.timestamps)"), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(file_bytes(dir / "ldmrs.timestamps"), index);
  EXPECT_TRUE(fs::exists(dir / "ldmrs/1400000000080001.bin"));
  // Asked to replace it (the simulator's drive written again): that log goes, the rest stays.
  {
    RobotcarWriter::Options o;
    o.replace_existing = true;
    RobotcarWriter again(dir, o);
    again.write_ldmrs(from_micros(1500000000000001), pts);
    again.close();
  }
  EXPECT_EQ(file_bytes(dir / "ldmrs.timestamps"), "1500000000000001 1\n");
  EXPECT_FALSE(fs::exists(dir / "ldmrs/1400000000080001.bin"));
  EXPECT_EQ(std::distance(fs::directory_iterator(dir / "ldmrs"), fs::directory_iterator{}), 1);
  EXPECT_EQ(file_bytes(dir / "notes.txt"), "the user's");
  // A folder with anything else in it is no log: written into as it is.
  const fs::path other = fresh_dir("other");
  fs::create_directories(other);
  std::ofstream(other / "readme.txt") << "x";
  EXPECT_NO_THROW(RobotcarWriter{other});
  fs::remove_all(dir);
  fs::remove_all(other);
}

TEST(RobotcarWriter, WritesStereoPngsThatDecodeToTheSamePixels) {
  const fs::path dir = fresh_dir("stereo");
  cv::Mat left(4, 6, CV_8UC1), right(4, 6, CV_8UC1);
  for (int i = 0; i < 24; ++i) {
    left.data[i] = static_cast<unsigned char>(i * 10);
    right.data[i] = static_cast<unsigned char>(255 - i);
  }
  {
    RobotcarWriter w(dir);
    w.write_stereo(from_micros(1400000000062500), left, right);
  }
  const cv::Mat l = cv::imread((dir / "stereo/left/1400000000062500.png").string(), cv::IMREAD_UNCHANGED);
  const cv::Mat r = cv::imread((dir / "stereo/right/1400000000062500.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(l.type(), CV_8UC1);
  EXPECT_EQ(cv::countNonZero(l != left), 0);
  EXPECT_EQ(cv::countNonZero(r != right), 0);
  EXPECT_EQ(file_bytes(dir / "stereo.timestamps"), "1400000000062500 1\n");
  fs::remove_all(dir);
}

TEST(RobotcarWriter, WritesInsCsvWithTheExactHeaderAndFifteenColumns) {
  const fs::path dir = fresh_dir("ins");
  {
    RobotcarWriter w(dir);
    InsPose p;
    p.stamp = from_micros(1418381798086398);
    p.northing_m = 5735844.325593;
    p.easting_m = 620153.542218;
    p.down_m = -111.137115;
    p.vel_north_mps = -0.146164;
    p.roll_rad = -0.012733;
    p.pitch_rad = 0.001826;
    p.yaw_rad = -0.579098;
    w.write_ins(p);
  }
  const std::string text = file_bytes(dir / "gps/ins.csv");
  std::istringstream in(text);
  std::string header, row;
  std::getline(in, header);
  std::getline(in, row);
  EXPECT_EQ(header,
            "timestamp,ins_status,latitude,longitude,altitude,northing,easting,down,utm_zone,"
            "velocity_north,velocity_east,velocity_down,roll,pitch,yaw");
  EXPECT_EQ(std::count(row.begin(), row.end(), ','), 14);
  EXPECT_EQ(row.rfind("1418381798086398,INS_SOLUTION_GOOD,51.76", 0), 0U) << row;
  EXPECT_NE(row.find(",111.137115,5735844.325593,620153.542218,-111.137115,30U,-0.146164,"), std::string::npos)
      << row;
  EXPECT_NE(row.find(",-0.012733,0.001826,-0.579098"), std::string::npos) << row;
  fs::remove_all(dir);
}

TEST(UtmToLatLon, MatchesKnownPoints) {
  // Central meridian of zone 30 is 3 deg W; the equator is northing 0.
  const LatLon c = utm_to_latlon(0.0, 500000.0, 30);
  EXPECT_NEAR(c.latitude_deg, 0.0, 1e-9);
  EXPECT_NEAR(c.longitude_deg, -3.0, 1e-9);
  // Oxford: the forward projection (Snyder 8-9 … 8-10, computed separately) of 51.7605 N,
  // 1.2589898794 W in zone 30 is 5735834.899161 N, 620153.767279 E.
  const LatLon o = utm_to_latlon(5735834.899161, 620153.767279, 30);
  EXPECT_NEAR(o.latitude_deg, 51.7605, 1e-7);
  EXPECT_NEAR(o.longitude_deg, -1.2589898794, 1e-7);
}

TEST(RobotcarWriter, RefusesNonIncreasingTimestampsNamingTheFile) {
  const fs::path dir = fresh_dir("order");
  RobotcarWriter w(dir);
  w.write_ldmrs(from_micros(2000), std::span<const Eigen::Vector3d>{});
  try {
    w.write_ldmrs(from_micros(2000), std::span<const Eigen::Vector3d>{});
    FAIL() << "expected WriteError";
  } catch (const WriteError& e) {
    EXPECT_NE(std::string(e.what()).find("ldmrs.timestamps"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

TEST(RobotcarWriter, ADiskThatFillsUpStopsTheRecordingNamingTheFileAndLeavesAValidLog) {
  // Scan k holds 20·k points (480·k bytes); with files limited to 4000 bytes scan 9 cannot be
  // written. The error names its file, and the log is the 8 scans before it: each listed in
  // ldmrs.timestamps with its whole .bin, no partial or temporary file.
  const fs::path dir = fresh_dir("full");
  RobotcarWriter w(dir);
  std::string error;
  int written = 0;
  {
    const test::FileSizeLimit limit(4000);
    ASSERT_TRUE(limit.ok());
    try {
      for (int k = 1; k <= 20; ++k) {
        const std::vector<Eigen::Vector3d> pts(static_cast<std::size_t>(20 * k), Eigen::Vector3d(1.0, 2.0, 3.0));
        w.write_ldmrs(from_micros(1400000000000000 + 80000LL * k), pts);
        ++written;
      }
    } catch (const WriteError& e) {
      error = e.what();
    }
  }
  w.close();
  EXPECT_EQ(written, 8);
  EXPECT_NE(error.find("ldmrs/1400000000720000.bin"), std::string::npos) << error;
  EXPECT_NE(error.find("File too large"), std::string::npos) << error;
  std::istringstream lines(file_bytes(dir / "ldmrs.timestamps"));
  std::string ts, chunk;
  int listed = 0;
  while (lines >> ts >> chunk) {
    ++listed;
    EXPECT_EQ(fs::file_size(dir / "ldmrs" / (ts + ".bin")), static_cast<std::uintmax_t>(480 * listed)) << ts;
  }
  EXPECT_EQ(listed, 8);
  EXPECT_FALSE(fs::exists(dir / "ldmrs" / "1400000000720000.bin"));
  EXPECT_FALSE(has_tmp_files(dir));
  fs::remove_all(dir);
}

TEST(WriteFileAtomic, ErrorNamesTheFile) {
  const fs::path dir = fresh_dir("err");
  fs::create_directories(dir);
  // A regular file where a folder must be: the write cannot succeed.
  std::ofstream(dir / "blocker") << "x";
  const unsigned char b = 1;
  try {
    write_file_atomic(dir / "blocker" / "a.bin", std::span(&b, 1));
    FAIL() << "expected WriteError";
  } catch (const WriteError& e) {
    EXPECT_NE(std::string(e.what()).find("blocker"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

TEST(WriteCalibration, WritesSdkFilesReadableAsText) {
  const fs::path dir = fresh_dir("calib");
  write_robotcar_calibration(dir);
  std::istringstream ldmrs(file_bytes(dir / "extrinsics/ldmrs.txt"));
  double v[6];
  for (double& x : v) ldmrs >> x;
  EXPECT_DOUBLE_EQ(v[0], 1.5349);
  EXPECT_DOUBLE_EQ(v[4], 0.0767);
  std::istringstream right(file_bytes(dir / "models/stereo_wide_right.txt"));
  double m[20];
  for (double& x : m) right >> x;
  EXPECT_DOUBLE_EQ(m[0], 983.044006);
  EXPECT_DOUBLE_EQ(m[2], 643.646973);
  EXPECT_DOUBLE_EQ(m[4 + 4 + 3], 0.239983);  // row 1 (camera y), column 3: the baseline
  EXPECT_DOUBLE_EQ(m[4 + 2], 1.0);           // row 0: camera x = image z
  EXPECT_TRUE(fs::exists(dir / "extrinsics/stereo.txt"));
  EXPECT_TRUE(fs::exists(dir / "extrinsics/ins.txt"));
  EXPECT_FALSE(has_tmp_files(dir));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace evigrid::drivers::record
