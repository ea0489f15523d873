// Every knob of the `stereo` config section changes what the stereo chain does (STYLE.md 7).
// One rendered scene (a box at 20 m, a gate arm at 8 m, a low kerb-like box at 10 m on the
// right), processed with one setting changed at a time against the defaults.
#include <algorithm>
#include <cmath>
#include <functional>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "evigrid/stereo_processor.hpp"
#include "tests/stereo/stereo_test_scene.hpp"

namespace evigrid {
namespace {

const test::TestScene& scene() {
  static const test::TestScene sc = [] {
    test::TestScene s;
    s.camera = test::test_camera(1280, 1.8, 0.0);
    s.boxes.push_back(test::TestBox{20.0, 21.5, -1.0, 1.0, 0.0, 1.5});  // box
    s.boxes.push_back(test::TestBox{8.0, 8.3, -4.0, -1.5, 2.0, 2.3});   // gate arm, left
    s.boxes.push_back(test::TestBox{10.0, 10.5, 3.0, 5.0, 0.0, 0.18});  // low step, right
    return s;
  }();
  return sc;
}

const StereoPair& pair() {
  static const StereoPair p = test::render_test_pair(scene(), true);
  return p;
}

GridGeometry geometry() { return test::test_local_geometry(); }

struct Result {
  StereoFrameStats stats;
  EvidenceGrid sg{geometry()};
  cv::Mat disparity;
  cv::Mat prepared_left;
  int processing_width = 0;
};

Result run_with(const std::function<void(StereoParams&)>& change, const StereoPair& in = pair(),
                RemapTables maps = {}) {
  StereoParams p;
  p.camera = scene().camera;
  change(p);
  StereoProcessor proc(p, std::move(maps));
  Result r;
  r.stats = proc.process(in, r.sg);
  r.disparity = proc.disparity16().clone();
  r.prepared_left = proc.debug_images().left;
  r.processing_width = proc.processing_camera().width;
  return r;
}

const Result& base() {
  static const Result r = run_with([](StereoParams&) {});
  return r;
}

double occ_in(const EvidenceGrid& sg, double x0, double x1, double y0, double y1) {
  return test::occ_sum_in(sg, x0, x1, y0, y1);
}
double box_occ(const Result& r) { return occ_in(r.sg, 18.0, 23.5, -2.0, 2.0); }
double gate_occ(const Result& r) { return occ_in(r.sg, 6.5, 10.0, -4.5, -1.0); }
double step_occ(const Result& r) { return occ_in(r.sg, 8.5, 12.0, 2.5, 5.5); }
double total_occ(const Result& r) { return occ_in(r.sg, -100, 100, -100, 100); }
int cells_over(const Result& r, float t) {
  const auto o = r.sg.occ();
  return static_cast<int>(std::count_if(o.begin(), o.end(), [t](float v) { return v > t; }));
}
int disparity_diff(const Result& a, const Result& b) { return cv::countNonZero(a.disparity != b.disparity); }

TEST(StereoKnobs, BaselineSeesTheBoxAndTheGateButNotTheLowStep) {
  ASSERT_EQ(base().stats.status, StereoStatus::kOk);
  EXPECT_EQ(base().stats.ground.source, GroundSource::kFitted);
  EXPECT_GT(box_occ(base()), 2.0);
  EXPECT_GT(gate_occ(base()), 1.0);
  EXPECT_LT(step_occ(base()), 0.05);  // 0.18 m: below min_height_m
}

TEST(StereoKnobs, DisparitySettingsChangeTheDisparityMap) {
  const std::function<void(StereoParams&)> changes[] = {
      [](StereoParams& p) { p.disparity.matcher = MatcherKind::kSemiGlobal; },
      [](StereoParams& p) { p.disparity.block_size = 9; },
      [](StereoParams& p) { p.disparity.uniqueness_ratio = 40; },
      [](StereoParams& p) { p.disparity.texture_threshold = 2000; },
      [](StereoParams& p) { p.disparity.speckle_window = 0; },
      [](StereoParams& p) { p.disparity.speckle_range = 16; },
      [](StereoParams& p) { p.disparity.prefilter_cap = 5; },
  };
  for (std::size_t i = 0; i < std::size(changes); ++i) {
    EXPECT_GT(disparity_diff(run_with(changes[i]), base()), 100) << "change " << i;
  }
  // SGBM-only knobs, against SGBM with defaults.
  const Result sgbm = run_with([](StereoParams& p) { p.disparity.matcher = MatcherKind::kSemiGlobal; });
  const std::function<void(StereoParams&)> sg_changes[] = {
      [](StereoParams& p) { p.disparity.sgbm_block_size = 11; },
      [](StereoParams& p) { p.disparity.sgbm_p1 = 50; p.disparity.sgbm_p2 = 3000; },
      [](StereoParams& p) { p.disparity.sgbm_3way = false; },
  };
  for (std::size_t i = 0; i < std::size(sg_changes); ++i) {
    const Result r = run_with([&](StereoParams& p) {
      p.disparity.matcher = MatcherKind::kSemiGlobal;
      sg_changes[i](p);
    });
    EXPECT_GT(disparity_diff(r, sgbm), 100) << "sgbm change " << i;
  }
  EXPECT_GT(box_occ(sgbm), 2.0);  // SGBM finds the box too
}

TEST(StereoKnobs, NumDisparitiesBoundsTheNearRange) {
  // 16 disparities at half resolution: nothing nearer than f·b/15 ≈ 7.9 m is matched, so the gate
  // at 8 m (d ≈ 14.7) is at the edge and the max disparity seen drops below 16.
  const Result r = run_with([](StereoParams& p) {
    p.disparity.num_disparities = 16;
    p.model.udisp_max_disparity = 15;
  });
  double mx = 0;
  cv::minMaxLoc(r.disparity, nullptr, &mx);
  EXPECT_LT(mx, 16 * kDisparityScale);
  double base_mx = 0;
  cv::minMaxLoc(base().disparity, nullptr, &base_mx);
  EXPECT_GT(base_mx, 16 * kDisparityScale);
}

TEST(StereoKnobs, ScaleSetsTheProcessingResolution) {
  const Result r = run_with([](StereoParams& p) { p.image.scale = 0.25; });
  EXPECT_EQ(r.processing_width, 320);
  EXPECT_EQ(base().processing_width, 640);
}

TEST(StereoKnobs, BayerPatternDecidesTheDemosaic) {
  // A pure red scene mosaicked as GBRG: red sits at (odd row, even column). Demosaicked as GBRG
  // it is red; read as RGGB the red sites are taken for green/blue.
  cv::Mat mosaic(8, 8, CV_8UC1, cv::Scalar(0));
  for (int r = 1; r < 8; r += 2)
    for (int c = 0; c < 8; c += 2) mosaic.at<std::uint8_t>(r, c) = 200;
  cv::Mat bgr;
  cv::cvtColor(mosaic, bgr, bayer_to_bgr_code(resolve_pattern(BayerPattern::kGBRG, PixelFormat::kMono8)));
  const cv::Vec3b centre = bgr.at<cv::Vec3b>(4, 4);
  EXPECT_GT(centre[2], 150);  // red
  EXPECT_LT(centre[1], 50);
  EXPECT_LT(centre[0], 50);
  cv::cvtColor(mosaic, bgr, bayer_to_bgr_code(resolve_pattern(BayerPattern::kRGGB, PixelFormat::kMono8)));
  EXPECT_LT(bgr.at<cv::Vec3b>(4, 4)[2], 150);
  // From the message: the frame's own format.
  EXPECT_EQ(resolve_pattern(BayerPattern::kFromMessage, PixelFormat::kBayerGB8), PixelFormat::kBayerGB8);
  EXPECT_EQ(bayer_to_gray_code(PixelFormat::kBayerGB8), cv::COLOR_BayerGR2GRAY);
  // In the chain: reading the grey mosaic as mono skips the demosaic (a different image).
  const Result mono = run_with([](StereoParams& p) { p.image.pattern = BayerPattern::kMono; });
  EXPECT_GT(cv::countNonZero(mono.prepared_left != base().prepared_left), 1000);
}

TEST(StereoKnobs, HalfScaleBayerTakesOneGreyPixelPerCell) {
  // 4×4 GBRG mosaic (row 0 G B, row 1 R G), processed at half scale: each 2×2 cell becomes
  // (77·R + 75·(G1 + G2) + 29·B + 128) >> 8.
  const cv::Mat mosaic = (cv::Mat_<std::uint8_t>(4, 4) << 100, 50, 0, 0,    //
                          200, 120, 255, 0,                                  //
                          10, 20, 30, 40,                                    //
                          30, 40, 50, 60);
  StereoCamera cam;
  cam.width = 4;
  cam.height = 4;
  ImagePrepParams half;
  half.scale = 0.5;
  ImagePreparer cells(cam, half);
  ASSERT_TRUE(cells.uses_cell_demosaic());
  ASSERT_EQ(cells.prepare(mosaic, mosaic, PixelFormat::kBayerGB8), PrepStatus::kOk);
  const cv::Mat expected = (cv::Mat_<std::uint8_t>(2, 2) << 130, 77,  // 33478 >> 8, 19763 >> 8
                            26, 46);                                   // 6768 >> 8, 11888 >> 8
  EXPECT_EQ(cv::countNonZero(cells.left() != expected), 0) << cells.left();
  // Full resolution keeps the full demosaic (OpenCV's), and so do rectification maps.
  ImagePrepParams full;
  full.scale = 1.0;
  ImagePreparer whole(cam, full);
  EXPECT_FALSE(whole.uses_cell_demosaic());
  ASSERT_EQ(whole.prepare(mosaic, mosaic, PixelFormat::kBayerGB8), PrepStatus::kOk);
  cv::Mat grey;
  cv::cvtColor(mosaic, grey, bayer_to_gray_code(PixelFormat::kBayerGB8));
  EXPECT_EQ(cv::countNonZero(whole.left() != grey), 0);
  RemapTables maps;
  maps.left_x = maps.right_x = cv::Mat(4, 4, CV_32FC1, cv::Scalar(1.0F));
  maps.left_y = maps.right_y = cv::Mat(4, 4, CV_32FC1, cv::Scalar(1.0F));
  half.rectification = Rectification::kMaps;
  EXPECT_FALSE(ImagePreparer(cam, half, maps).uses_cell_demosaic());
  // The whole chain at the default half scale takes the cell path on the rendered Bayer pair.
  EXPECT_TRUE(ImagePreparer(scene().camera, ImagePrepParams{}).uses_cell_demosaic());
}

TEST(StereoKnobs, RectificationMapsAreApplied) {
  // A map that shifts the left image 8 px: the prepared image moves, the disparity changes.
  const StereoCamera& cam = scene().camera;
  RemapTables maps;
  maps.left_x.create(cam.height, cam.width, CV_32FC1);
  maps.left_y.create(cam.height, cam.width, CV_32FC1);
  for (int r = 0; r < cam.height; ++r) {
    for (int c = 0; c < cam.width; ++c) {
      maps.left_x.at<float>(r, c) = static_cast<float>(c + 8);
      maps.left_y.at<float>(r, c) = static_cast<float>(r);
    }
  }
  maps.right_x = maps.left_x.clone();
  maps.right_y = maps.left_y.clone();
  const Result none = run_with([](StereoParams& p) { p.image.rectification = Rectification::kNone; }, pair(), maps);
  EXPECT_EQ(cv::countNonZero(none.prepared_left != base().prepared_left), 0);  // maps ignored
  const Result r = run_with([](StereoParams& p) { p.image.rectification = Rectification::kMaps; }, pair(), maps);
  EXPECT_GT(cv::countNonZero(r.prepared_left != base().prepared_left), 10000);
  // Shifted 8 px at input = 4 px at half resolution: column 100 now shows what column 104 showed.
  cv::Mat a = r.prepared_left(cv::Rect(100, 300, 200, 50));
  cv::Mat b = base().prepared_left(cv::Rect(104, 300, 200, 50));
  cv::Mat diff;
  cv::absdiff(a, b, diff);
  EXPECT_LT(cv::mean(diff)[0], 3.0);
}

TEST(StereoKnobs, FrameCheckThresholdsSkipFrames) {
  EXPECT_EQ(run_with([](StereoParams& p) { p.model.min_texture_stddev = 120.0; }).stats.status, StereoStatus::kNoTexture);
  EXPECT_EQ(run_with([](StereoParams& p) { p.model.min_valid_fraction = 0.99; }).stats.status,
            StereoStatus::kNoValidDisparity);
}

TEST(StereoKnobs, RowsOfInterestLimitWhatIsClassified) {
  // Rows below 40 % of the height only: the gate (high in the image) and the box top are cut.
  const Result r = run_with([](StereoParams& p) { p.model.roi_top_frac = 0.52; });
  EXPECT_LT(gate_occ(r), 0.05);
  const Result r2 = run_with([](StereoParams& p) { p.model.roi_bottom_frac = 0.45; });
  EXPECT_EQ(r2.stats.ground.source, GroundSource::kNominal);  // no ground rows left to fit
}

TEST(StereoKnobs, GroundFitSettings) {
  EXPECT_EQ(run_with([](StereoParams& p) { p.model.vdisp_min_count = 100000; }).stats.ground.source,
            GroundSource::kNominal);
  const Result tight = run_with([](StereoParams& p) { p.model.ransac_tolerance_px = 0.2; });
  EXPECT_LT(tight.stats.ground.inlier_rows, base().stats.ground.inlier_rows);
  EXPECT_EQ(tight.stats.ground.source, GroundSource::kFitted);
  EXPECT_EQ(run_with([](StereoParams& p) {
              p.model.ransac_tolerance_px = 0.2;
              p.model.min_inlier_frac = 0.95;
            }).stats.ground.source,
            GroundSource::kNominal);
  // Plausibility window around the nominal mounting: 2.3 m nominal vs 1.8 m true.
  const auto off = [](double dev) {
    return run_with([dev](StereoParams& p) {
      p.camera.nominal_height_m = 2.3;
      p.model.max_height_dev_m = dev;
    });
  };
  EXPECT_EQ(off(0.6).stats.ground.source, GroundSource::kFitted);
  EXPECT_EQ(off(0.3).stats.ground.source, GroundSource::kNominal);
  const auto pitched = [](double dev) {
    return run_with([dev](StereoParams& p) {
      p.camera.nominal_pitch_rad = 0.05;
      p.model.max_pitch_dev_rad = dev;
    });
  };
  EXPECT_EQ(pitched(0.08).stats.ground.source, GroundSource::kFitted);
  EXPECT_EQ(pitched(0.02).stats.ground.source, GroundSource::kNominal);
  // The RANSAC is seeded: the same seed gives the same line; few iterations from another seed
  // need not, but still give a plausible ground.
  const Result again = run_with([](StereoParams&) {});
  EXPECT_EQ(again.stats.ground.slope, base().stats.ground.slope);
  EXPECT_EQ(again.stats.ground.intercept, base().stats.ground.intercept);
  const Result few = run_with([](StereoParams& p) {
    p.model.ransac_iterations = 3;
    p.model.ransac_seed = 99;
  });
  EXPECT_NEAR(few.stats.ground.height_m, 1.8, 0.3);
}

TEST(StereoKnobs, HeightBandSelectsObstacles) {
  // The 0.18 m step is ~9 px tall at 10 m: under the count threshold of 11, so lower it for both.
  EXPECT_LT(step_occ(run_with([](StereoParams& p) { p.model.udisp_min_count = 4; })), 0.05);
  EXPECT_GT(step_occ(run_with([](StereoParams& p) {
              p.model.udisp_min_count = 4;
              p.model.min_height_m = 0.08;
            })),
            0.5);
  EXPECT_LT(gate_occ(run_with([](StereoParams& p) { p.model.max_height_m = 1.7; })), 0.05);
}

TEST(StereoKnobs, UDisparityRangeAndCount) {
  // The box at 20 m has d ≈ 5.9: a minimum disparity of 7 drops it, keeps the gate (d ≈ 14.7).
  const Result r = run_with([](StereoParams& p) { p.model.udisp_min_disparity = 7; });
  EXPECT_LT(box_occ(r), 0.05);
  EXPECT_GT(gate_occ(r), 1.0);
  const Result r2 = run_with([](StereoParams& p) { p.model.udisp_max_disparity = 12; });
  EXPECT_LT(gate_occ(r2), 0.05);
  EXPECT_EQ(run_with([](StereoParams& p) { p.model.udisp_min_count = 5000; }).stats.occupied_cells, 0);
}

TEST(StereoKnobs, GaussianSpreadSettings) {
  const int base_cells = cells_over(base(), 0.01F);
  const int wide_u = cells_over(run_with([](StereoParams& p) { p.model.sigma_u_px = 60.0; }), 0.01F);
  const int narrow_d = cells_over(run_with([](StereoParams& p) { p.model.sigma_d_px = 0.1; }), 0.01F);
  const int window_f = cells_over(run_with([](StereoParams& p) { p.model.window_forward_cells = 15; }), 0.01F);
  const int window_l = cells_over(run_with([](StereoParams& p) { p.model.window_lateral_cells = 1; }), 0.01F);
  EXPECT_GT(wide_u, base_cells);
  EXPECT_LT(narrow_d, base_cells);
  EXPECT_GT(window_f, base_cells);
  EXPECT_LT(window_l, base_cells);
}

TEST(StereoKnobs, ActivationAndConfidenceScaleTheMasses) {
  const Result low_a = run_with([](StereoParams& p) { p.model.alpha_a = 0.01; });
  EXPECT_LT(total_occ(low_a), 0.5 * total_occ(base()));
  const Result conf = run_with([](StereoParams& p) { p.model.confidence = 0.35; });
  const auto o = conf.sg.occ();
  EXPECT_LE(*std::max_element(o.begin(), o.end()), 0.35F + 1e-6F);
  EXPECT_NEAR(total_occ(conf), 0.5 * total_occ(base()), 1e-3 * total_occ(base()));
}

TEST(StereoKnobs, MaxRangeDropsFarEvidence) {
  const Result r = run_with([](StereoParams& p) { p.model.max_range_m = 15.0; });
  EXPECT_LT(box_occ(r), 0.05);
  EXPECT_GT(gate_occ(r), 1.0);
}

TEST(StereoKnobs, CameraGeometryMovesTheEvidence) {
  // Extrinsics: the camera 1.5 m ahead of the vehicle origin moves the box 1.5 m forward.
  const Result ahead = run_with([](StereoParams& p) {
    p.camera.camera_to_vehicle = pose_from_xyzrpy(1.5, 0, 0, 0, 0, 0);
  });
  EXPECT_GT(occ_in(ahead.sg, 20.0, 25.0, -2.0, 2.0), 2.0);
  EXPECT_LT(occ_in(ahead.sg, 17.0, 19.2, -2.0, 2.0), 0.2 * occ_in(base().sg, 17.0, 19.2, -2.0, 2.0) + 0.05);
  // A baseline twice the true one puts the box twice as far (out of the 40 m range).
  const Result wide = run_with([](StereoParams& p) { p.camera.baseline_m *= 2.0; });
  EXPECT_LT(box_occ(wide), 0.05);
  // A focal length 20 % short shrinks every range by 20 %: the box moves to ≈ 16 m.
  const Result shortf = run_with([](StereoParams& p) { p.camera.f_px *= 0.8; });
  EXPECT_GT(occ_in(shortf.sg, 14.5, 18.0, -2.0, 2.0), 2.0);
  // The principal point moved 100 px right shifts lateral positions left by 100·b/d.
  const Result cx = run_with([](StereoParams& p) { p.camera.cx_px += 100.0; });
  EXPECT_GT(occ_in(cx.sg, 18.0, 23.5, -4.0, -0.5), 1.0);
}

}  // namespace
}  // namespace evigrid
