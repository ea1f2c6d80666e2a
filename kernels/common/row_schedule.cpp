/// @file row_schedule.cpp
/// RowSchedule's planning, claims and split update, and RowClaims' walk over the ranges
/// (row_schedule.hpp). Compiled once, with the base flags, into jetsph_kernels; the
/// per-architecture stages inline only RowClaims' iterator.
#include "kernels/common/row_schedule.hpp"

#include <algorithm>

namespace jetsph::kernels {
namespace {

constexpr std::uint64_t pack(Index lo, Index hi) {
  return std::uint64_t(std::uint32_t(lo)) | (std::uint64_t(std::uint32_t(hi)) << 32);
}
constexpr Index lo_of(std::uint64_t v) { return Index(std::uint32_t(v)); }
constexpr Index hi_of(std::uint64_t v) { return Index(std::uint32_t(v >> 32)); }
/// Range bounds are multiples of 8 rows: one 64-byte line of a double output per 8 rows, so two
/// threads never write one line of a stage's outputs.
constexpr Index bound_align = 8;

}  // namespace

void RowSchedule::plan(const PairListView& list) { plan(list.n_rows, list.offsets); }

void RowSchedule::plan(Index n_rows) { plan(n_rows, nullptr); }

void RowSchedule::plan(Index n_rows, const Index* offsets) {
  const int threads = omp_in_parallel() ? 1 : std::max(1, omp_get_max_threads());
  if (threads != threads_ || split_.size() != std::size_t(threads) + 1) {
    threads_ = threads;
    split_.resize(std::size_t(threads) + 1);
    for (int t = 0; t <= threads; ++t) split_[std::size_t(t)] = double(t) / threads;
    bound_.assign(std::size_t(threads) + 1, 0);
    ranges_ = std::make_unique<Range[]>(std::size_t(threads));
    done_ = std::make_unique<Done[]>(std::size_t(threads));
  } else {
    update_split();  // with the previous call's work (none: no change)
  }
  n_rows_ = n_rows;
  offsets_ = offsets;
  bound_.front() = 0;
  bound_.back() = n_rows_;
  const double total = work_of(0, n_rows_);
  // bound t: the first row at which the work before it reaches split t of the total
  for (int t = 1; t < threads_; ++t) {
    const double target = split_[std::size_t(t)] * total;
    Index lo = 0, hi = n_rows_;  // work_of(0, i) is increasing in i
    while (lo < hi) {
      const Index mid = lo + (hi - lo) / 2;
      if (work_of(0, mid) < target) lo = mid + 1;
      else hi = mid;
    }
    const Index aligned = std::min(n_rows_, (lo + bound_align / 2) / bound_align * bound_align);
    bound_[std::size_t(t)] = std::max(bound_[std::size_t(t) - 1], aligned);
  }
  for (int t = 0; t < threads_; ++t) {
    ranges_[std::size_t(t)].lo_hi.store(pack(bound_[std::size_t(t)], bound_[std::size_t(t) + 1]),
                                         std::memory_order_relaxed);
    done_[std::size_t(t)].work = 0;
  }
}

double RowSchedule::work_of(Index a, Index b) const {
  return (offsets_ ? double(offsets_[b] - offsets_[a]) : 0.0) + work_per_row * double(b - a);
}

Index RowSchedule::begin(int t) const { return bound_[std::size_t(t)]; }

void RowSchedule::record(int t, double work) { done_[std::size_t(t)].work = work; }

bool RowSchedule::claim(int v, bool own, Index& a, Index& b, double& work) {
  std::atomic<std::uint64_t>& r = ranges_[std::size_t(v)].lo_hi;
  const bool from_start = own == (v % 2 == 0);
  std::uint64_t cur = r.load(std::memory_order_relaxed);
  for (;;) {
    const Index lo = lo_of(cur), hi = hi_of(cur);
    if (lo >= hi) return false;
    const Index left = hi - lo;
    const Index n = std::min(left, std::clamp((left + 1) / 2, min_claim, Index(row_chunk)));
    const std::uint64_t next = from_start ? pack(lo + n, hi) : pack(lo, hi - n);
    // relaxed: the rows' outputs are published by the parallel region's closing barrier
    if (r.compare_exchange_weak(cur, next, std::memory_order_relaxed)) {
      a = from_start ? lo : hi - n;
      b = a + n;
      work += work_of(a, b);
      return true;
    }
  }
}

void RowSchedule::update_split() {
  double total = 0;
  for (int t = 0; t < threads_; ++t) total += done_[std::size_t(t)].work;
  if (!(total > 0)) return;
  double before = 0;
  for (int t = 1; t < threads_; ++t) {
    before += done_[std::size_t(t) - 1].work;
    double& f = split_[std::size_t(t)];
    f = (1 - share) * f + share * (before / total);
  }
}

RowClaims::RowClaims(RowSchedule& rows) : rows_(rows), t_(omp_get_thread_num()) {}

RowClaims::~RowClaims() {
  if (t_ < rows_.threads_) rows_.record(t_, work_);
}

bool RowClaims::next() {
  const int T = rows_.threads_;
  for (;;) {
    int v = t_;
    if (step_ > 0) {
      const int s = (step_ + 1) / 2;
      if (s >= T) {
        begin_ = end_;  // empty: the iterator stops
        return false;
      }
      v = step_ % 2 ? t_ - s : t_ + s;
    }
    if (v >= 0 && v < T && rows_.claim(v, v == t_, begin_, end_, work_)) return true;
    ++step_;
  }
}

}  // namespace jetsph::kernels
