// .npy and geometry.json: round trips, refusal of damaged files, and numpy itself reading them.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <unistd.h>

#include <gtest/gtest.h>

#include "tools/output/npy.hpp"
#include "tools/output/raster_geometry.hpp"

namespace evigrid::output {
namespace {

std::filesystem::path temp(const std::string& name) {
  auto dir = std::filesystem::temp_directory_path() / ("evigrid_npy_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir / name;
}

TEST(Npy, FloatRoundTripKeepsShapeAndBits) {
  std::vector<float> v(3 * 5 * 4);
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = static_cast<float>(i) * 0.1F - 1.0F;
  const auto f = temp("a.npy");
  write_npy(f, std::span<const float>(v), {3, 5, 4});
  const NpyArray a = read_npy(f);
  EXPECT_EQ(a.shape, (std::vector<std::size_t>{3, 5, 4}));
  EXPECT_EQ(a.data, v);
  // Header padded so the data starts on a 64-byte boundary, as the format asks.
  EXPECT_EQ((std::filesystem::file_size(f) - v.size() * 4) % 64, 0U);
}

TEST(Npy, OneDimensionalAndUint8) {
  std::vector<std::uint8_t> v{0, 1, 2, 3, 4, 255};
  const auto f = temp("b.npy");
  write_npy(f, std::span<const std::uint8_t>(v), {6});
  const NpyArray a = read_npy(f);
  ASSERT_EQ(a.shape.size(), 1U);
  EXPECT_EQ(a.shape[0], 6U);
  EXPECT_EQ(a.data[5], 255.0F);
}

TEST(Npy, TruncatedFileIsRefusedNamingIt) {
  std::vector<float> v(100, 1.0F);
  const auto f = temp("c.npy");
  write_npy(f, std::span<const float>(v), {10, 10});
  std::filesystem::resize_file(f, std::filesystem::file_size(f) - 7);
  try {
    read_npy(f);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(f.string()), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos);
  }
  std::ofstream(f) << "not numpy at all";
  EXPECT_THROW(read_npy(f), std::runtime_error);
}

TEST(Npy, ShapeMismatchIsRefused) {
  std::vector<float> v(10);
  EXPECT_THROW(write_npy(temp("d.npy"), std::span<const float>(v), {3, 3}), std::runtime_error);
}

TEST(Npy, NumpyReadsWhatWeWrite) {
  if (std::system("/usr/bin/python3 -c 'import numpy' >/dev/null 2>&1") != 0) {
    GTEST_SKIP() << "needs /usr/bin/python3 with numpy (Debian package python3-numpy)";
  }
  std::vector<float> v{0.5F, 0.25F, 0.125F, 1.0F, 2.0F, 3.0F};
  const auto f = temp("e.npy");
  write_npy(f, std::span<const float>(v), {2, 3});
  const std::string cmd = "/usr/bin/python3 -c \"import numpy as np; a = np.load('" + f.string() +
                          "'); assert a.shape == (2, 3) and a.dtype == np.float32 and a[1, 2] == 3.0 and a[0, 2] == 0.125\"";
  EXPECT_EQ(std::system(cmd.c_str()), 0);
}

TEST(GeometryJson, RoundTripIsExact) {
  RasterGeometry g{0.4, 5734123.123456789, 620012.987654321, 1234, 567};
  const auto f = temp("geometry.json");
  write_geometry_json(f, g);
  const RasterGeometry r = read_geometry_json(f);
  EXPECT_EQ(r.resolution_m, g.resolution_m);
  EXPECT_EQ(r.origin_northing_m, g.origin_northing_m);
  EXPECT_EQ(r.origin_easting_m, g.origin_easting_m);
  EXPECT_EQ(r.width, 1234);
  EXPECT_EQ(r.height, 567);
}

TEST(GeometryJson, MissingFieldIsNamed) {
  const auto f = temp("bad.json");
  std::ofstream(f) << "{\"resolution_m\": 0.4, \"origin_northing_m\": 1, \"width\": 3, \"height\": 4}";
  try {
    read_geometry_json(f);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("origin_easting_m"), std::string::npos) << e.what();
  }
}

TEST(GeometryJson, CellOfUsesNorthingAsX) {
  RasterGeometry g{0.5, 100.0, 200.0, 10, 4};
  auto c = g.cell_of(101.0, 200.6);
  ASSERT_TRUE(c);
  EXPECT_EQ(c->ix, 2);
  EXPECT_EQ(c->iy, 1);
  EXPECT_FALSE(g.cell_of(99.9, 200.6));
}

}  // namespace
}  // namespace evigrid::output
