/// @file neighbour_search.hpp
/// Space-filling-curve ordering, cell list and full CSR Verlet list with a skin (STYLE.md).
///
/// rebuild(): (1) local particles are ordered by the Morton key of their cell (cell edge >= support
/// + skin) and every SORT field is permuted; (2) periodic images of particles within support + skin
/// of a periodic face are appended as ghosts (Kind and every HALO field copied, position shifted);
/// (3) a full CSR list is built for every local particle over locals and ghosts: each j != i with
/// r_ij < support + skin, rows padded with the dummy particle to a multiple of `lane`.
/// needs_rebuild() is true when the largest displacement since the last build exceeds skin/2.
/// Between rebuilds update_ghosts() moves ghosts with their sources and copies fields to them.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "core/aligned.hpp"
#include "core/pair_list.hpp"
#include "core/real.hpp"
#include "particles/particle_store.hpp"

namespace jetsph::neighbours {

struct Box {
  Vec3 lo, hi;                                  // [m]; on periodic axes particles live in [lo, hi)
  std::array<bool, 3> periodic{false, false, false};
};

struct Params {
  double support = 0;   // kernel support radius R_c [m]
  double skin = 0;      // Verlet skin [m]; list radius = support + skin
  Index lane = 1;       // pad rows to a multiple of this (SIMD lane width)
  bool sort = true;     // reorder particles along the curve at each rebuild
};

struct Timings {             // wall-clock seconds of the parts of the last rebuild()
  double sort = 0;           // wrap, grid, Morton ordering and permutation
  double ghosts = 0;         // periodic images
  double list = 0;           // cell list and both CSR passes
  double total = 0;
};

class CellGrid;

struct Stats {
  long long builds = 0;
  long long pairs = 0;        // listed pairs without padding, last build
  long long padded = 0;       // entries including padding, last build
  double mean_neighbours = 0; // pairs / local particles, last build
};

class NeighbourSearch {
 public:
  NeighbourSearch(const Params& params, const Box& box);

  /// Sort, ghosts, list. Drops and recreates the ghosts of `store`.
  void rebuild(particles::ParticleStore& store);
  /// Largest displacement of a local particle since the last build > skin/2 (or never built).
  bool needs_rebuild(const particles::ParticleStore& store) const;
  /// Periodic wrap of local positions on periodic axes (call after the drift, before a rebuild).
  void wrap_positions(particles::ParticleStore& store) const;
  /// Ghost positions = source position + image shift; fields with `flags` copied from the sources.
  void update_ghosts(particles::ParticleStore& store, unsigned flags) const;
  /// Copies one field from the sources to the ghosts (a pass that needs neighbours' new values).
  void refresh_ghosts(particles::ParticleStore& store, particles::Field field) const;

  PairListView list() const;
  const Stats& stats() const { return stats_; }
  const Timings& timings() const { return timings_; }
  /// Morton key of each local particle's cell at the last build, in the store's order
  /// (non-decreasing); empty when params().sort is off.
  const std::vector<std::uint64_t>& keys() const { return keys_; }
  /// For ghost g (index n_local + k), the shift from its source: r_g = r_src + shift [m].
  const std::vector<std::array<Real, 3>>& ghost_shift() const { return ghost_shift_; }
  const Params& params() const { return params_; }
  const Box& box() const { return box_; }
  /// For ghost g (index n_local + k), the local particle it images.
  const std::vector<Index>& ghost_source() const { return ghost_src_; }

  /// Morton (Z-order) key interleaving 21 bits of each cell coordinate.
  static std::uint64_t morton_key(std::uint32_t cx, std::uint32_t cy, std::uint32_t cz);

 private:
  double list_radius() const { return params_.support + params_.skin; }
  CellGrid make_grid(const particles::ParticleStore& store) const;
  void sort_locals(particles::ParticleStore& store, const CellGrid& grid);
  void make_ghosts(particles::ParticleStore& store);
  void build_list(particles::ParticleStore& store, const CellGrid& grid);

  Params params_;
  Box box_;
  Stats stats_;
  Timings timings_;
  std::vector<std::uint64_t> keys_;
  Index built_locals_ = 0;  // store shape at the last build: a different one needs a rebuild
  Index built_index_ = 0;   // store.size() + 1 at the last build (PairListView::n_index)
  Index built_ghosts_ = 0;
  std::vector<Index> ghost_src_;
  std::vector<std::array<Real, 3>> ghost_shift_;
  AlignedVector<Index> offsets_, neighbours_;
  bool built_ = false;
};

}  // namespace jetsph::neighbours
