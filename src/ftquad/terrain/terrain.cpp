#include "ftquad/terrain/terrain.h"

#include <algorithm>
#include <cmath>

#include "ftquad/common/error.h"

namespace ftquad {

const std::vector<std::string>& tile_type_names() {
  static const std::vector<std::string> names = {"flat", "smooth_slope", "rough_slope", "discrete", "stairs"};
  return names;
}

TileType parse_tile_type(const std::string& name) {
  const auto& names = tile_type_names();
  const auto it = std::find(names.begin(), names.end(), name);
  if (it == names.end()) {
    std::string list;
    for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
    throw InputError("unknown terrain type '" + name + "' (types: " + list + ")");
  }
  return static_cast<TileType>(it - names.begin());
}

const std::string& tile_type_name(TileType type) { return tile_type_names()[static_cast<int>(type)]; }

TerrainSpec TerrainSpec::from_config(const Config& cfg) {
  TerrainSpec s;
  for (const auto& name : cfg.strs("terrain.types")) s.types.push_back(parse_tile_type(name));
  if (s.types.empty()) throw InputError("config key 'terrain.types' must name at least one type");
  int seed = 0;
  cfg.read("terrain", {{"levels", s.levels},
                       {"tile_size", s.tile_size},
                       {"resolution", s.resolution},
                       {"border", s.border},
                       {"platform", s.platform},
                       {"lane_tiles", s.lane_tiles},
                       {"lane_width", s.lane_width},
                       {"seed", seed},
                       {"slope_max_deg", s.slope_max_deg},
                       {"rough_noise", s.rough_noise},
                       {"discrete.min_height", s.discrete_min_height},
                       {"discrete.max_height", s.discrete_max_height},
                       {"discrete.count", s.discrete_count},
                       {"discrete.min_size", s.discrete_min_size},
                       {"discrete.max_size", s.discrete_max_size},
                       {"stairs.step_width", s.stairs_step_width},
                       {"stairs.min_step_height", s.stairs_min_step_height},
                       {"stairs.max_step_height", s.stairs_max_step_height},
                       {"height_points.x", s.points_x},
                       {"height_points.y", s.points_y}});
  s.seed = static_cast<unsigned long>(seed);
  const std::string height_map = cfg.str("terrain.height_map");
  if (height_map == "flat") s.height_map = TerrainSpec::HeightMap::kFlat;
  else if (height_map == "none") s.height_map = TerrainSpec::HeightMap::kNone, s.points_x.clear(), s.points_y.clear();
  else if (height_map != "sampled")
    throw InputError("config key 'terrain.height_map' is '" + height_map + "'; it takes sampled, flat or none");
  if (s.levels < 1) throw InputError("config key 'terrain.levels' must be at least 1");
  if (!(s.resolution > 0) || !(s.tile_size >= 4 * s.resolution))
    throw InputError(
        "config keys 'terrain.resolution' and 'terrain.tile_size' must be positive, a tile at least 4 samples wide");
  if (!(s.border >= 0)) throw InputError("config key 'terrain.border' must not be negative");
  if (s.lane_tiles < 0) throw InputError("config key 'terrain.lane_tiles' must not be negative");
  if (s.lane_width < 1 || s.lane_width % 2 == 0)
    throw InputError("config key 'terrain.lane_width' must be odd and positive");
  if (!(s.discrete_min_height >= 0 && s.discrete_max_height >= s.discrete_min_height) ||
      !(s.stairs_min_step_height >= 0 && s.stairs_max_step_height >= s.stairs_min_step_height))
    throw InputError("config keys 'terrain.discrete.*_height' and 'terrain.stairs.*_step_height' need 0 <= min <= max");
  if (!(s.slope_max_deg >= 0 && s.slope_max_deg < 60))
    throw InputError("config key 'terrain.slope_max_deg' must be in [0, 60)");
  return s;
}

Terrain::Terrain(TerrainSpec spec) : spec_(std::move(spec)) {
  const int tile_n = static_cast<int>(std::lround(spec_.tile_size / spec_.resolution));
  const int border_n = static_cast<int>(std::lround(spec_.border / spec_.resolution));
  const bool lanes = spec_.lane_tiles > 0;
  nx_ = (lanes ? spec_.lane_tiles : spec_.levels) * tile_n + 2 * border_n + 1;
  const int width = lanes ? spec_.lane_width : 1;
  ny_ = (lanes ? spec_.levels * width : 1) * num_types() * tile_n + 2 * border_n + 1;
  constexpr double kMaxSamples = 1e8;  // 400 MB of floats, far beyond any sensible terrain
  if (static_cast<double>(nx_) * ny_ > kMaxSamples)
    throw InputError("terrain of " + std::to_string(nx_) + " x " + std::to_string(ny_) +
                     " samples is too large: reduce terrain.levels, tile_size, border or types, or raise resolution");
  heights_.assign(static_cast<size_t>(nx_) * ny_, 0.0f);
  // Tile (k, w) of (level, col): at grid cell (level, col), or k along and w across lane
  // level * types + col; the middle row's first tile has the grid tile's seed.
  for (int level = 0; level < spec_.levels; ++level)
    for (int col = 0; col < num_types(); ++col)
      for (int k = 0; k < std::max(spec_.lane_tiles, 1); ++k)
        for (int w = 0; w < width; ++w) {
          const int across = w - width / 2;
          const unsigned long tile_seed = spec_.seed * 1000003ul + static_cast<unsigned long>(level * 1009 + col) +
                                          100003ul * static_cast<unsigned long>(k) +
                                          (across == 0 ? 0 : 7919ul * static_cast<unsigned long>(w + 1));
          const int gx = lanes ? k : level, gy = lanes ? (level * num_types() + col) * width + w : col;
          float* corner = heights_.data() + static_cast<size_t>(border_n + gy * tile_n) * nx_ + border_n + gx * tile_n;
          fill_tile(spec_.types[col], difficulty(level), is_pit(level, col, k + std::abs(across)), spec_, tile_seed,
                    tile_n, corner, nx_);
        }
}

bool Terrain::is_pit(int level, int column, int k) const {
  const TileType t = spec_.types[column];
  return (t == TileType::kSmoothSlope || t == TileType::kRoughSlope) && (level + column + k) % 2 == 1;
}

bool Terrain::is_flat() const {
  return std::all_of(spec_.types.begin(), spec_.types.end(), [](TileType t) { return t == TileType::kFlat; });
}

std::array<double, 2> Terrain::tile_center(int level, int column) const {
  if (spec_.lane_tiles > 0)
    return {0.5 * spec_.tile_size,
            ((level * num_types() + column) * spec_.lane_width + spec_.lane_width / 2 + 0.5) * spec_.tile_size};
  return {(level + 0.5) * spec_.tile_size, (column + 0.5) * spec_.tile_size};
}

std::array<int, 2> Terrain::tile_at(double x, double y) const {
  const double gx = std::floor(x / spec_.tile_size), gy = std::floor(y / spec_.tile_size);
  if (spec_.lane_tiles > 0) {
    if (gx < 0 || gx >= spec_.lane_tiles || gy < 0 || gy >= spec_.levels * num_types() * spec_.lane_width)
      return {-1, -1};
    const int lane = static_cast<int>(gy) / spec_.lane_width;
    return {lane / num_types(), lane % num_types()};
  }
  if (gx < 0 || gx >= spec_.levels || gy < 0 || gy >= num_types()) return {-1, -1};
  return {static_cast<int>(gx), static_cast<int>(gy)};
}

double Terrain::height(double x, double y) const {
  const auto o = origin();
  const double gx = std::clamp((x - o[0]) / spec_.resolution, 0.0, nx_ - 1.0);
  const double gy = std::clamp((y - o[1]) / spec_.resolution, 0.0, ny_ - 1.0);
  const int ix = std::min(static_cast<int>(gx), nx_ - 2);
  const int iy = std::min(static_cast<int>(gy), ny_ - 2);
  const double fx = gx - ix, fy = gy - iy;
  const float* r0 = heights_.data() + static_cast<size_t>(iy) * nx_ + ix;
  const float* r1 = r0 + nx_;
  return (1 - fy) * ((1 - fx) * r0[0] + fx * r0[1]) + fy * ((1 - fx) * r1[0] + fx * r1[1]);
}

void Terrain::sample_heights(double x, double y, double yaw, double base_z, float* out) const {
  const double c = std::cos(yaw), s = std::sin(yaw);
  const bool flat = spec_.height_map == TerrainSpec::HeightMap::kFlat;
  const double under = flat ? height(x, y) : 0;
  for (double px : spec_.points_x)
    for (double py : spec_.points_y)
      *out++ = static_cast<float>(base_z - (flat ? under : height(x + c * px - s * py, y + s * px + c * py)));
}

}  // namespace ftquad
