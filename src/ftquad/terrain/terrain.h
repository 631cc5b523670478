#pragma once
// Terrain: a height grid of square tiles, rows of increasing difficulty (levels, along +x)
// by columns of tile types (along +y), with a flat border around. Deterministic from a seed.
// For evaluation the same tiles can be laid out as lanes instead: each (level, type) a block
// of `lane_tiles` tiles along +x by `lane_width` across, blocks side by side along +y,
// robots spawning on the middle row's first tile, so that a robot walking forward stays on
// its level for lane_tiles - 1/2 tiles, and drifting sideways for lane_width / 2
// (docs/evaluation.md).
// MuJoCo gets it as one heightfield; the env samples it for the privileged height map.
// As in legged_gym's rough terrain, half of the slope tiles are pits (docs/env.md).
#include <array>
#include <string>
#include <vector>

#include "ftquad/common/config.h"

namespace ftquad {

enum class TileType { kFlat, kSmoothSlope, kRoughSlope, kDiscrete, kStairs };

// Names used in config and on the command line: flat, smooth_slope, rough_slope, discrete, stairs.
const std::vector<std::string>& tile_type_names();
TileType parse_tile_type(const std::string& name);  // throws InputError listing the names
const std::string& tile_type_name(TileType type);

// terrain.* (its defaults: configs/defaults.yaml, as for every spec read from the config).
struct TerrainSpec {
  std::vector<TileType> types;  // one column per entry
  int levels{};
  double tile_size{};   // m, square tiles
  double resolution{};  // m between height samples
  double border{};      // m of flat ground around the tiles
  double platform{};    // m, flat square at each tile centre where robots spawn
  int lane_tiles{};     // 0: the grid (levels along +x); N: lanes of N tiles (above)
  int lane_width{};     // lanes: tiles across (odd, so the spawn row is the middle one)
  unsigned long seed{};
  double slope_max_deg{};        // smooth and rough slopes at the top level
  double rough_noise{};          // m, half-range of the rough slope's uniform bumps
  double discrete_min_height{};  // m, obstacle height at level 0
  double discrete_max_height{};  // m, obstacle height at the top level
  int discrete_count{};
  double discrete_min_size{}, discrete_max_size{};  // m
  double stairs_step_width{};                       // m
  double stairs_min_step_height{};                  // m at level 0
  double stairs_max_step_height{};                  // m at the top level
  std::vector<double> points_x, points_y;           // height-map pattern in the base's yaw frame
  // What the privileged input's height map reads (terrain.height_map): the terrain at the
  // points; as if the ground were flat at its height under the base (what no student can
  // see, taken away at evaluation); or nothing (no points: the blind teacher).
  enum class HeightMap { kSampled, kFlat, kNone } height_map = HeightMap::kSampled;

  static TerrainSpec from_config(const Config& cfg);
  int num_points() const { return static_cast<int>(points_x.size() * points_y.size()); }
};

class Terrain {
 public:
  explicit Terrain(TerrainSpec spec);

  const TerrainSpec& spec() const { return spec_; }
  bool is_flat() const;  // every column flat: the scene uses a plane instead of a heightfield
  int levels() const { return spec_.levels; }
  int num_types() const { return static_cast<int>(spec_.types.size()); }
  // Difficulty in [0, 1] of a level: 0 at level 0, 1 at the top (1 when there is one level).
  double difficulty(int level) const {
    return spec_.levels == 1 ? 1.0 : static_cast<double>(level) / (spec_.levels - 1);
  }
  // Slope tiles (smooth and rough) of every other level go down to their platform, in turn
  // with the neighbouring column (and, in a lane, with the neighbouring tile k along or
  // across), so half of them are pits.
  bool is_pit(int level, int column, int k = 0) const;
  // Where a robot of (level, column) spawns: its tile's centre, or the centre of its lane's
  // first tile in the middle row.
  std::array<double, 2> tile_center(int level, int column) const;
  // The (level, column) of the tile or lane under a world point; -1 each off the tiles.
  std::array<int, 2> tile_at(double x, double y) const;

  // Grid: nx samples along x by ny along y, row-major by y; sample (0, 0) at origin().
  int nx() const { return nx_; }
  int ny() const { return ny_; }
  std::array<double, 2> origin() const { return {-spec_.border, -spec_.border}; }
  const std::vector<float>& heights() const { return heights_; }

  // Height at a world point, interpolated; the border height outside the grid.
  double height(double x, double y) const;
  // The height-map pattern around a base at (x, y) facing yaw: base_z minus terrain height
  // at each point, x-major; writes spec().num_points() values.
  void sample_heights(double x, double y, double yaw, double base_z, float* out) const;

 private:
  TerrainSpec spec_;
  int nx_ = 0, ny_ = 0;
  std::vector<float> heights_;
};

// Fills one tile of n x n samples (spacing spec.resolution) with the given type, a slope
// downhill to the centre when `pit`; tiles.cpp.
void fill_tile(TileType type, double difficulty, bool pit, const TerrainSpec& spec, unsigned long tile_seed, int n,
               float* grid, int row_stride);

}  // namespace ftquad
