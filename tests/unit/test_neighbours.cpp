/// @file test_neighbours.cpp
/// Neighbour search (neighbour_search.hpp) against an O(N^2) brute force with minimum-image
/// distances on periodic axes: the neighbours of every particle, by id and image shift, must be the
/// same set. Also the Morton sort (every field follows its particle), lane padding, periodic
/// ghosts, the skin criterion through periodic wraps, and ghost refreshes.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <random>
#include <stdexcept>
#include <tuple>
#include <vector>

#include "neighbours/neighbour_search.hpp"
#include "tests/test_precision.hpp"

using namespace jetsph;
using namespace jetsph::neighbours;
using namespace jetsph::particles;

namespace {

using Point = std::array<double, 3>;
/// A neighbour as the brute force sees it: its id and the periodic image it is seen through.
using Neighbour = std::tuple<std::int64_t, int, int, int>;

ParticleStore all_fields_store() {
  return ParticleStore([](std::string_view) { return true; });
}

/// A value for every (id, field, component) that survives the trip through Real exactly.
double tag(std::int64_t id, int field, int comp) { return double(id * 1000 + field * 10 + comp); }

/// Positions from `points` (id = index) and every other field a known function of the id.
void fill(ParticleStore& st, const std::vector<Point>& points) {
  st.append_local(static_cast<Index>(points.size()));
  for (Index i = 0; i < st.n_local(); ++i) {
    const std::int64_t id = st.id()[i];
    for (int f = 0; f < field_count; ++f) {
      const Field field = Field(f);
      if (!st.has(field) || field == Field::id) continue;
      const FieldType t = field_table[f].type;
      if (t == FieldType::I) st.i32(field)[i] = static_cast<std::int32_t>(tag(id, f, 0));
      else if (t == FieldType::L) st.i64(field)[i] = static_cast<std::int64_t>(tag(id, f, 0));
      else
        for (int c = 0; c < components(t); ++c) st.real(field, c)[i] = Real(tag(id, f, c));
    }
    for (int a = 0; a < 3; ++a) st.real(Field::r, a)[i] = Real(points[id][a]);
  }
}

/// Every SORT field of local i is what fill() gave the particle with its id (fields without SORT
/// are per-pass scratch, undefined after a sort).
void expect_fields_follow_ids(ParticleStore& st, const std::vector<Point>& points, Index i) {
  const std::int64_t id = st.id()[i];
  for (int f = 0; f < field_count; ++f) {
    const Field field = Field(f);
    const bool own = field == Field::r || field == Field::r_build || field == Field::id;
    if (!st.has(field) || own || !(field_table[f].flags & SORT)) continue;
    const FieldType t = field_table[f].type;
    if (t == FieldType::I) ASSERT_EQ(st.i32(field)[i], tag(id, f, 0)) << field_table[f].name;
    else if (t == FieldType::L) ASSERT_EQ(st.i64(field)[i], tag(id, f, 0)) << field_table[f].name;
    else
      for (int c = 0; c < components(t); ++c)
        ASSERT_EQ(st.real(field, c)[i], Real(tag(id, f, c))) << field_table[f].name;
  }
  for (int a = 0; a < 3; ++a) ASSERT_EQ(st.real(Field::r, a)[i], Real(points[id][a]));
}

/// Every HALO field of ghost g equals that of its source.
void expect_ghost_copies_source(ParticleStore& st, Index g, Index src) {
  for (int f = 0; f < field_count; ++f) {
    const Field field = Field(f);
    if (!st.has(field) || field == Field::r || !(field_table[f].flags & HALO)) continue;
    const FieldType t = field_table[f].type;
    if (t == FieldType::I) ASSERT_EQ(st.i32(field)[g], st.i32(field)[src]) << field_table[f].name;
    else if (t == FieldType::L) ASSERT_EQ(st.i64(field)[g], st.i64(field)[src]) << field_table[f].name;
    else
      for (int c = 0; c < components(t); ++c)
        ASSERT_EQ(st.real(field, c)[g], st.real(field, c)[src]) << field_table[f].name;
  }
}

/// O(N^2) neighbours of every point by id, minimum image on periodic axes. The points are taken as
/// the store holds them (rounded to Real): in float, a pair within rounding of r_list is classified
/// by its stored positions, as the search sees them.
std::vector<std::vector<Neighbour>> brute_force(const std::vector<Point>& points, const Box& box,
                                                double r_list) {
  std::vector<std::vector<Neighbour>> rows(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    for (std::size_t j = 0; j < points.size(); ++j) {
      if (i == j) continue;
      double d2 = 0;
      std::array<int, 3> image{0, 0, 0};
      for (int a = 0; a < 3; ++a) {
        double d = test::stored(points[i][a]) - test::stored(points[j][a]);
        if (box.periodic[a]) {
          const double length = box.hi[a] - box.lo[a];
          image[a] = static_cast<int>(std::lround(d / length));
          d -= image[a] * length;
        }
        d2 += d * d;
      }
      if (d2 < r_list * r_list)
        rows[i].emplace_back(static_cast<std::int64_t>(j), image[0], image[1], image[2]);
    }
    std::sort(rows[i].begin(), rows[i].end());
  }
  return rows;
}

/// Checks the list of `ns` on `st` (built from `points`) against the brute force, and the padding.
void expect_list_matches(ParticleStore& st, const NeighbourSearch& ns,
                         const std::vector<Point>& points) {
  const Box& box = ns.box();
  const auto expect = brute_force(points, box, ns.params().support + ns.params().skin);
  const PairListView list = ns.list();
  ASSERT_EQ(list.n_rows, st.n_local());
  ASSERT_EQ(list.n_rows, static_cast<Index>(points.size()));
  ASSERT_EQ(list.lane, ns.params().lane);
  ASSERT_EQ(list.offsets[0], 0);
  long long pairs = 0;
  for (Index i = 0; i < list.n_rows; ++i) {
    const Index begin = list.offsets[i], end = list.offsets[i + 1];
    ASSERT_EQ((end - begin) % list.lane, 0) << "row " << i;
    std::vector<Neighbour> got;
    Index k = begin;
    for (; k < end && list.neighbour(i, k) != st.dummy(); ++k) {
      const Index j = list.neighbour(i, k);
      ASSERT_GE(j, 0);
      ASSERT_LT(j, st.size());
      ASSERT_NE(j, i);
      if (k > begin) {
        ASSERT_LT(list.neighbour(i, k - 1), j) << "row " << i << " not ascending";
      }
      std::array<int, 3> image{0, 0, 0};
      if (j >= st.n_local()) {
        const auto& shift = ns.ghost_shift()[j - st.n_local()];
        for (int a = 0; a < 3; ++a)
          if (box.periodic[a])
            image[a] = static_cast<int>(std::lround(shift[a] / (box.hi[a] - box.lo[a])));
      }
      got.emplace_back(st.id()[j], image[0], image[1], image[2]);
    }
    const Index real_end = k;
    for (; k < end; ++k) ASSERT_EQ(list.neighbour(i, k), st.dummy()) << "padding of row " << i;
    ASSERT_LT(end - real_end, list.lane) << "more padding than needed in row " << i;
    pairs += real_end - begin;
    std::sort(got.begin(), got.end());
    ASSERT_EQ(got, expect[st.id()[i]]) << "row " << i << " (id " << st.id()[i] << ")";
  }
  EXPECT_EQ(ns.stats().pairs, pairs);
  EXPECT_EQ(ns.stats().padded, list.offsets[list.n_rows]);
  if (list.n_rows > 0) {
    EXPECT_DOUBLE_EQ(ns.stats().mean_neighbours, double(pairs) / list.n_rows);
  }
}

/// Builds a store from `points`, rebuilds and checks list, fields, ghosts and keys.
void check_case(const std::vector<Point>& points, const Params& params, const Box& box) {
  ParticleStore st = all_fields_store();
  fill(st, points);
  NeighbourSearch ns(params, box);
  EXPECT_TRUE(ns.needs_rebuild(st));
  ns.rebuild(st);
  EXPECT_FALSE(ns.needs_rebuild(st));
  EXPECT_EQ(ns.stats().builds, 1);
  expect_list_matches(st, ns, points);
  for (Index i = 0; i < st.n_local(); ++i) {
    expect_fields_follow_ids(st, points, i);
    for (int a = 0; a < 3; ++a) ASSERT_EQ(st.real(Field::r_build, a)[i], st.real(Field::r, a)[i]);
  }
  ASSERT_EQ(ns.ghost_source().size(), static_cast<std::size_t>(st.n_ghost()));
  for (Index k = 0; k < st.n_ghost(); ++k) {
    const Index g = st.n_local() + k, src = ns.ghost_source()[k];
    ASSERT_LT(src, st.n_local());
    expect_ghost_copies_source(st, g, src);
    for (int a = 0; a < 3; ++a)
      ASSERT_EQ(st.real(Field::r, a)[g], st.real(Field::r, a)[src] + ns.ghost_shift()[k][a]);
  }
  if (params.sort) {
    ASSERT_EQ(ns.keys().size(), static_cast<std::size_t>(st.n_local()));
    EXPECT_TRUE(std::is_sorted(ns.keys().begin(), ns.keys().end()));
  } else {
    for (Index i = 0; i < st.n_local(); ++i) ASSERT_EQ(st.id()[i], i);  // order kept
  }
}

std::vector<Point> uniform(std::size_t n, const Point& lo, const Point& hi, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::vector<Point> p(n);
  for (auto& q : p)
    for (int a = 0; a < 3; ++a) q[a] = std::uniform_real_distribution<double>(lo[a], hi[a])(rng);
  return p;
}

std::vector<Point> lattice(int n, double dx, double jitter, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-jitter, jitter);
  std::vector<Point> p;
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) p.push_back({(i + 0.5) * dx + u(rng), (j + 0.5) * dx + u(rng),
                                                (k + 0.5) * dx + u(rng)});
  return p;
}

Box open_box() { return Box{{0, 0, 0}, {1, 1, 1}, {false, false, false}}; }
Box periodic_box(double length, std::array<bool, 3> periodic) {
  return Box{{0, 0, 0}, {length, length, length}, periodic};
}
Params params_for(double support, double skin, Index lane = 1, bool sort = true) {
  Params p;
  p.support = support;
  p.skin = skin;
  p.lane = lane;
  p.sort = sort;
  p.keep_keys = true;  // expect_list_matches checks the order
  return p;
}

}  // namespace

// core/pair_list.hpp: rows of indices far apart, in any order, decode to themselves followed
// (per chunk) by padding that decodes to the dummy; every chunk is one base and 16-bit deltas.
TEST(PairListEncoding, RoundTripAcrossSlotWindows) {
  std::mt19937 rng(11);
  const Index dummy = 300000;
  EXPECT_EQ(slot_of(65534), 65534);
  EXPECT_EQ(slot_of(65535), 65536);  // slot 65 535 is the first window's pad slot
  EXPECT_TRUE(is_pad_slot(65535));
  for (Index lane : {1, 8, 16}) {
    PairListBuffer l;
    l.lane = lane;
    l.n_index = dummy + 1;
    std::vector<std::vector<Index>> rows;
    for (int r = 0; r < 200; ++r) {
      std::vector<Index> row;
      const int len = int(rng() % 40);
      const Index centre = Index(rng() % Index(dummy));
      for (int q = 0; q < len; ++q) {  // mostly near the centre, some anywhere
        const Index j = rng() % 4 == 0 ? Index(rng() % Index(dummy))
                                       : std::clamp(centre + Index(rng() % 2001) - 1000, Index(0), dummy - 1);
        row.push_back(j);
      }
      if (r % 2 == 0) std::sort(row.begin(), row.end());
      l.add_row(row);
      rows.push_back(row);
    }
    const PairListView v = l.view();
    ASSERT_EQ(v.n_rows, 200);
    for (Index i = 0; i < v.n_rows; ++i) {
      ASSERT_EQ((v.offsets[i + 1] - v.offsets[i]) % lane, 0);
      std::vector<Index> got;
      for (Index k = v.offsets[i]; k < v.offsets[i + 1]; ++k) {
        const Index j = v.neighbour(i, k);
        ASSERT_LT(v.slot(i, k), v.slot_count());
        if (j != dummy) got.push_back(j);
        else EXPECT_TRUE(is_pad_slot(v.slot(i, k)) || v.slot(i, k) == slot_of(dummy));
      }
      ASSERT_EQ(got, rows[std::size_t(i)]) << "lane " << lane << " row " << i;
      if (lane > 1 && i % 2 == 0 && !rows[std::size_t(i)].empty() &&
          slot_of(rows[std::size_t(i)].back()) - slot_of(rows[std::size_t(i)].front()) <= max_delta) {
        const Index len = Index(rows[std::size_t(i)].size());
        EXPECT_EQ(v.offsets[i + 1] - v.offsets[i], (len + lane - 1) / lane * lane) << "a sorted row within reach is cut";
      }
    }
  }
  EXPECT_THROW(lane_shift_of(6), std::invalid_argument);
}

TEST(NeighbourMorton, KnownKeys) {
  EXPECT_EQ(NeighbourSearch::morton_key(0, 0, 0), 0u);
  EXPECT_EQ(NeighbourSearch::morton_key(1, 0, 0), 1u);
  EXPECT_EQ(NeighbourSearch::morton_key(0, 1, 0), 2u);
  EXPECT_EQ(NeighbourSearch::morton_key(0, 0, 1), 4u);
  EXPECT_EQ(NeighbourSearch::morton_key(1, 1, 1), 7u);
  EXPECT_EQ(NeighbourSearch::morton_key(2, 0, 0), 8u);
  EXPECT_EQ(NeighbourSearch::morton_key(3, 5, 6), 0b110'101'011u);  // zyx of bit 2, bit 1, bit 0
  const std::uint32_t max = (1u << 21) - 1;
  EXPECT_EQ(NeighbourSearch::morton_key(max, max, max), (std::uint64_t(1) << 63) - 1);
  EXPECT_EQ(NeighbourSearch::morton_key(max, 0, 0), 0x1249249249249249ull);
  EXPECT_EQ(NeighbourSearch::morton_key(0, 0, max), 0x1249249249249249ull << 2);
  // Bit by bit against the definition.
  std::mt19937 rng(7);  // 32-bit engine: results fit std::uint32_t
  for (int t = 0; t < 1000; ++t) {
    const std::uint32_t c[3] = {std::uint32_t(rng() & max), std::uint32_t(rng() & max),
                               std::uint32_t(rng() & max)};
    std::uint64_t k = 0;
    for (int b = 0; b < 21; ++b)
      for (int a = 0; a < 3; ++a) k |= std::uint64_t((c[a] >> b) & 1u) << (3 * b + a);
    ASSERT_EQ(NeighbourSearch::morton_key(c[0], c[1], c[2]), k);
  }
}

TEST(NeighbourSearch, UniformRandom) {
  check_case(uniform(3000, {0, 0, 0}, {1, 1, 1}, 1), params_for(0.13, 0.017), open_box());
}

// One walk per build: the list is sized from the previous build's mean row length (+ 10 %); the
// first build, and one whose rows grew beyond the slack, are walked a second time.
TEST(NeighbourSearch, ListSizedFromThePreviousBuild) {
  NeighbourSearch ns(params_for(0.13, 0.017, 8), open_box());
  std::vector<Point> points = uniform(3000, {0, 0, 0}, {1, 1, 1}, 11);
  auto build = [&]() {  // a fresh store of `points` each time; the search keeps its list
    ParticleStore st = all_fields_store();
    fill(st, points);
    ns.rebuild(st);
    expect_list_matches(st, ns, points);
  };
  build();
  EXPECT_EQ(ns.stats().second_walks, 1);  // nothing to size the first list from
  build();                                 // the same particles: fits
  EXPECT_EQ(ns.stats().second_walks, 1);
  for (auto& q : points)  // compressed by 0.7 per axis: rows ~2.9x longer, beyond the slack
    for (double& c : q) c = 0.15 + 0.7 * c;
  build();
  EXPECT_EQ(ns.stats().second_walks, 2);
  for (auto& q : points)  // expanded back: the shorter rows fit the larger list
    for (double& c : q) c = (c - 0.15) / 0.7;
  build();
  EXPECT_EQ(ns.stats().second_walks, 2);
  EXPECT_EQ(ns.stats().builds, 4);
}

TEST(NeighbourSearch, PerturbedLattice) {
  const double dx = 1.0 / 14;
  check_case(lattice(14, dx, 0.2 * dx, 2), params_for(2 * dx, 0.2 * dx), open_box());
}

TEST(NeighbourSearch, Clustered) {
  std::mt19937_64 rng(3);
  std::vector<Point> p = uniform(600, {-1, -1, -1}, {2, 2, 2}, 4);
  const Point centres[3] = {{0.2, 0.3, 0.4}, {0.7, 0.6, 0.5}, {0.5, 0.1, 0.9}};
  for (const Point& c : centres) {
    std::normal_distribution<double> g(0, 0.05);
    for (int k = 0; k < 800; ++k) p.push_back({c[0] + g(rng), c[1] + g(rng), c[2] + g(rng)});
  }
  check_case(p, params_for(0.04, 0.005), open_box());
}

TEST(NeighbourSearch, PairsJustInsideAndOutsideTheListRadius) {
  const double r_l = 0.1;
  // The pairs sit at r_l (1 ± offset). Coordinates up to 7.5 r_l are stored with an error of
  // real_eps/2 · 0.75, so in float a pair distance is only known to ~8 real_eps · r_l (1e-6
  // relative): an offset of 1e-9 would be rounded away and the lattice would not have pairs
  // "just inside" and "just outside". Float uses 100 real_eps (1.2e-5), well clear of rounding.
  const double offset = test::widen(1e-9, 100 * test::real_eps);
  for (const double rel : {-offset, offset}) {
    // Lattice spacing a, a sqrt 2 and 2a all hit r_l * (1 + rel) on three lattices.
    for (const double a : {r_l, r_l / std::sqrt(2.0), r_l / 2}) {
      const auto p = lattice(8, a * (1 + rel), 0, 0);
      SCOPED_TRACE(testing::Message() << "spacing " << a << " rel " << rel);
      check_case(p, params_for(0.09, 0.01), open_box());
    }
  }
}

TEST(NeighbourSearch, PeriodicOneAxis) {
  check_case(uniform(2000, {0, 0, 0}, {1, 1, 1}, 5), params_for(0.13, 0.017),
             periodic_box(1, {false, true, false}));
}

TEST(NeighbourSearch, PeriodicAllAxes) {
  check_case(uniform(3000, {0, 0, 0}, {1, 1, 1}, 6), params_for(0.13, 0.017),
             periodic_box(1, {true, true, true}));
  const double dx = 1.0 / 12;
  check_case(lattice(12, dx, 0.2 * dx, 7), params_for(2 * dx, 0.2 * dx),
             periodic_box(1, {true, true, true}));
}

TEST(NeighbourSearch, TinyPeriodicBoxOfTwiceTheListRadius) {
  const double r_l = 0.5;
  check_case(uniform(300, {0, 0, 0}, {1, 1, 1}, 8), params_for(0.45, 0.05),
             periodic_box(2 * r_l, {true, true, true}));
  const Box too_small = periodic_box(2 * r_l * (1 - 1e-9), {false, true, false});
  EXPECT_THROW(NeighbourSearch(params_for(0.45, 0.05), too_small), std::invalid_argument);
}

TEST(NeighbourSearch, GhostsOfFacesEdgesAndCorners) {
  const Box box = periodic_box(1, {true, true, true});
  // One particle near a face, one near an edge, one near a corner: 1 + 3 + 7 images.
  const std::vector<Point> p{{0.05, 0.5, 0.5}, {0.5, 0.95, 0.02}, {0.01, 0.99, 0.03}};
  ParticleStore st;
  fill(st, p);
  NeighbourSearch ns(params_for(0.09, 0.01), box);
  ns.rebuild(st);
  EXPECT_EQ(st.n_ghost(), 1 + 3 + 7);
  std::vector<int> per_id(3, 0);
  for (Index k = 0; k < st.n_ghost(); ++k) ++per_id[st.id()[st.n_local() + k]];
  EXPECT_EQ(per_id, (std::vector<int>{1, 3, 7}));
  expect_list_matches(st, ns, p);
}

TEST(NeighbourSearch, LanePadding) {
  const auto p = uniform(1500, {0, 0, 0}, {1, 1, 1}, 9);
  for (const Index lane : {1, 4, 8}) {
    SCOPED_TRACE(testing::Message() << "lane " << lane);
    check_case(p, params_for(0.13, 0.017, lane), open_box());
    check_case(p, params_for(0.13, 0.017, lane), periodic_box(1, {true, false, true}));
  }
}

TEST(NeighbourSearch, UnsortedKeepsOrderAndFindsTheSameNeighbours) {
  check_case(uniform(2000, {0, 0, 0}, {1, 1, 1}, 10), params_for(0.13, 0.017, 4, false),
             periodic_box(1, {true, true, true}));
}

// no_wall_wall_pairs: a wall row is the full row without its wall j (periodic images included);
// fluid and buffer rows are the full rows. Kinds by id, so both stores sort alike.
TEST(NeighbourSearch, WallRowsWithoutWallNeighbours) {
  const auto points = uniform(2500, {0, 0, 0}, {1, 1, 1}, 12);
  const Box box = periodic_box(1, {true, false, true});
  auto build = [&](ParticleStore& st, NeighbourSearch& ns) {
    fill(st, points);
    for (Index i = 0; i < st.n_local(); ++i) st.kind()[i] = static_cast<std::int32_t>(st.id()[i] % 3);
    ns.rebuild(st);
  };
  Params full = params_for(0.13, 0.017, 8), cut = full;
  cut.no_wall_wall_pairs = true;
  ParticleStore st_full = all_fields_store(), st_cut = all_fields_store();
  NeighbourSearch ns_full(full, box), ns_cut(cut, box);
  build(st_full, ns_full);
  build(st_cut, ns_cut);
  ASSERT_EQ(st_full.n_local(), st_cut.n_local());
  ASSERT_EQ(st_full.n_ghost(), st_cut.n_ghost());
  const PairListView a = ns_full.list(), b = ns_cut.list();
  const auto wall = static_cast<std::int32_t>(Kind::wall);
  long long dropped = 0;
  for (Index i = 0; i < a.n_rows; ++i) {
    ASSERT_EQ(st_full.id()[i], st_cut.id()[i]);
    std::vector<Index> want, got;
    for (Index k = a.offsets[i]; k < a.offsets[i + 1]; ++k) {
      const Index j = a.neighbour(i, k);
      if (j == st_full.dummy()) continue;
      if (st_full.kind()[i] == wall && st_full.kind()[j] == wall) {
        ++dropped;
        continue;
      }
      want.push_back(j);
    }
    for (Index k = b.offsets[i]; k < b.offsets[i + 1]; ++k)
      if (b.neighbour(i, k) != st_cut.dummy()) got.push_back(b.neighbour(i, k));
    ASSERT_EQ(got, want) << "row " << i << " kind " << st_full.kind()[i];
    ASSERT_EQ((b.offsets[i + 1] - b.offsets[i]) % b.lane, 0);
  }
  EXPECT_GT(dropped, 0);
  EXPECT_EQ(ns_cut.stats().pairs, ns_full.stats().pairs - dropped);
}

TEST(NeighbourSearch, EmptyStoreAndSingleParticle) {
  for (const Box& box : {open_box(), periodic_box(1, {true, true, true})}) {
    check_case({}, params_for(0.1, 0.01, 8), box);
    check_case({{0.5, 0.5, 0.5}}, params_for(0.1, 0.01, 8), box);
    check_case({{0.01, 0.01, 0.01}}, params_for(0.1, 0.01, 8), box);  // with 7 images
  }
}

TEST(NeighbourSearch, SkinCriterion) {
  const double skin = 0.02;
  ParticleStore st;
  fill(st, uniform(500, {0, 0, 0}, {1, 1, 1}, 11));
  NeighbourSearch ns(params_for(0.1, skin), open_box());
  ns.rebuild(st);
  EXPECT_FALSE(ns.needs_rebuild(st));
  // One particle moving alone among particles at rest: a pair closes by |d_17| at most, so the
  // list holds until |d_17| = skin; the criterion (frame shift c = centre of the previous call's
  // displacement box) asks for a rebuild between skin/2 and skin.
  const Real y0 = st.r().y[17];
  st.r().y[17] = y0 + Real(0.4 * skin);
  EXPECT_FALSE(ns.needs_rebuild(st));  // c = 0: |d| = 0.4 skin
  st.r().y[17] = y0 + Real(0.6 * skin);
  EXPECT_FALSE(ns.needs_rebuild(st));  // c = 0.2 skin ŷ: max |d − c| = 0.4 skin
  st.r().y[17] = y0 + Real(0.9 * skin);
  EXPECT_TRUE(ns.needs_rebuild(st));   // c = 0.3 skin ŷ: 0.6 skin
  ns.rebuild(st);
  EXPECT_FALSE(ns.needs_rebuild(st));
  EXPECT_EQ(ns.stats().builds, 2);
  // Every particle moving together (a translating body): no pair closes, no rebuild, however far.
  for (int k = 1; k <= 20; ++k) {
    for (Index i = 0; i < st.n_local(); ++i) st.r().z[i] += Real(0.3 * skin);
    ASSERT_FALSE(ns.needs_rebuild(st)) << "after a common shift of " << 0.3 * k << " skin";
  }
  st.r().x[3] += Real(1.01 * skin);  // ... until one leaves the common motion by more than the skin
  EXPECT_TRUE(ns.needs_rebuild(st));
  ns.rebuild(st);
  st.append_local(1);  // a changed store always needs a new list
  EXPECT_TRUE(ns.needs_rebuild(st));
}

// Whatever the motion, while needs_rebuild() says no, the list holds every pair within the support
// (brute force over all pairs): a common drift, a shear and a random velocity per particle, so that
// no frame is at rest and many pairs close at once. (A criterion of 1.2 skin instead of skin/2 fails.)
TEST(NeighbourSearch, SkinCriterionKeepsEveryPairInShearFlow) {
  const double support = 0.1, skin = 0.02;
  ParticleStore st;
  fill(st, uniform(1000, {0, 0, 0}, {1, 1, 1}, 21));
  NeighbourSearch ns(params_for(support, skin), open_box());
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<std::array<double, 3>> vel(1000);  // per id, per step
  for (auto& w : vel) w = {2e-3 + 1e-3 * u(rng), 1e-3 * u(rng), 1e-3 * u(rng)};
  long long checks = 0;
  for (int step = 0; step < 150; ++step) {
    if (ns.needs_rebuild(st)) ns.rebuild(st);
    const PairListView l = ns.list();
    const auto r = st.r();
    for (Index i = 0; i < st.n_local(); ++i)
      for (Index j = 0; j < st.n_local(); ++j) {
        const double dx = double(r.x[i]) - r.x[j], dy = double(r.y[i]) - r.y[j], dz = double(r.z[i]) - r.z[j];
        if (j == i || dx * dx + dy * dy + dz * dz >= support * support) continue;
        bool listed = false;
        for (Index k = l.offsets[i]; k < l.offsets[i + 1] && !listed; ++k) listed = l.neighbour(i, k) == j;
        ASSERT_TRUE(listed) << "step " << step << ": pair " << i << "-" << j << " missing";
        ++checks;
      }
    for (Index i = 0; i < st.n_local(); ++i) {
      const auto& w = vel[std::size_t(st.id()[i])];
      r.x[i] += Real(w[0] + 3e-3 * double(r.y[i])), r.y[i] += Real(w[1]), r.z[i] += Real(w[2]);
    }
  }
  EXPECT_GT(checks, 200000);
  EXPECT_GT(ns.stats().builds, 10);  // relative motion does ask for rebuilds
}

TEST(NeighbourSearch, WrapKeepsTheDisplacement) {
  const double skin = 0.02;
  const Box box = periodic_box(1, {true, false, true});
  std::vector<Point> p = uniform(500, {0, 0, 0}, {1, 1, 1}, 12);
  p[0] = {0.999, 0.5, 0.001};
  ParticleStore st;
  fill(st, p);
  NeighbourSearch ns(params_for(0.1, skin), box);
  ns.rebuild(st);
  Index i = 0;
  while (st.id()[i] != 0) ++i;
  // Across the upper x face and the lower z face by less than skin / 2: wrapped, no rebuild.
  st.r().x[i] += Real(0.3 * skin);
  st.r().z[i] -= Real(0.3 * skin);
  ns.wrap_positions(st);
  // In float, 0.999, the step and the sum are each rounded at magnitude <= 1 (real_eps/2 each).
  const double wrap_tol = test::widen(1e-12, 2 * test::real_eps);
  EXPECT_NEAR(st.r().x[i], 0.999 + 0.3 * skin - 1, wrap_tol);
  EXPECT_NEAR(st.r().z[i], 0.001 - 0.3 * skin + 1, wrap_tol);
  EXPECT_FALSE(ns.needs_rebuild(st));
  // Further on to a displacement beyond the skin relative to the particles at rest (the frame
  // shift of the previous call, (0.15, 0, −0.15) skin, leaves |d − c| ≈ 0.96 skin > skin / 2).
  st.r().x[i] += Real(0.8 * skin);
  ns.wrap_positions(st);
  EXPECT_TRUE(ns.needs_rebuild(st));
  // A fresh list from the wrapped positions matches the brute force.
  for (Index k = 0; k < st.n_local(); ++k)
    for (int a = 0; a < 3; ++a) p[st.id()[k]][a] = st.real(Field::r, a)[k];
  ns.rebuild(st);
  expect_list_matches(st, ns, p);
  for (Index k = 0; k < st.n_local(); ++k) {
    ASSERT_GE(st.r().x[k], 0);
    ASSERT_LT(st.r().x[k], 1);
  }
}

// A particle a hair below lo (or at hi) wraps to just below hi (or to lo): the stored Real, not
// only the double it is rounded from, must lie in [lo, hi). In float 1 - 1e-9 rounds to 1 = hi.
TEST(NeighbourSearch, WrapOfARoundingErrorStaysInsideTheBox) {
  const Box box = periodic_box(1, {true, true, true});
  ParticleStore st;
  fill(st, {{-1e-9, 1.0, -1e-30}, {0.5, 0.5, 0.5}});
  NeighbourSearch ns(params_for(0.1, 0.02), box);
  ns.wrap_positions(st);
  for (int a = 0; a < 3; ++a) {
    SCOPED_TRACE(testing::Message() << "axis " << a);
    EXPECT_GE(st.real(Field::r, a)[0], 0);
    EXPECT_LT(st.real(Field::r, a)[0], 1);
  }
  const std::vector<Point> wrapped{{st.r().x[0], st.r().y[0], st.r().z[0]}, {0.5, 0.5, 0.5}};
  ns.rebuild(st);
  expect_list_matches(st, ns, wrapped);
}

TEST(NeighbourSearch, GhostRefreshCopiesValues) {
  const Box box = periodic_box(1, {true, true, true});
  ParticleStore st = all_fields_store();
  fill(st, uniform(800, {0, 0, 0}, {1, 1, 1}, 13));
  NeighbourSearch ns(params_for(0.13, 0.017), box);
  ns.rebuild(st);
  ASSERT_GT(st.n_ghost(), 0);
  for (Index i = 0; i < st.n_local(); ++i) {
    st.rho()[i] = Real(2000 + i);
    st.n_hat().y[i] = Real(-i);
    st.surf()[i] = i % 2;
    st.r().x[i] += Real(1e-4);
  }
  ns.refresh_ghosts(st, Field::rho);
  ns.refresh_ghosts(st, Field::n_hat);
  ns.refresh_ghosts(st, Field::surf);
  for (Index k = 0; k < st.n_ghost(); ++k) {
    const Index g = st.n_local() + k, src = ns.ghost_source()[k];
    ASSERT_EQ(st.rho()[g], st.rho()[src]);
    ASSERT_EQ(st.n_hat().y[g], st.n_hat().y[src]);
    ASSERT_EQ(st.surf()[g], st.surf()[src]);
    ASSERT_NE(st.r().x[g], st.r().x[src] + ns.ghost_shift()[k][0]);  // positions not refreshed yet
  }
  ns.update_ghosts(st, 0);  // positions only
  for (Index k = 0; k < st.n_ghost(); ++k) {
    const Index g = st.n_local() + k, src = ns.ghost_source()[k];
    for (int a = 0; a < 3; ++a)
      ASSERT_EQ(st.real(Field::r, a)[g], st.real(Field::r, a)[src] + ns.ghost_shift()[k][a]);
  }
  for (Index i = 0; i < st.n_local(); ++i) st.p()[i] = Real(-3 * i);
  ns.update_ghosts(st, HALO);
  for (Index k = 0; k < st.n_ghost(); ++k)
    ASSERT_EQ(st.p()[st.n_local() + k], st.p()[ns.ghost_source()[k]]);
}
