/// @file cell_grid.hpp
/// Uniform cell grid of the neighbour search and a stable bucketing of particles into its cells.
///
/// Every cell edge is at least the list radius r_l, so two particles closer than r_l lie in the
/// same or in adjacent cells (27-cell stencil). On a periodic axis the box holds n = floor(L / r_l)
/// cells of edge L / n exactly (r_l taken 1e-12 larger, so an exact fit gets one cell fewer), plus
/// one layer of cells on each side for the periodic images (ghosts lie within r_l of the box). On a non-periodic axis the grid spans the bounding box of the particles.
/// The Morton key of a cell (morton.hpp) is the sort key of the particles in it.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "core/real.hpp"

namespace jetsph::neighbours {

struct Box;

using CellCoord = std::array<std::int32_t, 3>;

class CellGrid {
 public:
  CellGrid() = default;
  /// Grid for list radius `r_list` [m] over `box`; `lo`/`hi` is the bounding box of the particles
  /// (used on non-periodic axes). At most about `max_cells` cells: a grid that would be finer is
  /// made coarser (cells larger than r_list are always correct, only slower).
  CellGrid(const Box& box, double r_list, const Vec3& lo, const Vec3& hi, std::size_t max_cells);

  /// Cell of a point; points outside the grid are clamped into its outer cells.
  CellCoord cell(double x, double y, double z) const;
  std::size_t linear(const CellCoord& c) const {
    return (static_cast<std::size_t>(c[2]) * n_[1] + c[1]) * n_[0] + c[0];
  }
  CellCoord coord(std::size_t linear_id) const;
  std::uint64_t key(const CellCoord& c) const;
  /// Extent of cell c [m]; the outer cells extend to infinity, as cell() clamps points into them.
  void bounds(const CellCoord& c, double lo[3], double hi[3]) const;
  std::size_t count() const {
    return static_cast<std::size_t>(n_[0]) * n_[1] * n_[2];
  }
  const CellCoord& cells_per_axis() const { return n_; }
  const std::array<double, 3>& edge() const { return edge_; }

 private:
  std::array<double, 3> origin_{0, 0, 0};  // lower corner of cell (0, 0, 0) [m]
  std::array<double, 3> edge_{1, 1, 1};    // [m]
  CellCoord n_{1, 1, 1};
};

/// Particles grouped by cell: the particles of cell c are items[start[c] .. start[c + 1]), in
/// ascending particle index (the bucketing is stable).
struct CellBuckets {
  std::vector<Index> start;
  std::vector<Index> items;
};
/// Counting sort of the particles 0 .. cell_of.size()-1 by their linear cell id.
CellBuckets bucket_by_cell(std::span<const std::size_t> cell_of, std::size_t n_cells);
/// The same into `out`, reusing its arrays.
void bucket_by_cell(std::span<const std::size_t> cell_of, std::size_t n_cells, CellBuckets& out);

}  // namespace jetsph::neighbours
