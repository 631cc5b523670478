#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "ftquad/common/error.h"
#include "helpers.h"

namespace ftquad {
namespace {

TerrainSpec terrain_spec(const std::vector<std::string>& sets) {
  return TerrainSpec::from_config(test::config_with(sets));
}

TEST(Terrain, TilesAreDeterministicFromTheSeed) {
  const auto spec = terrain_spec({"terrain.types=[rough_slope, discrete, stairs]"});
  EXPECT_EQ(Terrain(spec).heights(), Terrain(spec).heights());
  auto other = spec;
  other.seed = 2;
  EXPECT_NE(Terrain(spec).heights(), Terrain(other).heights());
}

TEST(Terrain, SmoothSlopeHasTheConfiguredAngleAndEveryOtherLevelIsAPit) {
  const auto spec = terrain_spec({"terrain.types=[smooth_slope]", "terrain.levels=4", "terrain.slope_max_deg=24"});
  const Terrain t(spec);
  const double degrees[] = {0, 8, 16, 24};  // 0 at level 0, the configured angle at the top
  for (int level = 0; level < t.levels(); ++level) {
    const auto c = t.tile_center(level, 0);
    // Along +x, between the platform and the tile edge: a straight slope, down on a hill
    // (levels 0 and 2), up out of a pit (levels 1 and 3).
    const double x0 = c[0] + 1.5, x1 = c[0] + 3.0;
    const double grade = (t.height(x0, c[1]) - t.height(x1, c[1])) / (x1 - x0);
    const double sign = level % 2 == 1 ? -1 : 1;
    EXPECT_EQ(t.is_pit(level, 0), level % 2 == 1);
    EXPECT_NEAR(grade, sign * std::tan(degrees[level] * M_PI / 180), 1e-4) << "level " << level;
    EXPECT_NEAR(t.height(c[0] + 4.0, c[1]), 0.0, 1e-4);  // meets its neighbours at 0 on the edge
  }
}

// Relief (highest minus lowest point) and largest |height| of a tile.
std::pair<double, double> relief(const Terrain& t, int level, int col) {
  const auto c = t.tile_center(level, col);
  double lo = 1e9, hi = -1e9;
  for (double dx = -3.9; dx <= 3.9; dx += 0.1)
    for (double dy = -3.9; dy <= 3.9; dy += 0.1) {
      const double h = t.height(c[0] + dx, c[1] + dy);
      lo = std::min(lo, h);
      hi = std::max(hi, h);
    }
  return {hi - lo, std::max(hi, -lo)};
}

TEST(Terrain, LevelsGetHarder) {
  const auto spec = terrain_spec({"terrain.types=[discrete, stairs, smooth_slope, rough_slope]", "terrain.levels=3"});
  const Terrain t(spec);
  for (int col = 0; col < 4; ++col) {
    EXPECT_LT(relief(t, 0, col).first, relief(t, 1, col).first) << tile_type_name(spec.types[col]);
    EXPECT_LT(relief(t, 1, col).first, relief(t, 2, col).first) << tile_type_name(spec.types[col]);
  }
}

TEST(Terrain, TheDefaultsAreLeggedGymsRoughTerrain) {
  const auto spec = terrain_spec({"terrain.types=[smooth_slope, rough_slope, discrete]"});
  const Terrain t(spec);
  ASSERT_EQ(t.levels(), 10);
  // Discrete obstacles: up to 5 cm at level 0, up to 23 cm at the top (each box 0.5-1 of that).
  EXPECT_LE(relief(t, 0, 2).second, 0.05 + 1e-6);
  EXPECT_GT(relief(t, 0, 2).second, 0.04);
  EXPECT_LE(relief(t, 9, 2).second, 0.23 + 1e-6);
  EXPECT_GT(relief(t, 9, 2).second, 0.2);
  // Rough slope at level 0 (no slope yet): bumps of +-5 cm.
  EXPECT_LE(relief(t, 0, 1).second, 0.05 + 1e-6);
  EXPECT_GT(relief(t, 0, 1).second, 0.045);
  // Half of the slope tiles go down to a sunken platform, the others up to a raised one.
  int pits = 0;
  for (int col = 0; col < 2; ++col)
    for (int level = 1; level < 10; ++level) {
      const auto c = t.tile_center(level, col);
      const double platform = t.height(c[0], c[1]);
      pits += t.is_pit(level, col);
      EXPECT_EQ(platform < -0.1, t.is_pit(level, col)) << level << " " << col;
      EXPECT_EQ(platform > 0.1, !t.is_pit(level, col)) << level << " " << col;
    }
  EXPECT_EQ(pits, 9);            // of 18 tiles above level 0 (at level 0 the slopes are flat)
  EXPECT_FALSE(t.is_pit(3, 2));  // obstacles are never pits
}

TEST(Terrain, FlatTerrainIsAPlaneAndOthersAreNot) {
  EXPECT_TRUE(Terrain(terrain_spec({})).is_flat());
  EXPECT_FALSE(Terrain(terrain_spec({"terrain.types=[flat, stairs]"})).is_flat());
}

TEST(Terrain, HeightMapIsRelativeToTheBaseAndFollowsYaw) {
  const auto spec = terrain_spec({"terrain.types=[smooth_slope]", "terrain.levels=1"});
  ASSERT_EQ(spec.num_points(), 140);
  const Terrain t(spec);
  const auto c = t.tile_center(0, 0);
  std::vector<float> facing_x(140), facing_y(140);
  t.sample_heights(c[0] + 2.0, c[1], 0.0, 1.0, facing_x.data());
  t.sample_heights(c[0] + 2.0, c[1], M_PI / 2, 1.0, facing_y.data());
  // Facing +x down the slope: points ahead (larger x, later in x-major order) are lower.
  EXPECT_GT(facing_x.back(), facing_x.front());
  EXPECT_NEAR(facing_x[7 * 10 + 5], 1.0 - t.height(c[0] + 2.0 + 0.05, c[1] + 0.05), 1e-5);
  // Facing +y the slope runs across: along the pattern's y the points now go up the slope.
  EXPECT_NE(facing_x, facing_y);
}

// terrain.height_map flat: every point reads the ground under the base, as a flat floor at
// that height would; none: no points at all; anything else is named.
TEST(Terrain, TheFlatHeightMapReadsTheGroundUnderTheBaseAtEveryPoint) {
  const std::vector<std::string> slope = {"terrain.types=[smooth_slope]", "terrain.levels=1"};
  auto with = [&](const std::string& set) {
    std::vector<std::string> sets = slope;
    sets.push_back(set);
    return terrain_spec(sets);
  };
  const Terrain sampled(with("terrain.height_map=sampled")), flat(with("terrain.height_map=flat"));
  const auto c = sampled.tile_center(0, 0);
  const double x = c[0] + 2.0, y = c[1] + 0.3;
  std::vector<float> seen(140), flattened(140);
  sampled.sample_heights(x, y, 0.4, 1.0, seen.data());
  flat.sample_heights(x, y, 0.4, 1.0, flattened.data());
  EXPECT_NE(*std::min_element(seen.begin(), seen.end()), *std::max_element(seen.begin(), seen.end()));
  for (float v : flattened) EXPECT_NEAR(v, 1.0 - sampled.height(x, y), 1e-5);
  EXPECT_EQ(with("terrain.height_map=none").num_points(), 0);
  try {
    with("terrain.height_map=blurred");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'blurred'"), std::string::npos) << e.what();
  }
}

// Evaluation lanes: each (level, type) a block of tiles along +x and across, its middle
// row's first the grid's own tile, the others new tiles of the same kind; a robot walking
// +x, or drifting a tile aside, stays on its level.
TEST(Terrain, LanesLayTheSameTilesAlongTheWalk) {
  const std::vector<std::string> sets = {"terrain.types=[smooth_slope, discrete]", "terrain.levels=4"};
  const Terrain grid(terrain_spec(sets));
  auto lane_sets = sets;
  lane_sets.push_back("terrain.lane_tiles=3");
  lane_sets.push_back("terrain.lane_width=3");
  const Terrain lanes(terrain_spec(lane_sets));
  const double size = grid.spec().tile_size;
  for (int level = 0; level < 4; ++level)
    for (int col = 0; col < 2; ++col) {
      const auto g = grid.tile_center(level, col), l = lanes.tile_center(level, col);
      for (double dx : {-3.0, -1.3, 0.0, 2.2, 3.9})
        for (double dy : {-3.5, 0.4, 3.1})
          EXPECT_NEAR(grid.height(g[0] + dx, g[1] + dy), lanes.height(l[0] + dx, l[1] + dy), 1e-5);
      // Walking on along the lane, or drifting a tile to either side: the same level and
      // type until its end, then off the tiles.
      for (double ahead : {0.0, size, 2 * size, 2.49 * size})
        for (double aside : {-1.49 * size, 0.0, 1.49 * size}) {
          const std::array<int, 2> at = lanes.tile_at(l[0] + ahead, l[1] + aside);
          EXPECT_EQ(at[0], level);
          EXPECT_EQ(at[1], col);
        }
      EXPECT_EQ(lanes.tile_at(l[0] + 2.51 * size, l[1])[0], -1);
      if (level + col > 0) {
        EXPECT_NE(lanes.tile_at(l[0], l[1] - 1.51 * size), (std::array<int, 2>{level, col}));
      }
      EXPECT_EQ(grid.tile_at(g[0], g[1]), (std::array<int, 2>{level, col}));
    }
  // The lane's next tiles are tiles of their own: another obstacle field, the slope turned.
  const auto d = lanes.tile_center(3, 1);
  double differ = 0;
  for (double dx = -3.5; dx <= 3.5; dx += 0.5)
    for (double dy = -3.5; dy <= 3.5; dy += 0.5)
      differ += std::abs(lanes.height(d[0] + dx, d[1] + dy) - lanes.height(d[0] + size + dx, d[1] + dy));
  EXPECT_GT(differ, 1.0);
  EXPECT_NE(lanes.is_pit(1, 0, 0), lanes.is_pit(1, 0, 1));
  EXPECT_THROW(terrain_spec({"terrain.lane_tiles=-1"}), InputError);
  EXPECT_THROW(terrain_spec({"terrain.lane_width=2"}), InputError);  // no middle row to spawn on
}

TEST(Terrain, OversizedGridIsAnInputError) {
  EXPECT_THROW(Terrain(terrain_spec({"terrain.levels=100000"})), InputError);
}

TEST(Terrain, UnknownTypeIsNamed) {
  try {
    terrain_spec({"terrain.types=[lava]"});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("lava"), std::string::npos);
  }
}

}  // namespace
}  // namespace ftquad
