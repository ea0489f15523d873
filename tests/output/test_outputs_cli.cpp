// What `evigrid replay` writes for people, looked at on a short simulated drive: the final
// life-long map shows FO (blue) where ground_truth/truth_labels.png has static structure and the
// trajectory (yellow) where ground_truth/vehicle.csv drove; frame images and plots decode with the
// configured sizes; metrics.csv has one row per frame with sane values. Map persistence through the
// command line: --map continues a saved map, a truncated map file is refused naming the file.
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "tools/output/raster_geometry.hpp"
#include "tools/output/run_outputs.hpp"
#include "tools/output/render.hpp"
#include "tests/support/cli_process.hpp"
#include "tests/support/files.hpp"

namespace evigrid::output {
namespace {

namespace fs = std::filesystem;
using test::file_bytes;
using test::read_csv;
using test::run_cli;

// Small images keep the simulation and the stereo stage quick; the drive covers the start, the
// acceleration and the cruise past facades and parked cars (urban scenario, 0–10 s).
const char* kConfig = R"(
sim:
  image_width: 320
  image_height: 240
pipeline:
  stereo_max_width: 320
  stereo_max_height: 240
stereo:
  camera:
    width: 320
    height: 240
output:
  every_n_frames: 10
  map_save_interval_s: 2.0
eval:
  tolerance_m: 0.7
)";
constexpr double kDurationS = 10.0;

std::size_t column(const std::vector<std::string>& header, const std::string& name) {
  const auto it = std::find(header.begin(), header.end(), name);
  EXPECT_NE(it, header.end()) << name;
  return static_cast<std::size_t>(it - header.begin());
}

class OutputsCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("evigrid_test_outputs_cli_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    std::ofstream(dir_ / "small.yaml") << kConfig;
    sim_ok_ = run_cli({"sim", "--out", (dir_ / "sim").string(), "--duration", std::to_string(kDurationS), "--config",
                       (dir_ / "small.yaml").string()},
                      dir_ / "sim.log") == 0;
    if (sim_ok_) {
      replay_ok_ = run_cli({"replay", (dir_ / "sim").string(), "--out", (dir_ / "full").string(), "--config",
                            (dir_ / "small.yaml").string()},
                           dir_ / "full.log") == 0;
    }
  }
  void SetUp() override {
    ASSERT_TRUE(sim_ok_) << file_bytes(dir_ / "sim.log");
    ASSERT_TRUE(replay_ok_) << file_bytes(dir_ / "full.log");
  }
  static fs::path dir_;
  static bool sim_ok_;
  static bool replay_ok_;
};
fs::path OutputsCli::dir_;
bool OutputsCli::sim_ok_ = false;
bool OutputsCli::replay_ok_ = false;

TEST_F(OutputsCli, FinalLifelongMapIsBlueOnTheTruthsStaticStructureAndYellowAlongTheTruePath) {
  const RasterGeometry map = read_geometry_json(dir_ / "full" / "map" / "geometry.json");
  const cv::Mat img = cv::imread((dir_ / "full" / "map_lifelong.png").string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(img.empty());
  ASSERT_EQ(img.rows, map.width);  // north up: rows along northing
  ASSERT_EQ(img.cols, map.height);
  const RasterGeometry truth = read_geometry_json(dir_ / "sim" / "ground_truth" / "truth_geometry.json");
  const cv::Mat labels = cv::imread((dir_ / "sim" / "ground_truth" / "truth_labels.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(labels.rows, truth.height);
  ASSERT_EQ(labels.cols, truth.width);

  // Every FO pixel: is there static structure (label 2) in the truth within 0.6 m of its centre?
  const int reach = static_cast<int>(std::ceil(0.6 / truth.resolution_m));
  std::size_t fo = 0, fo_on_static = 0;
  for (int r = 0; r < img.rows; ++r) {
    for (int c = 0; c < img.cols; ++c) {
      if (img.at<cv::Vec3b>(r, c) != kStateColours[4]) continue;
      ++fo;
      const auto t = truth.cell_of(map.centre_northing(map.width - 1 - r), map.centre_easting(c));
      if (!t) continue;
      bool hit = false;
      for (int dy = -reach; dy <= reach && !hit; ++dy) {
        for (int dx = -reach; dx <= reach && !hit; ++dx) {
          const int ix = t->ix + dx, iy = t->iy + dy;
          hit = ix >= 0 && iy >= 0 && ix < labels.cols && iy < labels.rows && labels.at<std::uint8_t>(iy, ix) == 2;
        }
      }
      fo_on_static += hit ? 1U : 0U;
    }
  }
  // A floor, not a score (that is `evigrid eval`'s SA): this short drive ends with 81 FO pixels
  // since the time association stopped waiting for partners (fewer laser+stereo pairs, see the
  // README's bench section); the 90 % check below is what says they are in the right places.
  EXPECT_GT(fo, 50U) << "the facades and parked cars seen while driving should end FO";
  EXPECT_GE(static_cast<double>(fo_on_static), 0.9 * static_cast<double>(fo)) << fo_on_static << " of " << fo;

  // The trajectory: the true vehicle positions of the mapped time span lie on yellow pixels.
  const auto traj = read_csv(dir_ / "full" / "trajectory.csv");
  ASSERT_GT(traj.size(), 10U);
  const long long t0 = std::stoll(traj[1][0]), t1 = std::stoll(traj.back()[0]);
  const auto vehicle = read_csv(dir_ / "sim" / "ground_truth" / "vehicle.csv");
  std::size_t samples = 0, on_yellow = 0;
  for (std::size_t i = 1; i < vehicle.size(); ++i) {
    const long long t = std::stoll(vehicle[i][0]);
    if (t < t0 || t > t1) continue;
    const auto cell = map.cell_of(std::stod(vehicle[i][1]), std::stod(vehicle[i][2]));
    ASSERT_TRUE(cell.has_value());
    ++samples;
    const int r = map.width - 1 - cell->ix, c = cell->iy;
    bool yellow = false;
    for (int dr = -1; dr <= 1 && !yellow; ++dr) {
      for (int dc = -1; dc <= 1 && !yellow; ++dc) {
        const int rr = r + dr, cc = c + dc;
        yellow = rr >= 0 && cc >= 0 && rr < img.rows && cc < img.cols && img.at<cv::Vec3b>(rr, cc) == kTrajectoryColour;
      }
    }
    on_yellow += yellow ? 1U : 0U;
  }
  EXPECT_GT(samples, 100U);
  EXPECT_GE(static_cast<double>(on_yellow), 0.95 * static_cast<double>(samples)) << on_yellow << " of " << samples;

  const cv::Mat fused = cv::imread((dir_ / "full" / "map_fused.png").string(), cv::IMREAD_COLOR);
  EXPECT_EQ(fused.size(), img.size());
}

TEST_F(OutputsCli, MetricsHaveOneRowPerFrameAndFrameImagesEveryTenth) {
  const auto rows = read_csv(dir_ / "full" / "metrics.csv");
  ASSERT_GT(rows.size(), 50U);
  const auto& h = rows[0];
  long long previous_seq = -1;
  for (std::size_t r = 1; r < rows.size(); ++r) {
    ASSERT_EQ(rows[r].size(), h.size()) << "row " << r;
    EXPECT_EQ(std::stoull(rows[r][column(h, "frame")]), r - 1);
    const long long seq = std::stoll(rows[r][column(h, "seq")]);
    EXPECT_GT(seq, previous_seq);
    previous_seq = seq;
    for (const char* g : {"laser", "stereo", "fused"}) {
      const double s = std::stod(rows[r][column(h, std::string(g) + "_specificity")]);
      EXPECT_GE(s, 0.5 - 1e-9) << g << " row " << r;
      EXPECT_LE(s, 1.0 + 1e-9) << g << " row " << r;
      const double e = std::stod(rows[r][column(h, std::string(g) + "_entropy")]);
      EXPECT_GE(e, 0.0);
      EXPECT_LE(e, 2.0 * std::log(2.0));
    }
    EXPECT_GE(std::stod(rows[r][column(h, "fusion_conflict_mean")]), 0.0);
    EXPECT_LE(std::stod(rows[r][column(h, "fusion_conflict_mean")]), 1.0);
  }
  // One image per tenth frame unit: frame_<seq>.png for the units 0, 10, 20, ...
  std::size_t images = 0;
  for (const auto& e : fs::directory_iterator(dir_ / "full" / "frames")) {
    const cv::Mat img = cv::imread(e.path().string(), cv::IMREAD_COLOR);
    ASSERT_FALSE(img.empty()) << e.path();
    EXPECT_EQ(img.rows, 240 + 18);
    ++images;
  }
  EXPECT_EQ(images, (rows.size() - 1 + 9) / 10);
  EXPECT_GT(fs::file_size(dir_ / "full" / "drive.avi"), 1000U);
  for (const char* p : {"entropy.png", "specificity.png"}) {
    const cv::Mat img = cv::imread((dir_ / "full" / "plots" / p).string(), cv::IMREAD_COLOR);
    ASSERT_FALSE(img.empty()) << p;
    EXPECT_EQ(img.size(), cv::Size(720, 600));
  }
}

TEST_F(OutputsCli, RunManifestSaysWhatMadeTheFolderAndKeepsTheConfig) {
  const std::string manifest = file_bytes(dir_ / "full" / "run.yaml");
  ASSERT_FALSE(manifest.empty());
  const std::vector<std::string> lines{"  - 'replay'\n",
                                       "  - '" + (dir_ / "sim").string() + "'\n",
                                       "  - '--config'\n",
                                       "config_file: '" + (dir_ / "small.yaml").string() + "'\n",
                                       "config_copy: 'config.yaml'\n",
                                       "evigrid: '0.1.0'\n"};
  for (const std::string& line : lines) {
    EXPECT_NE(manifest.find(line), std::string::npos) << line << " not in\n" << manifest;
  }
  EXPECT_NE(manifest.find("started_utc: '20"), std::string::npos) << manifest;
  EXPECT_EQ(file_bytes(dir_ / "full" / "config.yaml"), file_bytes(dir_ / "small.yaml"));
}

TEST_F(OutputsCli, ARunIntoAnEarlierRunsFolderLeavesNothingOfItThatItDoesNotWriteItself) {
  // An earlier run's frames (more of them), video, debug images and eval of its map, and files of
  // the user's; this run writes no video and no debug images.
  const fs::path out = dir_ / "rerun";
  fs::create_directories(out / "frames");
  fs::create_directories(out / "debug_stereo");
  for (const fs::path& p : {out / "frames" / "frame_999999.png", out / "debug_stereo" / "000004_left.png",
                            out / "drive.avi", out / "eval.json", out / "eval_fused_errors.png",
                            out / "frames" / "notes.txt", out / "my_notes.txt", out / "map.evigmap"}) {
    std::ofstream(p) << "earlier";
  }
  ASSERT_EQ(run_cli({"replay", (dir_ / "sim").string(), "--out", out.string(), "--config", (dir_ / "small.yaml").string(),
                     "--end", "1", "--set", "output.video=false"},
                    dir_ / "rerun.log"),
            0)
      << file_bytes(dir_ / "rerun.log");
  for (const char* gone : {"frames/frame_999999.png", "debug_stereo/000004_left.png", "drive.avi", "eval.json",
                           "eval_fused_errors.png"}) {
    EXPECT_FALSE(fs::exists(out / gone)) << gone;
  }
  for (const char* kept : {"frames/notes.txt", "my_notes.txt"}) EXPECT_EQ(file_bytes(out / kept), "earlier") << kept;
  EXPECT_TRUE(fs::exists(out / "frames" / "frame_000000.png"));  // this run's
  EXPECT_TRUE(fs::exists(out / "map" / "fused.npy"));
  EXPECT_NE(file_bytes(dir_ / "rerun.log").find("removed 5 files an earlier run left in " + out.string()),
            std::string::npos)
      << file_bytes(dir_ / "rerun.log");
  // The earlier map, not continued (no --map of it), is kept aside, not replaced by this run's.
  EXPECT_EQ(file_bytes(out / "map.evigmap.previous"), "earlier");
  EXPECT_NE(file_bytes(out / "map.evigmap"), "earlier");
  EXPECT_NE(file_bytes(dir_ / "rerun.log").find("kept as " + (out / "map.evigmap.previous").string()), std::string::npos)
      << file_bytes(dir_ / "rerun.log");
  // Continued in place (--map OUT/map.evigmap --out OUT): nothing is set aside.
  const std::string this_runs = file_bytes(out / "map.evigmap");
  ASSERT_EQ(run_cli({"replay", (dir_ / "sim").string(), "--out", out.string(), "--config", (dir_ / "small.yaml").string(),
                     "--end", "1", "--set", "output.video=false", "--map", (out / "map.evigmap").string()},
                    dir_ / "rerun2.log"),
            0)
      << file_bytes(dir_ / "rerun2.log");
  EXPECT_EQ(file_bytes(out / "map.evigmap.previous"), "earlier");
  EXPECT_NE(file_bytes(out / "map.evigmap"), this_runs);  // continued: more evidence
}

TEST_F(OutputsCli, EveryFileARunAndItsEvalWriteIsOneAnEarlierRunsCleanupKnows) {
  // A run with every output on (the video, frames, debug images) and eval in its folder: what a
  // later run's cleanup leaves of it is only what a run keeps (the manifest, the map). A new output
  // file not added to remove_previous_run_outputs() fails here.
  const fs::path out = dir_ / "everything";
  ASSERT_EQ(run_cli({"replay", (dir_ / "sim").string(), "--out", out.string(), "--config", (dir_ / "small.yaml").string(),
                     "--end", "1", "--set", "output.video=true", "--debug-stereo=4"},
                    dir_ / "everything.log"),
            0)
      << file_bytes(dir_ / "everything.log");
  ASSERT_EQ(run_cli({"eval", out.string(), "--truth", (dir_ / "sim").string()}, dir_ / "everything_eval.log"), 0)
      << file_bytes(dir_ / "everything_eval.log");
  ASSERT_TRUE(fs::exists(out / "drive.avi"));
  ASSERT_TRUE(fs::exists(out / "eval_fused_errors.png"));
  ASSERT_FALSE(fs::is_empty(out / "debug_stereo"));
  EXPECT_GT(remove_previous_run_outputs(out).size(), 10U);
  std::vector<std::string> left;
  for (const auto& e : fs::recursive_directory_iterator(out)) {
    if (e.is_regular_file()) left.push_back(fs::relative(e.path(), out).string());
  }
  std::sort(left.begin(), left.end());
  EXPECT_EQ(left, (std::vector<std::string>{"config.yaml", "map.evigmap", "run.yaml"}));
}

TEST_F(OutputsCli, EvalWithoutConfigTakesTheRunsConfig) {
  // small.yaml sets eval.tolerance_m 0.7; the run kept it as OUT/config.yaml. An explicit --config
  // (here an empty one: the defaults, 0.5) overrides.
  const fs::path own = dir_ / "eval_own.json";
  ASSERT_EQ(run_cli({"eval", (dir_ / "full").string(), "--truth", (dir_ / "sim").string(), "--json", own.string()},
                    dir_ / "eval_own.log"),
            0)
      << file_bytes(dir_ / "eval_own.log");
  EXPECT_NE(file_bytes(own).find("\"tolerance_m\": 0.7"), std::string::npos) << file_bytes(own);
  std::ofstream(dir_ / "empty.yaml") << "general: {}\n";
  const fs::path given = dir_ / "eval_given.json";
  ASSERT_EQ(run_cli({"eval", (dir_ / "full").string(), "--truth", (dir_ / "sim").string(), "--json", given.string(),
                     "--config", (dir_ / "empty.yaml").string()},
                    dir_ / "eval_given.log"),
            0)
      << file_bytes(dir_ / "eval_given.log");
  EXPECT_NE(file_bytes(given).find("\"tolerance_m\": 0.5"), std::string::npos) << file_bytes(given);
  // --tolerance and --occupied-threshold go over both.
  const fs::path flags = dir_ / "eval_flags.json";
  ASSERT_EQ(run_cli({"eval", (dir_ / "full").string(), "--truth", (dir_ / "sim").string(), "--json", flags.string(),
                     "--tolerance", "0.3", "--occupied-threshold", "0.8"},
                    dir_ / "eval_flags.log"),
            0)
      << file_bytes(dir_ / "eval_flags.log");
  EXPECT_NE(file_bytes(flags).find("\"occupied_threshold\": 0.8, \"observed_threshold\": 0.99, \"tolerance_m\": 0.3,"),
            std::string::npos)
      << file_bytes(flags);
}

TEST_F(OutputsCli, SetArgumentsGoOverTheConfigAndEvalTakesThemFromTheRunAndComparesWithABaseline) {
  // small.yaml says frame images every 10th frame and eval.tolerance_m 0.7; the run's --set says 3
  // and 0.9. The copy of the config stays verbatim, run.yaml lists the arguments, and eval without
  // --config applies them after the copy, and its own after those.
  const fs::path out = dir_ / "set_run";
  ASSERT_EQ(run_cli({"replay", (dir_ / "sim").string(), "--out", out.string(), "--config", (dir_ / "small.yaml").string(),
                     "--end", "2", "--set", "output.every_n_frames=3", "--set", "eval.tolerance_m=0.9"},
                    dir_ / "set_run.log"),
            0)
      << file_bytes(dir_ / "set_run.log");
  std::vector<int> frames;
  for (const auto& e : fs::directory_iterator(out / "frames")) {
    frames.push_back(std::stoi(e.path().stem().string().substr(std::string("frame_").size())));
  }
  std::sort(frames.begin(), frames.end());
  ASSERT_GE(frames.size(), 3U);
  for (const int f : frames) EXPECT_EQ(f % 3, 0) << f;
  EXPECT_EQ(frames[1], 3) << "every third frame, not every tenth";
  const std::string manifest = file_bytes(out / "run.yaml");
  EXPECT_NE(manifest.find("config_set:\n  - 'output.every_n_frames=3'\n  - 'eval.tolerance_m=0.9'\n"), std::string::npos)
      << manifest;
  EXPECT_EQ(file_bytes(out / "config.yaml"), file_bytes(dir_ / "small.yaml"));
  EXPECT_NE(file_bytes(dir_ / "full" / "run.yaml").find("config_set: []\n"), std::string::npos);

  const fs::path own = dir_ / "set_eval_own.json";
  ASSERT_EQ(run_cli({"eval", out.string(), "--truth", (dir_ / "sim").string(), "--json", own.string()},
                    dir_ / "set_eval_own.log"),
            0)
      << file_bytes(dir_ / "set_eval_own.log");
  EXPECT_NE(file_bytes(own).find("\"tolerance_m\": 0.9"), std::string::npos) << file_bytes(own);
  const fs::path later = dir_ / "set_eval_later.json";
  ASSERT_EQ(run_cli({"eval", "--set", "eval.tolerance_m=0.3", out.string(), "--truth", (dir_ / "sim").string(), "--json",
                     later.string()},
                    dir_ / "set_eval_later.log"),
            0)
      << file_bytes(dir_ / "set_eval_later.log");
  EXPECT_NE(file_bytes(later).find("\"tolerance_m\": 0.3"), std::string::npos) << file_bytes(later);

  // The 2 s run against the whole drive as its baseline: both scored with this run's parameters.
  const fs::path compared = dir_ / "set_eval_baseline.log";
  ASSERT_EQ(test::run_cli_all_output({"eval", out.string(), "--truth", (dir_ / "sim").string(), "--json",
                                      (dir_ / "set_cmp.json").string(), "--baseline", (dir_ / "full").string()},
                                     compared),
            0)
      << file_bytes(compared);
  const std::string table = file_bytes(compared);
  EXPECT_NE(table.find("against the baseline " + (dir_ / "full").string() + " (the same truth and eval parameters):"),
            std::string::npos)
      << table;
  EXPECT_NE(table.find("\nfused precision "), std::string::npos) << table;
  EXPECT_NE(table.find("\nregion cells the fused map observed "), std::string::npos) << table;
  EXPECT_NE(run_cli({"eval", out.string(), "--truth", (dir_ / "sim").string(), "--json", (dir_ / "set_cmp.json").string(),
                     "--baseline", (dir_ / "sim").string()},
                    dir_ / "set_eval_bad_baseline.log"),
            0);
  EXPECT_NE(file_bytes(dir_ / "set_eval_bad_baseline.log").find((dir_ / "sim").string() + ": no map here"), std::string::npos)
      << file_bytes(dir_ / "set_eval_bad_baseline.log");

  // A run.yaml whose config_set is not a list of arguments is refused naming the file.
  {
    std::string manifest_text = file_bytes(out / "run.yaml");
    const std::size_t at = manifest_text.find("config_set:");
    ASSERT_NE(at, std::string::npos);
    std::ofstream(out / "run.yaml") << manifest_text.substr(0, at) << "config_set: {a: 1}\n";
    EXPECT_NE(run_cli({"eval", out.string(), "--truth", (dir_ / "sim").string(), "--json", (dir_ / "set_cmp.json").string()},
                      dir_ / "set_eval_bad_manifest.log"),
              0);
    EXPECT_NE(file_bytes(dir_ / "set_eval_bad_manifest.log").find((out / "run.yaml").string() + ": config_set is not a list"),
              std::string::npos)
        << file_bytes(dir_ / "set_eval_bad_manifest.log");
  }

  // A key nobody reads stops the run before it writes anything, naming the argument.
  const fs::path bad = dir_ / "set_bad";
  EXPECT_NE(run_cli({"replay", (dir_ / "sim").string(), "--out", bad.string(), "--config", (dir_ / "small.yaml").string(),
                     "--set", "output.every_n_frame=3"},
                    dir_ / "set_bad.log"),
            0);
  EXPECT_NE(file_bytes(dir_ / "set_bad.log").find("evigrid: error: --set output.every_n_frame=3: unknown key 'output.every_n_frame'"),
            std::string::npos)
      << file_bytes(dir_ / "set_bad.log");
  EXPECT_FALSE(fs::exists(bad));
}

TEST_F(OutputsCli, TruncatedMapFileIsRefusedNamingTheFile) {
  const fs::path bad = dir_ / "truncated.evigmap";
  const std::string all = file_bytes(dir_ / "full" / "map.evigmap");
  ASSERT_GT(all.size(), 1000U);
  std::ofstream(bad, std::ios::binary) << all.substr(0, all.size() / 2);
  const fs::path log = dir_ / "truncated.log";
  EXPECT_NE(run_cli({"replay", (dir_ / "sim").string(), "--out", (dir_ / "trunc_out").string(), "--config",
                     (dir_ / "small.yaml").string(), "--map", bad.string()},
                    log),
            0);
  const std::string err = file_bytes(log);
  EXPECT_NE(err.find("evigrid: error:"), std::string::npos) << err;
  EXPECT_NE(err.find(bad.string()), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir_ / "trunc_out" / "map.evigmap"));
}

TEST_F(OutputsCli, AFullDiskFailsTheRunNamingEachFileItCouldNotWrite) {
  // ulimit -f 40 KB: config.yaml, trajectory.csv (25 KB) and the log fit, metrics.csv (48 KB here),
  // the frame images and the map file do not. evigrid is not killed by SIGXFSZ; it maps to the end and exits 1 saying what is missing.
  const fs::path log = dir_ / "full_disk.log";
  const int code = test::wait_exit(test::spawn_cli({"replay", (dir_ / "sim").string(), "--out",
                                                     (dir_ / "full_disk").string(), "--config",
                                                     (dir_ / "small.yaml").string(), "--log-level", "warn"},
                                                    log, true, 40 * 1024));
  const std::string err = file_bytes(log);
  EXPECT_EQ(code, 1) << err;
  EXPECT_NE(err.find("evigrid: error:"), std::string::npos) << err;
  EXPECT_NE(err.find((dir_ / "full_disk" / "metrics.csv").string() + ": write failed: File too large"), std::string::npos)
      << err;
  EXPECT_NE(err.find("map.evigmap: the map was not saved at the end"), std::string::npos) << err;
  EXPECT_EQ(file_bytes(dir_ / "full_disk" / "config.yaml"), file_bytes(dir_ / "full" / "config.yaml"));
}

TEST_F(OutputsCli, DebugStereoImagesThatCannotBeWrittenFailTheRun) {
  // A file where OUT/debug_stereo/ must go: the first debug image fails, the sink says so once and
  // stops, the mapping goes on, and the run exits 1 naming the folder.
  const fs::path out = dir_ / "debug_blocked";
  fs::remove_all(out);
  fs::create_directories(out);
  std::ofstream(out / "debug_stereo") << "in the way";
  const fs::path log = dir_ / "debug_blocked.log";
  const int code = run_cli({"replay", (dir_ / "sim").string(), "--out", out.string(), "--config",
                            (dir_ / "small.yaml").string(), "--debug-stereo", "10"},
                           log);
  const std::string err = file_bytes(log);
  EXPECT_EQ(code, 1) << err;
  EXPECT_NE(err.find((out / "debug_stereo").string() + ": the stereo debug images stopped being written"),
            std::string::npos)
      << err;
  EXPECT_TRUE(fs::exists(out / "map.evigmap")) << "the mapping itself went through";

  // With another output failing in the same run (a file where the plots folder must go, found at
  // the end), the one error line names both: the debug images' failure is not left to the log alone.
  const fs::path both = dir_ / "debug_and_trajectory_blocked";
  fs::remove_all(both);
  fs::create_directories(both);
  std::ofstream(both / "plots") << "in the way";
  std::ofstream(both / "debug_stereo") << "in the way";
  const fs::path log2 = dir_ / "debug_and_trajectory_blocked.log";
  EXPECT_EQ(run_cli({"replay", (dir_ / "sim").string(), "--out", both.string(), "--config",
                     (dir_ / "small.yaml").string(), "--debug-stereo", "10"},
                    log2),
            1);
  const std::string err2 = file_bytes(log2);
  const std::size_t at = err2.find("evigrid: error:");
  ASSERT_NE(at, std::string::npos) << err2;
  const std::string line = err2.substr(at, err2.find('\n', at) - at);
  EXPECT_NE(line.find((both / "plots").string()), std::string::npos) << line;
  EXPECT_NE(line.find((both / "debug_stereo").string() + ": the stereo debug images stopped being written"),
            std::string::npos)
      << line;
}

/// Every regular file under `dir` with its bytes, by path relative to `dir`.
std::map<std::string, std::string> folder_bytes(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.is_regular_file()) files[fs::relative(e.path(), dir).string()] = file_bytes(e.path());
  }
  return files;
}

TEST_F(OutputsCli, AMapRefusedForItsTilingLeavesTheOutputFolderUntouched) {
  // Continuing OUT/map.evigmap into OUT itself with a config of another tile size: the map is
  // refused, and metrics.csv, trajectory.csv, run.yaml, config.yaml and the map are as they were.
  const fs::path out = dir_ / "refused";
  fs::remove_all(out);
  fs::copy(dir_ / "full", out, fs::copy_options::recursive);
  const auto before = folder_bytes(out);
  ASSERT_TRUE(before.count("metrics.csv") == 1 && before.count("trajectory.csv") == 1 && before.count("config.yaml") == 1);
  std::ofstream(dir_ / "other_tiles.yaml") << kConfig << "grid:\n  tile_cells: 64\n";
  const fs::path map = out / "map.evigmap";
  const fs::path log = dir_ / "refused.log";
  EXPECT_EQ(run_cli({"replay", (dir_ / "sim").string(), "--out", out.string(), "--config",
                     (dir_ / "other_tiles.yaml").string(), "--map", map.string()},
                    log),
            1);
  const std::string err = file_bytes(log);
  EXPECT_NE(err.find(map.string()), std::string::npos) << err;
  EXPECT_NE(err.find("mismatched"), std::string::npos) << err;
  const auto after = folder_bytes(out);
  EXPECT_EQ(after.size(), before.size());
  for (const auto& [name, bytes] : before) {
    EXPECT_TRUE(after.count(name) == 1 && after.at(name) == bytes) << name << " changed";
  }
  fs::remove_all(out);
}

TEST_F(OutputsCli, AMapThatCannotBeSavedFailsTheRunNamingTheFile) {
  // OUT/map.evigmap is a folder that is not empty: every save's rename fails. The periodic saves
  // (every 2 s of the 10 s drive) are logged and counted, the run goes on; the final one fails it.
  const fs::path out = dir_ / "unsavable";
  fs::remove_all(out);
  fs::create_directories(out / "map.evigmap" / "x");
  const fs::path log = dir_ / "unsavable.log";
  EXPECT_EQ(run_cli({"replay", (dir_ / "sim").string(), "--out", out.string(), "--config", (dir_ / "small.yaml").string()},
                    log),
            1);
  const std::string err = file_bytes(log);
  const std::string file = (out / "map.evigmap").string();
  EXPECT_NE(err.find("map save 1 failed: " + file + ": cannot move the new file into place"), std::string::npos) << err;
  EXPECT_NE(err.find("map save 2 failed"), std::string::npos) << err;
  EXPECT_NE(err.find("evigrid: error: " + file + ": the map was not saved at the end"), std::string::npos) << err;
  EXPECT_TRUE(fs::exists(out / "map" / "fused.npy")) << "the rest of the outputs are written";
  // No temporary file is left behind by the failed saves.
  for (const auto& e : fs::directory_iterator(out)) {
    EXPECT_EQ(e.path().filename().string().find("map.evigmap.saving"), std::string::npos) << e.path();
  }
  fs::remove_all(out);
}

TEST_F(OutputsCli, ALogWithoutPosesMapsNothingAndFailsSayingWhy) {
  // Without gps/ins.csv no frame gets a pose: an error naming the missing file, not an empty map.
  const fs::path sim = dir_ / "sim_no_ins";
  fs::remove_all(sim);
  fs::copy(dir_ / "sim", sim, fs::copy_options::recursive);
  fs::remove(sim / "gps" / "ins.csv");
  const fs::path out = dir_ / "no_ins";
  const fs::path log = dir_ / "no_ins.log";
  EXPECT_EQ(run_cli({"replay", sim.string(), "--out", out.string(), "--config", (dir_ / "small.yaml").string()}, log), 1);
  const std::string err = file_bytes(log);
  EXPECT_NE(err.find("evigrid: error: " + sim.string() + ": no frame was mapped: it has no INS fixes (" +
                     (sim / "gps" / "ins.csv").string() + " missing or empty)"),
            std::string::npos)
      << err;
  EXPECT_FALSE(fs::exists(out / "map.evigmap"));
  EXPECT_FALSE(fs::exists(out / "map" / "fused.npy"));
  fs::remove_all(sim);
}

TEST_F(OutputsCli, ContinuingTheSavedMapOnTheSameDriveKeepsItsOriginAndGrowsNoNewTiles) {
  // A second drive over the same area on top of the first one's map.
  const fs::path log = dir_ / "again.log";
  // Into a folder where a killed run's save left its temporary file: removed at the first save.
  const pid_t dead = ::fork();
  if (dead == 0) ::_exit(0);
  int status = 0;
  ::waitpid(dead, &status, 0);
  const fs::path abandoned = dir_ / "again" / ("map.evigmap.saving." + std::to_string(dead) + ".0");
  fs::create_directories(dir_ / "again");
  std::ofstream(abandoned) << "half a map";
  ASSERT_EQ(run_cli({"replay", (dir_ / "sim").string(), "--out", (dir_ / "again").string(), "--config",
                     (dir_ / "small.yaml").string(), "--map", (dir_ / "full" / "map.evigmap").string()},
                    log),
            0)
      << file_bytes(log);
  const RasterGeometry a = read_geometry_json(dir_ / "full" / "map" / "geometry.json");
  const RasterGeometry b = read_geometry_json(dir_ / "again" / "map" / "geometry.json");
  EXPECT_EQ(a.origin_northing_m, b.origin_northing_m);
  EXPECT_EQ(a.origin_easting_m, b.origin_easting_m);
  EXPECT_EQ(a.width, b.width);
  EXPECT_EQ(a.height, b.height);
  EXPECT_NE(file_bytes(dir_ / "full" / "map" / "fused.npy"), file_bytes(dir_ / "again" / "map" / "fused.npy"))
      << "the second drive adds evidence";
  EXPECT_FALSE(fs::exists(abandoned));
  EXPECT_NE(file_bytes(log).find("removed " + abandoned.string() + ", left by a save that was interrupted"),
            std::string::npos)
      << file_bytes(log);
}

}  // namespace
}  // namespace evigrid::output

namespace evigrid::output {
namespace {

TEST_F(OutputsCli, DebugStereoWritesTheFigure3ImagesOfEveryNthStereoFrame) {
  const fs::path out = dir_ / "debug";
  ASSERT_EQ(run_cli({"replay", (dir_ / "sim").string(), "--out", out.string(), "--config",
                     (dir_ / "small.yaml").string(), "--debug-stereo=4"},
                    dir_ / "debug.log"),
            0)
      << file_bytes(dir_ / "debug.log");
  int figures = 0;
  for (const auto& e : fs::directory_iterator(out / "debug_stereo")) {
    const std::string name = e.path().filename().string();
    if (name.find("_figure.png") == std::string::npos) continue;
    ++figures;
    const std::string stem = name.substr(0, name.find('_'));
    for (const char* part : {"disparity", "ground", "obstacles", "v_disparity", "u_disparity", "left"}) {
      const cv::Mat img = cv::imread((out / "debug_stereo" / (stem + "_" + part + ".png")).string());
      EXPECT_FALSE(img.empty()) << stem << " " << part;
    }
  }
  EXPECT_GT(figures, 0);
  fs::remove_all(out);
}

}  // namespace
}  // namespace evigrid::output
