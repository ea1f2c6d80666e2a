/// @file pair_list.hpp
/// Read-only view of a full CSR neighbour list, the only neighbour structure kernels see.
/// Row i (a local particle) lists every j != i with r_ij < support + skin at the last build, then
/// padding entries pointing at the dummy particle (W = 0) up to a multiple of `lane`.
#pragma once
#include "core/real.hpp"

namespace jetsph {

struct PairListView {
  Index n_rows = 0;                 // rows = local particles
  const Index* offsets = nullptr;   // n_rows + 1 entries; row i is [offsets[i], offsets[i+1])
  const Index* neighbours = nullptr;
  Index lane = 1;                   // every row length is a multiple of this
  /// Every listed index is < n_index (locals, ghosts and the dummy): the length of the particle
  /// arrays a kernel may read. 0 = unknown (a SIMD stage then scans the list for the largest index).
  Index n_index = 0;
};

/// OpenMP chunk of the row loops. The references deal rows out round-robin (schedule(static,
/// row_chunk)), so that threads get equal shares of fluid and wall rows, whose costs differ by
/// stage (with plain static halves of a Morton-ordered dam break one thread held ~80 % of the
/// fluid rows; perf/README.md "OpenMP"). The SIMD stages and the list passes take chunks on demand
/// (schedule(dynamic, row_chunk)): on a shared node a thread whose core is also running something
/// else otherwise holds the others at the barrier (perf/README.md, session 5). Rows are
/// independent: the schedule does not change any result (bitwise-equal restarts).
inline constexpr int row_chunk = 256;

}  // namespace jetsph
