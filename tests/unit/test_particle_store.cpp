/// @file test_particle_store.cpp
/// Field table and SoA store: allocation by owner, alignment, ids, append/compact/permute.
#include <gtest/gtest.h>

#include <cstdint>
#include <numeric>
#include <vector>

#include "particles/particle_store.hpp"

using namespace jetsph;
using namespace jetsph::particles;

TEST(ParticleStore, AllocatesOnlyFieldsOfEnabledOwners) {
  ParticleStore bare;
  EXPECT_TRUE(bare.has(Field::rho));
  EXPECT_FALSE(bare.has(Field::colour));
  EXPECT_THROW(bare.colour(), std::logic_error);
  ParticleStore st([](std::string_view o) { return o == "free_surface"; });
  EXPECT_TRUE(st.has(Field::colour));
  EXPECT_FALSE(st.has(Field::d_surf));  // E16's group: on where C_i or the shifting reads it
  EXPECT_FALSE(st.has(Field::n_hat));  // the surface geometry is a group of its own
  EXPECT_FALSE(st.has(Field::Linv));
  EXPECT_FALSE(st.has(Field::a_s));
  EXPECT_FALSE(st.has(Field::v_wall));
  ParticleStore geo([](std::string_view o) { return o == "free_surface" || o == "surface_geometry"; });
  EXPECT_TRUE(geo.has(Field::n_hat));
  EXPECT_TRUE(geo.has(Field::kappa_f));
}

TEST(ParticleStore, ArraysAre64ByteAlignedAndHaveADummy) {
  ParticleStore st([](std::string_view) { return true; });
  st.append_local(37);
  for (int f = 0; f < field_count; ++f) {
    const auto t = field_table[f].type;
    for (int c = 0; c < components(t); ++c) {
      const void* p = (t == FieldType::I) ? static_cast<void*>(st.i32(Field(f)))
                      : (t == FieldType::L) ? static_cast<void*>(st.i64(Field(f)))
                                            : static_cast<void*>(st.real(Field(f), c));
      EXPECT_EQ(reinterpret_cast<std::uintptr_t>(p) % 64, 0u) << field_table[f].name;
    }
  }
  EXPECT_EQ(st.dummy(), 37);
  EXPECT_EQ(st.r().x[st.dummy()], dummy_coordinate);
  EXPECT_EQ(st.m()[st.dummy()], Real(0));
}

TEST(ParticleStore, IdsAreStableThroughCompactAndPermute) {
  ParticleStore st;
  st.append_local(10);
  for (Index i = 0; i < 10; ++i) {
    st.rho()[i] = Real(100 + i);
    st.r().y[i] = Real(i);
    st.kind()[i] = i % 3;
  }
  std::vector<char> keep(10, 1);
  keep[2] = keep[7] = 0;
  st.compact(keep);
  ASSERT_EQ(st.n_local(), 8);
  std::vector<std::int64_t> expect{0, 1, 3, 4, 5, 6, 8, 9};
  for (Index i = 0; i < 8; ++i) {
    EXPECT_EQ(st.id()[i], expect[i]);
    EXPECT_EQ(st.rho()[i], Real(100 + expect[i]));
    EXPECT_EQ(st.r().y[i], Real(expect[i]));
    EXPECT_EQ(st.kind()[i], expect[i] % 3);
  }
  std::vector<Index> order(8);
  std::iota(order.rbegin(), order.rend(), 0);  // reverse
  st.permute(order);
  for (Index i = 0; i < 8; ++i) {
    EXPECT_EQ(st.id()[i], expect[7 - i]);
    EXPECT_EQ(st.rho()[i], Real(100 + st.id()[i]));
    EXPECT_EQ(st.r().y[i], Real(st.id()[i]));
  }
  const Index first = st.append_local(2);
  EXPECT_EQ(first, 8);
  EXPECT_EQ(st.id()[8], 10);  // fresh ids never reuse removed ones
  EXPECT_EQ(st.id()[9], 11);
  EXPECT_EQ(st.rho()[9], Real(0));
}

TEST(ParticleStore, GhostsFollowLocals) {
  ParticleStore st;
  st.append_local(4);
  st.rho()[1] = 7;
  st.set_ghost_count(2);
  EXPECT_EQ(st.size(), 6);
  st.copy_particle(1, 5, HALO);
  EXPECT_EQ(st.rho()[5], Real(7));
  EXPECT_EQ(st.id()[5], st.id()[1]);
  EXPECT_EQ(st.r().x[st.dummy()], dummy_coordinate);
}
