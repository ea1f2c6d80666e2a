/// @file aligned.hpp
/// 64-byte aligned std::vector for SoA particle arrays (and one that does not zero-fill on resize).
#pragma once
#include <cstddef>
#include <new>
#include <type_traits>
#include <utility>
#include <vector>

#include "core/real.hpp"

namespace jetsph {

template <class T, std::size_t Align = simd_alignment>
struct AlignedAllocator {
  using value_type = T;
  template <class U>
  struct rebind {
    using other = AlignedAllocator<U, Align>;
  };
  AlignedAllocator() noexcept = default;
  template <class U>
  AlignedAllocator(const AlignedAllocator<U, Align>&) noexcept {}
  T* allocate(std::size_t n) {
    return static_cast<T*>(::operator new(n * sizeof(T), std::align_val_t{Align}));
  }
  void deallocate(T* p, std::size_t) noexcept { ::operator delete(p, std::align_val_t{Align}); }
  template <class U>
  bool operator==(const AlignedAllocator<U, Align>&) const noexcept { return true; }
};

template <class T>
using AlignedVector = std::vector<T, AlignedAllocator<T>>;

/// The same allocation, but resize() default-initialises new elements instead of zero-filling
/// them: the pages of a grown array stay untouched (not resident) until written. For arrays that
/// are written before they are read and sized with slack (the neighbour list: its 10 % slack and
/// stale tail would otherwise be resident, perf/README.md "Memory").
template <class T, std::size_t Align = simd_alignment>
struct UninitAlignedAllocator : AlignedAllocator<T, Align> {
  template <class U>
  struct rebind {
    using other = UninitAlignedAllocator<U, Align>;
  };
  UninitAlignedAllocator() noexcept = default;
  template <class U>
  UninitAlignedAllocator(const UninitAlignedAllocator<U, Align>&) noexcept {}
  template <class U>
  void construct(U* p) noexcept(std::is_nothrow_default_constructible_v<U>) {
    ::new (static_cast<void*>(p)) U;
  }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
};

template <class T>
using UninitAlignedVector = std::vector<T, UninitAlignedAllocator<T>>;

}  // namespace jetsph
