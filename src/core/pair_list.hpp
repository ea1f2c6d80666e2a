/// @file pair_list.hpp
/// Read-only view of a full CSR neighbour list, the only neighbour structure kernels see, and the
/// encoder that writes one row of it.
/// Row i (a local particle) lists every j != i with r_ij < support + skin at the last build, then
/// padding entries that decode to the dummy particle (W = 0), in chunks of `lane` entries.
///
/// Encoding: 16-bit entries, one code path. Each chunk of `lane` entries has a 32-bit base; entry
/// k is the record *slot* base[k / lane] + delta[k]. Slots are particle indices with one pad slot
/// inserted after every 65 535 particles (slot_of): every window [b, b + 65 535] of slots then
/// holds a slot that decodes to the dummy, so padding is a delta in any chunk, and the SIMD loops
/// read every chunk the same way (a record address is rec + slot·stride, as it was rec + j·stride
/// with 32-bit indices; perf/README.md "16-bit list entries"). A row is cut into chunks in its
/// order; a row whose slots span at most 65 535 (nearly all: neighbours are close in the
/// space-filling-curve order) has one base for all its chunks, else a chunk whose slots would span
/// more than 65 535 is closed early and padded. Below 65 535 particles slot = index and no chunk is
/// ever cut early. 2.5 bytes per entry with lane 8 (double,
/// AVX-512), 2.25 with lane 16 (float), instead of 4.
#pragma once
#include <algorithm>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <vector>

#include "core/real.hpp"

namespace jetsph {

/// Slots per window; the last slot of each window is a pad slot.
inline constexpr Index slot_window = Index(1) << 16;
inline constexpr Index max_delta = slot_window - 1;

/// Record slot of particle index j (never a pad slot).
constexpr Index slot_of(Index j) { return j + j / (slot_window - 1); }
constexpr bool is_pad_slot(Index s) { return (s & (slot_window - 1)) == slot_window - 1; }

struct PairListView {
  Index n_rows = 0;                 // rows = local particles
  const Index* offsets = nullptr;   // n_rows + 1 entries; row i is entries [offsets[i], offsets[i+1])
  const Index* base = nullptr;      // per chunk of `lane` entries: the slot its deltas start from
  const std::uint16_t* delta = nullptr;  // per entry
  Index lane = 1;                   // every row length is a multiple of this (a power of two)
  int lane_shift = 0;               // log2(lane)
  /// Every entry decodes to an index < n_index (locals, ghosts and the dummy, which is n_index − 1):
  /// the length of the particle arrays a kernel may read.
  Index n_index = 0;

  /// Record slot of entry k.
  Index slot(Index k) const { return base[k >> lane_shift] + Index(delta[k]); }
  /// Particle index of entry k (padding: the dummy, n_index − 1).
  Index neighbour(Index k) const {
    const Index s = slot(k);
    return is_pad_slot(s) ? n_index - 1 : s - s / slot_window;
  }
  /// Records a SIMD stage packs: slots 0 … slot_of(dummy), pad slots included.
  Index slot_count() const { return slot_of(n_index - 1) + 1; }
};

/// log2 of a lane count; throws unless it is a power of two >= 1.
inline int lane_shift_of(Index lane) {
  int s = 0;
  while ((Index(1) << s) < lane) ++s;
  if (lane < 1 || (Index(1) << s) != lane) throw std::invalid_argument("pair list: lane must be a power of two");
  return s;
}

/// Appends row `js` (particle indices, in row order) as chunks of `lane` entries to `base` (one per
/// chunk) and `delta` (lane per chunk); `dummy` is the dummy particle's index. Returns the entries
/// appended (a multiple of lane). `ascending`: the caller knows js is sorted (saves a min/max scan).
inline Index encode_row(std::span<const Index> js, Index lane, Index dummy, std::vector<Index>& base,
                        std::vector<std::uint16_t>& delta, bool ascending = false) {
  const std::size_t n = js.size(), L = std::size_t(lane);
  if (n == 0) return 0;
  const Index* j = js.data();
  const Index dummy_slot = slot_of(dummy);
  auto pad_for = [&](Index lo) { return dummy_slot - lo <= max_delta ? dummy_slot : (lo | max_delta); };
  Index jmin = j[0], jmax = j[n - 1];
  if (!ascending)
    for (std::size_t q = 0; q < n; ++q) jmin = j[q] < jmin ? j[q] : jmin, jmax = j[q] > jmax ? j[q] : jmax;
  const Index lo = slot_of(jmin);
  if (slot_of(jmax) - lo <= max_delta) {  // the usual row: every chunk takes the row's lowest slot as base
    const std::size_t padded = (n + L - 1) / L * L, d0 = delta.size();
    base.resize(base.size() + padded / L, lo);
    delta.resize(d0 + padded);
    std::uint16_t* d = delta.data() + d0;
    // slot_of(j) − lo without a division: the row's indices cross at most one window boundary
    // (a pad slot), the first multiple of 65 535 above jmin.
    const Index cross = (jmin / (slot_window - 1) + 1) * (slot_window - 1);
    for (std::size_t q = 0; q < n; ++q) d[q] = std::uint16_t(j[q] - jmin + Index(j[q] >= cross));
    const auto p = std::uint16_t(pad_for(lo) - lo);
    for (std::size_t q = n; q < padded; ++q) d[q] = p;
    return Index(padded);
  }
  // Slots farther apart than one delta reaches: the longest runs (at most `lane` entries) whose
  // slots span <= max_delta, each a chunk based at its lowest slot.
  Index entries = 0;
  std::size_t q = 0;
  if (ascending) {  // a run's lowest slot is its first: compare indices, no division per entry
    while (q < n) {
      const Index lo_q = slot_of(j[q]);
      const Index top = is_pad_slot(lo_q + max_delta) ? lo_q + max_delta - 1 : lo_q + max_delta;
      const Index j_top = top - top / slot_window;  // the largest index whose slot is <= lo_q + max_delta
      const Index cross = (j[q] / (slot_window - 1) + 1) * (slot_window - 1);
      std::size_t e = q + 1;
      const std::size_t e_max = n < q + L ? n : q + L;
      while (e < e_max && j[e] <= j_top) ++e;
      base.push_back(lo_q);
      for (std::size_t k = q; k < e; ++k) delta.push_back(std::uint16_t(j[k] - j[q] + Index(j[k] >= cross)));
      const auto p = std::uint16_t(pad_for(lo_q) - lo_q);
      for (std::size_t k = e - q; k < L; ++k) delta.push_back(p);
      entries += lane;
      q = e;
    }
    return entries;
  }
  while (q < n) {
    Index clo = slot_of(j[q]), chi = clo;
    std::size_t e = q + 1;
    for (; e < n && e - q < L; ++e) {
      const Index sl = slot_of(j[e]);
      const Index nlo = sl < clo ? sl : clo, nhi = sl > chi ? sl : chi;
      if (nhi - nlo > max_delta) break;
      clo = nlo, chi = nhi;
    }
    base.push_back(clo);
    for (std::size_t k = q; k < e; ++k) delta.push_back(std::uint16_t(slot_of(j[k]) - clo));
    const auto p = std::uint16_t(pad_for(clo) - clo);
    for (std::size_t k = e - q; k < L; ++k) delta.push_back(p);
    entries += lane;
    q = e;
  }
  return entries;
}

/// An owning list built row by row (tests, fixtures); the neighbour search encodes its own rows
/// in parallel with the same encode_row.
struct PairListBuffer {
  std::vector<Index> offsets{0}, base;
  std::vector<std::uint16_t> delta;
  Index lane = 1, n_index = 0;
  void add_row(std::span<const Index> js) {
    const bool ascending = std::is_sorted(js.begin(), js.end());
    offsets.push_back(offsets.back() + encode_row(js, lane, n_index - 1, base, delta, ascending));
  }
  PairListView view() const {
    return {Index(offsets.size()) - 1, offsets.data(), base.data(), delta.data(), lane, lane_shift_of(lane), n_index};
  }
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
