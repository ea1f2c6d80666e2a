/// @file decomposition.cpp
/// Slab cuts by weighted quantile, migration of whole particles, and the halo exchange
/// (decomposition.hpp). Messages: one MPI_Alltoallv per migration and per halo build, update or
/// field refresh, with byte records laid out from fields.def.
#include "decomp/decomposition.hpp"

#include <algorithm>
#include <cstring>
#include <limits>
#include <numeric>
#include <stdexcept>

#include <fmt/format.h>

#include "decomp/comm.hpp"
#include "scene/scene.hpp"

namespace jetsph::decomp {

using particles::Field;
using particles::FieldType;
using particles::ParticleStore;

namespace {

constexpr double inf = std::numeric_limits<double>::infinity();

/// Byte record of one particle over a list of fields (each component of each field in table order).
class Layout {
 public:
  Layout(ParticleStore& store, const std::vector<Field>& fields) {
    for (const Field f : fields) {
      const FieldType t = particles::info(f).type;
      for (int c = 0; c < particles::components(t); ++c) {
        Col col;
        col.field = f, col.component = c, col.offset = record_;
        if (t == FieldType::I) col.base = reinterpret_cast<std::byte*>(store.i32(f)), col.bytes = sizeof(std::int32_t);
        else if (t == FieldType::L) col.base = reinterpret_cast<std::byte*>(store.i64(f)), col.bytes = sizeof(std::int64_t);
        else col.base = reinterpret_cast<std::byte*>(store.real(f, c)), col.bytes = sizeof(Real);
        record_ += col.bytes;
        cols_.push_back(col);
      }
    }
  }
  std::size_t record() const { return record_; }
  void pack(Index i, std::byte* out) const {
    for (const Col& c : cols_) std::memcpy(out + c.offset, c.base + std::size_t(i) * c.bytes, c.bytes);
  }
  void unpack(Index i, const std::byte* in) const {
    for (const Col& c : cols_) std::memcpy(c.base + std::size_t(i) * c.bytes, in + c.offset, c.bytes);
  }
  /// Byte offset of component c of field f in the record (-1 if absent).
  long long offset(Field f, int c) const {
    for (const Col& col : cols_)
      if (col.field == f && col.component == c) return static_cast<long long>(col.offset);
    return -1;
  }

 private:
  struct Col {
    Field field;
    int component;
    std::byte* base;
    std::size_t bytes, offset;
  };
  std::vector<Col> cols_;
  std::size_t record_ = 0;
};

std::vector<Field> allocated_fields(const ParticleStore& store, unsigned flags) {
  std::vector<Field> out;
  for (int f = 0; f < particles::field_count; ++f) {
    const Field field = static_cast<Field>(f);
    if (store.has(field) && (flags == 0 || (particles::field_table[f].flags & flags))) out.push_back(field);
  }
  return out;
}

}  // namespace

Params Params::from_scene(scene::Scene& scene) {
  auto t = scene.table("decomposition", "MPI domain decomposition: slabs along z cut by particle cost");
  Params p;
  p.wall_cost = t.get_real("wall_cost", p.wall_cost, "-", scene::Range::closed(0.0, 10.0),
                           "cost of a wall or buffer particle relative to a fluid one, for the cuts");
  p.imbalance = t.get_real("imbalance", p.imbalance, "-", scene::Range::closed(1.0, 100.0),
                           "re-cut the slabs at a list rebuild when max/mean of the per-rank cost exceeds this");
  p.rows_by_id = t.get_bool("rows_by_id", false,
                            "neighbour rows in id order also on one rank (always with several ranks): the same "
                            "round-off on any rank layout, at the cost of a sort per row and rebuild");
  return p;
}

std::string Balance::describe() const {
  std::string counts;
  for (std::size_t q = 0; q < particles.size(); ++q) counts += fmt::format("{}{}", q ? "/" : "", particles[q]);
  std::string halo;
  for (std::size_t q = 0; q < ghosts.size(); ++q) halo += fmt::format("{}{}", q ? "/" : "", ghosts[q]);
  return fmt::format("{} rank(s): particles {}, halo ghosts {}, cost imbalance {:.3f} (max/mean), {} cut(s)",
                     particles.size(), counts, halo, imbalance, recuts);
}

Decomposition::Decomposition(const Params& params, const neighbours::Box& box)
    : params_(params), box_(box), ranks_(size()), rank_(decomp::rank()) {
  cuts_.assign(static_cast<std::size_t>(ranks_) + 1, inf);
  cuts_[0] = -inf;
  send_counts_.assign(static_cast<std::size_t>(ranks_), 0);
}

double Decomposition::cost(std::int32_t kind) const {
  return kind == static_cast<std::int32_t>(Kind::fluid) ? 1.0 : params_.wall_cost;
}

int Decomposition::owner(double z) const {
  // cuts_[q] <= z < cuts_[q+1]; the interior cuts are cuts_[1 .. ranks_-1].
  return static_cast<int>(std::upper_bound(cuts_.begin() + 1, cuts_.end() - 1, z) - (cuts_.begin() + 1));
}

void Decomposition::recut(ParticleStore& store, bool replicated) {
  const Index n = store.n_local();
  const Real* z = store.real(Field::r, params_.axis);
  const std::int32_t* kind = store.kind();
  std::vector<std::pair<double, double>> zc(static_cast<std::size_t>(n));
  double lo = inf, hi = -inf;
  for (Index i = 0; i < n; ++i) {
    zc[i] = {double(z[i]), cost(kind[i])};
    lo = std::min(lo, double(z[i])), hi = std::max(hi, double(z[i]));
  }
  std::sort(zc.begin(), zc.end());
  std::vector<double> zs(zc.size()), below(zc.size() + 1, 0.0);
  for (std::size_t k = 0; k < zc.size(); ++k) zs[k] = zc[k].first, below[k + 1] = below[k] + zc[k].second;
  if (!replicated) lo = min(lo), hi = max(hi);
  double total = below.back();
  if (!replicated) total = sum(total);
  if (!(lo <= hi)) return;  // no particle anywhere
  // Bisection for all cuts at once: the smallest z with cost(z' < z) >= c/P of the total.
  const int nc = ranks_ - 1;
  std::vector<double> a(nc, lo), b(nc, std::nextafter(hi, inf)), w(nc);
  for (int it = 0; it < 64; ++it) {
    for (int c = 0; c < nc; ++c) {
      const double mid = 0.5 * (a[c] + b[c]);
      w[c] = below[std::lower_bound(zs.begin(), zs.end(), mid) - zs.begin()];
    }
    if (!replicated) sum(std::span<double>(w));
    for (int c = 0; c < nc; ++c) {
      const double mid = 0.5 * (a[c] + b[c]);
      (w[c] >= total * (c + 1) / ranks_ ? b[c] : a[c]) = mid;
    }
  }
  for (int c = 0; c < nc; ++c) cuts_[c + 1] = b[c];
  ++balance_.recuts;
}

void Decomposition::measure(ParticleStore& store) {
  const Index n = store.n_local();
  const std::int32_t* kind = store.kind();
  double c = 0;
  for (Index i = 0; i < n; ++i) c += cost(kind[i]);
  balance_.particles = allgather(static_cast<long long>(n));
  const std::vector<double> mine{c};
  balance_.cost = allgatherv(mine);
  const double total = std::accumulate(balance_.cost.begin(), balance_.cost.end(), 0.0);
  const double worst = *std::max_element(balance_.cost.begin(), balance_.cost.end());
  balance_.imbalance = total > 0 ? worst * ranks_ / total : 1.0;
}

void Decomposition::partition_replicated(ParticleStore& store) {
  if (ranks_ > 1) {
    recut(store, true);
    const Index n = store.n_local();
    const Real* z = store.real(Field::r, params_.axis);
    std::vector<char> keep(static_cast<std::size_t>(n));
    for (Index i = 0; i < n; ++i) keep[i] = owner(z[i]) == rank_;
    store.compact(keep);
  }
  measure(store);
  balance_.ghosts = allgather(0LL);
}

void Decomposition::send_to_owners(ParticleStore& store, bool recut_always) {
  if (ranks_ == 1) {
    measure(store);
    return;
  }
  measure(store);
  if (recut_always || balance_.imbalance > params_.imbalance) recut(store, false);
  const Index n = store.n_local();
  const Real* z = store.real(Field::r, params_.axis);
  std::vector<int> dest(static_cast<std::size_t>(n));
  std::vector<long long> count(static_cast<std::size_t>(ranks_), 0);
  std::vector<char> keep(static_cast<std::size_t>(n), 1);
  for (Index i = 0; i < n; ++i) {
    dest[i] = owner(z[i]);
    if (dest[i] != rank_) ++count[dest[i]], keep[i] = 0;
  }
  const Layout layout(store, allocated_fields(store, 0));  // every field of the table
  const std::size_t rec = layout.record();
  std::vector<long long> offset(static_cast<std::size_t>(ranks_) + 1, 0), bytes(static_cast<std::size_t>(ranks_));
  for (int q = 0; q < ranks_; ++q) offset[q + 1] = offset[q] + count[q], bytes[q] = count[q] * static_cast<long long>(rec);
  std::vector<std::byte> send(static_cast<std::size_t>(offset[ranks_]) * rec);
  for (Index i = 0; i < n; ++i)
    if (dest[i] != rank_) layout.pack(i, send.data() + std::size_t(offset[dest[i]]++) * rec);
  std::vector<long long> recv_bytes;
  const std::vector<std::byte> recv = alltoallv(send, bytes, recv_bytes);
  store.compact(keep);
  const Index n_recv = static_cast<Index>(recv.size() / rec);
  const ParticleId next = store.next_id();
  const Index first = store.append_local(n_recv);
  store.set_next_id(next);  // received particles keep their ids
  const Layout into(store, allocated_fields(store, 0));
  for (Index k = 0; k < n_recv; ++k) into.unpack(first + k, recv.data() + std::size_t(k) * rec);
  measure(store);
}

Index Decomposition::build(ParticleStore& store, double r_list) {
  n_recv_ = 0;
  if (ranks_ == 1) {
    store.set_ghost_count(0);
    return 0;
  }
  const int a = params_.axis;
  const Index n = store.n_local();
  const Real* z = store.real(Field::r, a);
  const bool periodic = box_.periodic[a];
  const double lo = box_.lo[a], hi = box_.hi[a], length = hi - lo;
  std::vector<std::vector<std::pair<Index, Real>>> lists(static_cast<std::size_t>(ranks_));
  for (Index i = 0; i < n; ++i) {
    const double zi = z[i];
    double shifts[3] = {0, 0, 0};
    int ns = 1;
    if (periodic) {  // images across the periodic cut axis, as NeighbourSearch makes them
      if (zi < lo + r_list) shifts[ns++] = length;
      if (zi >= hi - r_list) shifts[ns++] = -length;
    }
    for (int k = 0; k < ns; ++k) {
      const double zs = zi + shifts[k];
      // Rank q needs it if it lies within r_list of the slab [cut_q, cut_q+1).
      for (int q = owner(zs - r_list), q1 = owner(zs + r_list); q <= q1; ++q) {
        if (q == rank_ && shifts[k] == 0) continue;
        lists[q].emplace_back(i, Real(shifts[k]));
      }
    }
  }
  send_index_.clear();
  send_shift_.clear();
  for (int q = 0; q < ranks_; ++q) {
    send_counts_[q] = static_cast<long long>(lists[q].size());
    for (const auto& [i, s] : lists[q]) send_index_.push_back(i), send_shift_.push_back(s);
  }
  store.set_ghost_count(0);
  exchange(store, allocated_fields(store, particles::HALO), true, true);
  balance_.ghosts = allgather(static_cast<long long>(n_recv_));
  return n_recv_;
}

void Decomposition::exchange(ParticleStore& store, const std::vector<Field>& fields, bool positions,
                             bool building) {
  std::vector<Field> list = fields;
  if (positions && std::find(list.begin(), list.end(), Field::r) == list.end()) list.insert(list.begin(), Field::r);
  Layout layout(store, list);
  const std::size_t rec = layout.record();
  const long long shift_at = layout.offset(Field::r, params_.axis);
  std::vector<std::byte> send(send_index_.size() * rec);
#pragma omp parallel for schedule(static)
  for (std::size_t k = 0; k < send_index_.size(); ++k) {
    std::byte* out = send.data() + k * rec;
    layout.pack(send_index_[k], out);
    if (send_shift_[k] != 0 && shift_at >= 0) {  // periodic image across the cut axis
      Real zk;
      std::memcpy(&zk, out + shift_at, sizeof(Real));
      zk = zk + send_shift_[k];
      std::memcpy(out + shift_at, &zk, sizeof(Real));
    }
  }
  std::vector<long long> bytes(send_counts_.size()), recv_bytes;
  for (std::size_t q = 0; q < bytes.size(); ++q) bytes[q] = send_counts_[q] * static_cast<long long>(rec);
  const std::vector<std::byte> recv = alltoallv(send, bytes, recv_bytes);
  const Index n_recv = static_cast<Index>(recv.size() / rec);
  if (building) {
    n_recv_ = n_recv;
    store.set_ghost_count(n_recv_);
    layout = Layout(store, list);  // the arrays were reallocated
  } else if (n_recv != n_recv_ || store.n_ghost() < n_recv_) {
    throw std::logic_error("halo exchange: the store's ghosts are not those of the last halo build");
  }
  const Index first = store.n_local();
#pragma omp parallel for schedule(static)
  for (Index k = 0; k < n_recv; ++k) layout.unpack(first + k, recv.data() + std::size_t(k) * rec);
}

void Decomposition::update(ParticleStore& store, unsigned flags) {
  if (ranks_ == 1) return;
  exchange(store, allocated_fields(store, flags), true, false);
}

void Decomposition::refresh(ParticleStore& store, Field field) {
  if (ranks_ == 1) return;
  exchange(store, {field}, false, false);
}

}  // namespace jetsph::decomp
