/// @file cell_grid.cpp
/// Cell grid geometry and the counting sort of particles into cells (cell_grid.hpp).
#include "neighbours/cell_grid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "neighbours/morton.hpp"
#include "neighbours/neighbour_search.hpp"

namespace jetsph::neighbours {

namespace {

// Cells are made at least r_l * (1 + margin) wide so that rounding in (x - origin) / edge can never
// put two particles closer than r_l two cells apart.
constexpr double edge_margin = 1e-12;

// Room for the ghost layers inside the 21-bit Morton coordinates.
constexpr std::int32_t max_cells_per_axis = static_cast<std::int32_t>(morton_max_coordinate) - 1;

}  // namespace

CellGrid::CellGrid(const Box& box, double r_list, const Vec3& lo, const Vec3& hi,
                   std::size_t max_cells) {
  const double min_edge = r_list * (1 + edge_margin);
  std::array<double, 3> span{};     // length the inner cells cover [m]
  std::array<std::int32_t, 3> inner{};  // cells without the ghost layers
  for (int a = 0; a < 3; ++a) {
    span[a] = box.periodic[a] ? box.hi[a] - box.lo[a] : std::max(hi[a] - lo[a], 0.0);
    const double fit = std::floor(span[a] / min_edge);
    inner[a] = static_cast<std::int32_t>(std::clamp(fit, 1.0, double(max_cells_per_axis)));
  }
  auto total = [&] {
    std::size_t t = 1;
    for (int a = 0; a < 3; ++a) t *= static_cast<std::size_t>(inner[a]) + (box.periodic[a] ? 2 : 0);
    return t;
  };
  // Sparse particle sets in a large bounding box: coarsen the finest axis until the grid fits.
  while (total() > max_cells) {
    const int a = static_cast<int>(std::max_element(inner.begin(), inner.end()) - inner.begin());
    if (inner[a] == 1) break;
    inner[a] = std::max(inner[a] / 2, 1);
  }
  for (int a = 0; a < 3; ++a) {
    if (box.periodic[a]) {
      edge_[a] = span[a] / inner[a];  // fits the box exactly
      origin_[a] = box.lo[a] - edge_[a];
      n_[a] = inner[a] + 2;
    } else {
      edge_[a] = std::max(span[a] / inner[a], min_edge);
      origin_[a] = lo[a];
      n_[a] = inner[a];
    }
  }
}

CellCoord CellGrid::cell(double x, double y, double z) const {
  const double p[3] = {x, y, z};
  CellCoord c{};
  for (int a = 0; a < 3; ++a) {
    double t = std::floor((p[a] - origin_[a]) / edge_[a]);
    if (!(t >= 0)) t = 0;  // also catches NaN
    c[a] = static_cast<std::int32_t>(std::min(t, double(n_[a] - 1)));
  }
  return c;
}

void CellGrid::bounds(const CellCoord& c, double lo[3], double hi[3]) const {
  constexpr double inf = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    lo[a] = c[a] == 0 ? -inf : origin_[a] + c[a] * edge_[a];
    hi[a] = c[a] == n_[a] - 1 ? inf : origin_[a] + (c[a] + 1) * edge_[a];
  }
}

CellCoord CellGrid::coord(std::size_t linear_id) const {
  const std::size_t nx = n_[0], ny = n_[1];
  return {static_cast<std::int32_t>(linear_id % nx), static_cast<std::int32_t>(linear_id / nx % ny),
          static_cast<std::int32_t>(linear_id / (nx * ny))};
}

std::uint64_t CellGrid::key(const CellCoord& c) const {
  return morton_interleave(static_cast<std::uint32_t>(c[0]), static_cast<std::uint32_t>(c[1]),
                           static_cast<std::uint32_t>(c[2]));
}

CellBuckets bucket_by_cell(std::span<const std::size_t> cell_of, std::size_t n_cells) {
  CellBuckets b;
  bucket_by_cell(cell_of, n_cells, b);
  return b;
}

void bucket_by_cell(std::span<const std::size_t> cell_of, std::size_t n_cells, CellBuckets& b) {
  b.start.assign(n_cells + 1, 0);
  for (const std::size_t c : cell_of) ++b.start[c + 1];
  for (std::size_t c = 0; c < n_cells; ++c) b.start[c + 1] += b.start[c];
  b.items.resize(cell_of.size());
  std::vector<Index> next(b.start.begin(), b.start.end() - 1);
  for (std::size_t i = 0; i < cell_of.size(); ++i)
    b.items[next[cell_of[i]]++] = static_cast<Index>(i);
}

}  // namespace jetsph::neighbours
