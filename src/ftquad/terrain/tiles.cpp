// Tile generators. Each fills an n x n block of heights (metres, spacing spec.resolution),
// leaves the centre platform where robots spawn, and meets its neighbours at height 0 on
// the tile edge (discrete obstacles may cut the edge). Shapes follow the field's usual
// curriculum tiles (pyramid slopes, random bumps, boxes, pyramid stairs).
#include <algorithm>
#include <cmath>

#include "ftquad/common/rng.h"
#include "ftquad/terrain/terrain.h"

namespace ftquad {
namespace {

// Max-norm distance of sample (i, j) from the tile centre, in metres.
double radius(const TerrainSpec& spec, int n, int i, int j) {
  const double half = 0.5 * (n - 1) * spec.resolution;
  return std::max(std::abs(i * spec.resolution - half), std::abs(j * spec.resolution - half));
}

bool on_platform(const TerrainSpec& spec, int n, int i, int j) { return radius(spec, n, i, j) <= 0.5 * spec.platform; }

// Distance from the tile edge towards the centre platform, in metres.
double inset(const TerrainSpec& spec, int n, int i, int j) {
  return 0.5 * (n - 1) * spec.resolution - std::max(radius(spec, n, i, j), 0.5 * spec.platform);
}

// A size that grows from `at_level_0` to `at_top` with the difficulty.
double grown(double at_level_0, double at_top, double difficulty) {
  return at_level_0 + difficulty * (at_top - at_level_0);
}

void pyramid_slope(double difficulty, bool pit, const TerrainSpec& spec, int n, float* grid, int stride) {
  const double grade = (pit ? -1 : 1) * std::tan(difficulty * spec.slope_max_deg * M_PI / 180.0);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) grid[j * stride + i] = static_cast<float>(grade * inset(spec, n, i, j));
}

void add_noise(const TerrainSpec& spec, Rng& rng, int n, float* grid, int stride) {
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i)
      if (!on_platform(spec, n, i, j) && inset(spec, n, i, j) > 0)
        grid[j * stride + i] += static_cast<float>(rng.uniform(-spec.rough_noise, spec.rough_noise));
}

void discrete(double difficulty, const TerrainSpec& spec, Rng& rng, int n, float* grid, int stride) {
  const double extent = (n - 1) * spec.resolution;
  for (int k = 0; k < spec.discrete_count; ++k) {
    const double w = rng.uniform(spec.discrete_min_size, spec.discrete_max_size);
    const double l = rng.uniform(spec.discrete_min_size, spec.discrete_max_size);
    const double cx = rng.uniform(0, extent), cy = rng.uniform(0, extent);
    const double top = grown(spec.discrete_min_height, spec.discrete_max_height, difficulty);
    const double h = (rng.uniform() < 0.5 ? -1 : 1) * rng.uniform(0.5, 1.0) * top;
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        if (std::abs(i * spec.resolution - cx) <= 0.5 * w && std::abs(j * spec.resolution - cy) <= 0.5 * l &&
            !on_platform(spec, n, i, j))
          grid[j * stride + i] = static_cast<float>(h);
  }
}

void pyramid_stairs(double difficulty, const TerrainSpec& spec, int n, float* grid, int stride) {
  const double step = grown(spec.stairs_min_step_height, spec.stairs_max_step_height, difficulty);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i)
      grid[j * stride + i] = static_cast<float>(step * std::floor(inset(spec, n, i, j) / spec.stairs_step_width));
}

}  // namespace

void fill_tile(TileType type, double difficulty, bool pit, const TerrainSpec& spec, unsigned long tile_seed, int n,
               float* grid, int row_stride) {
  Rng rng(tile_seed);
  switch (type) {
    case TileType::kFlat:
      return;
    case TileType::kSmoothSlope:
      return pyramid_slope(difficulty, pit, spec, n, grid, row_stride);
    case TileType::kRoughSlope:
      pyramid_slope(difficulty, pit, spec, n, grid, row_stride);
      return add_noise(spec, rng, n, grid, row_stride);
    case TileType::kDiscrete:
      return discrete(difficulty, spec, rng, n, grid, row_stride);
    case TileType::kStairs:
      return pyramid_stairs(difficulty, spec, n, grid, row_stride);
  }
}

}  // namespace ftquad
