/// @file test_snapshot.cpp
/// HDF5 snapshots and the XDMF series, read back through io::SnapshotReader: values, stored
/// types, shapes, root and dataset attributes, chunking and deflate, the empty snapshot, extra
/// fields (and an unknown one), ghosts left out, atomic files, and the series.xmf content.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "io/snapshot.hpp"
#include "io/snapshot_reader.hpp"
#include "particles/particle_store.hpp"

using namespace jetsph;
using namespace jetsph::particles;
using io::SnapshotOptions;
using io::SnapshotReader;
using io::SnapshotWriter;
using io::StoredType;

namespace {

namespace fs = std::filesystem;

/// A fresh directory per test, removed afterwards.
class Snapshot : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* t = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           (std::string("jetsph_snapshot_") + t->name() + "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

const std::map<std::string, std::string> attributes = {
    {"scene_text", "[run]\nend_time = 1.0  # s\n"},
    {"scene_path", "cases/small/test.toml"},
    {"git_hash", "0123456789ab"}};

/// Expectations follow fields.def rather than repeat it: these list its fields by flag and type.
std::vector<const FieldInfo*> fields_where(bool (*pred)(const FieldInfo&)) {
  std::vector<const FieldInfo*> out;
  for (const FieldInfo& fi : field_table)
    if (pred(fi)) out.push_back(&fi);
  return out;
}
bool is_out(const FieldInfo& fi) { return (fi.flags & OUT) != 0; }
std::size_t count_out(FieldType t) {
  std::size_t n = 0;
  for (const FieldInfo& fi : field_table) n += is_out(fi) && fi.type == t;
  return n;
}
Field field_named(std::string_view name) {
  for (int f = 0; f < field_count; ++f)
    if (field_table[f].name == name) return Field(f);
  throw std::logic_error("no field " + std::string(name));
}

/// `n` locals with every effect on (all fields allocated); each core field and every Sym3
/// component (10 c + i) a known function of the index; then two ghosts no local resembles.
ParticleStore make_store(Index n, bool effects_on = true) {
  ParticleStore st([effects_on](std::string_view) { return effects_on; });
  st.append_local(n);
  for (Index i = 0; i < n; ++i) {
    st.r().x[i] = Real(0.1 * i);
    st.r().y[i] = Real(1 + 0.1 * i);
    st.r().z[i] = Real(2 + 0.1 * i);
    st.v().x[i] = Real(-i);
    st.v().y[i] = Real(2 * i);
    st.v().z[i] = Real(0.5);
    st.m()[i] = Real(1e-6);
    st.rho()[i] = Real(1000 + i);
    st.p()[i] = Real(10.0 * i);
    st.kind()[i] = i % 3;
    for (int f = 0; f < field_count; ++f)
      if (field_table[f].type == FieldType::S && st.has(Field(f)))
        for (int c = 0; c < 6; ++c) st.real(Field(f), c)[i] = Real(10 * c + i);
  }
  const Index n_ghost = 2;
  st.set_ghost_count(n_ghost);
  for (Index g = n; g < n + n_ghost; ++g) {
    st.rho()[g] = Real(-1);
    st.id()[g] = -7;
  }
  return st;
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto pos = text.find(what); pos != std::string::npos; pos = text.find(what, pos + 1)) ++n;
  return n;
}

bool contains(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

}  // namespace

TEST_F(Snapshot, WritesLocalOutFieldsWithValuesTypesAndShapes) {
  const Index n = 7;
  ParticleStore st = make_store(n);
  SnapshotWriter writer(dir_, {}, attributes);
  const fs::path first = writer.write(st, 0.25, 10);
  EXPECT_EQ(first, dir_ / "snap_000000.h5");
  EXPECT_FALSE(fs::exists(dir_ / "snap_000000.h5.tmp"));

  SnapshotReader rd(first);
  const auto names = rd.datasets();
  for (const FieldInfo* fi : fields_where(is_out))
    EXPECT_TRUE(contains(names, std::string(fi->name))) << fi->name;
  for (const FieldInfo* fi : fields_where([](const FieldInfo& f) { return !is_out(f); }))
    EXPECT_FALSE(contains(names, std::string(fi->name))) << fi->name;
  EXPECT_TRUE(contains(names, "position"));
  EXPECT_EQ(names.size(), fields_where(is_out).size() + 1);  // no r_x, v_x, ...

  EXPECT_EQ(rd.shape("/particles/position"), (std::vector<std::uint64_t>{n, 3}));
  EXPECT_EQ(rd.shape("/particles/v"), (std::vector<std::uint64_t>{n, 3}));
  EXPECT_EQ(rd.shape("/particles/rho"), (std::vector<std::uint64_t>{n}));
  const StoredType real_type{StoredType::Class::floating, sizeof(Real)};
  EXPECT_EQ(rd.type("/particles/rho"), real_type);
  EXPECT_EQ(rd.type("/particles/position"), real_type);
  EXPECT_EQ(rd.type("/particles/kind"), (StoredType{StoredType::Class::integer, 4}));
  EXPECT_EQ(rd.type("/particles/id"), (StoredType{StoredType::Class::integer, 8}));

  const auto pos = rd.read_double("/particles/position");
  const auto r = rd.read_double("/particles/r");
  const auto v = rd.read_double("/particles/v");
  const auto rho = rd.read_double("/particles/rho");
  const auto kind = rd.read_int64("/particles/kind");
  const auto id = rd.read_int64("/particles/id");
  ASSERT_EQ(pos.size(), 3u * n);
  ASSERT_EQ(rho.size(), std::size_t(n));
  EXPECT_EQ(pos, r);
  for (Index i = 0; i < n; ++i) {
    EXPECT_EQ(pos[3 * i + 0], double(st.r().x[i]));
    EXPECT_EQ(pos[3 * i + 1], double(st.r().y[i]));
    EXPECT_EQ(pos[3 * i + 2], double(st.r().z[i]));
    EXPECT_EQ(v[3 * i + 0], double(st.v().x[i]));
    EXPECT_EQ(v[3 * i + 1], double(st.v().y[i]));
    EXPECT_EQ(v[3 * i + 2], double(st.v().z[i]));
    EXPECT_EQ(rho[i], double(Real(1000 + i)));
    EXPECT_EQ(kind[i], i % 3);
    EXPECT_EQ(id[i], i);
  }

  EXPECT_EQ(rd.attribute_double("time"), 0.25);
  EXPECT_EQ(rd.attribute_type("time"), (StoredType{StoredType::Class::floating, 8}));
  EXPECT_EQ(rd.attribute_int64("step"), 10);
  EXPECT_EQ(rd.attribute_type("step"), (StoredType{StoredType::Class::integer, 8}));
  EXPECT_EQ(rd.attribute_int64("n_particles"), n);
  EXPECT_EQ(rd.attribute_string("precision"), real_name);
  for (const auto& [key, value] : attributes) EXPECT_EQ(rd.attribute_string(key), value) << key;
  EXPECT_TRUE(rd.attribute_type("scene_text").variable_length);
  EXPECT_FALSE(rd.attribute_string("version").empty());
  EXPECT_TRUE(rd.has_attribute("build_type"));
  EXPECT_EQ(rd.attribute_string("unit", "/particles/rho"), "kg m^-3");
  EXPECT_EQ(rd.attribute_string("components", "/particles/v"), "x y z");
  EXPECT_FALSE(rd.has_attribute("no_such_attribute"));
  EXPECT_FALSE(rd.has_dataset("/particles/no_such_field"));
  EXPECT_FALSE(rd.has_dataset("/no_such_group/rho"));
  // The XDMF topology's connectivity: 0..n-1 as int32.
  EXPECT_EQ(rd.type("/xdmf/polyvertex"), (StoredType{StoredType::Class::integer, 4}));
  const auto vertex = rd.read_int64("/xdmf/polyvertex");
  ASSERT_EQ(vertex.size(), std::size_t(n));
  for (Index i = 0; i < n; ++i) EXPECT_EQ(vertex[i], i);

  // A second snapshot gets the next number and the new values; the first is untouched.
  for (Index i = 0; i < n; ++i) st.rho()[i] = Real(2000 + i);
  const fs::path second = writer.write(st, 0.5, 20);
  EXPECT_EQ(second, dir_ / "snap_000001.h5");
  SnapshotReader rd2(second);
  EXPECT_EQ(rd2.read_double("/particles/rho")[3], 2003.0);
  EXPECT_EQ(rd2.attribute_int64("step"), 20);
  EXPECT_EQ(SnapshotReader(first).read_double("/particles/rho")[3], 1003.0);
}

TEST_F(Snapshot, ChunksShufflesAndDeflatesWhenAsked) {
  const Index n = 10;
  ParticleStore st = make_store(n);
  SnapshotOptions opt;
  opt.deflate = 4;
  opt.chunk = 3;
  SnapshotReader rd(SnapshotWriter(dir_ / "z", opt, attributes).write(st, 0, 0));
  const io::DatasetLayout rho = rd.layout("/particles/rho");
  EXPECT_TRUE(rho.chunked);
  EXPECT_EQ(rho.chunk, (std::vector<std::uint64_t>{3}));
  EXPECT_TRUE(rho.shuffle);
  EXPECT_EQ(rho.deflate, 4);
  EXPECT_EQ(rd.layout("/particles/v").chunk, (std::vector<std::uint64_t>{3, 3}));
  EXPECT_EQ(rd.read_double("/particles/rho")[9], 1009.0);
  EXPECT_EQ(rd.read_double("/particles/v")[3 * 9 + 1], 18.0);

  // Without deflate: chunked (chunk clipped to N), no filters.
  SnapshotReader plain(SnapshotWriter(dir_ / "plain", {}, attributes).write(st, 0, 0));
  const io::DatasetLayout p = plain.layout("/particles/rho");
  EXPECT_TRUE(p.chunked);
  EXPECT_EQ(p.chunk, (std::vector<std::uint64_t>{n}));
  EXPECT_FALSE(p.shuffle);
  EXPECT_EQ(p.deflate, 0);
  EXPECT_EQ(plain.read_double("/particles/rho"), rd.read_double("/particles/rho"));
}

TEST_F(Snapshot, EmptySnapshotIsValid) {
  ParticleStore st = make_store(0);
  SnapshotOptions opt;
  opt.deflate = 1;
  SnapshotWriter writer(dir_, opt, attributes);
  SnapshotReader rd(writer.write(st, 1.5, 3));
  EXPECT_EQ(rd.shape("/particles/position"), (std::vector<std::uint64_t>{0, 3}));
  EXPECT_EQ(rd.shape("/particles/rho"), (std::vector<std::uint64_t>{0}));
  EXPECT_TRUE(rd.read_double("/particles/rho").empty());
  EXPECT_TRUE(rd.read_int64("/particles/id").empty());
  EXPECT_EQ(rd.shape("/xdmf/polyvertex"), (std::vector<std::uint64_t>{0}));
  EXPECT_EQ(rd.attribute_int64("n_particles"), 0);
  const std::string xmf = read_text(dir_ / "series.xmf");
  EXPECT_NE(xmf.find("NumberOfElements=\"0\""), std::string::npos);
  EXPECT_NE(xmf.find("Dimensions=\"0 3\""), std::string::npos);
}

TEST_F(Snapshot, WritesExtraFieldsAndSkipsThoseOfEffectsThatAreOff) {
  const Index n = 4;
  ParticleStore st = make_store(n);
  SnapshotOptions opt;
  // The acceleration (core, Vec3, not OUT) and every Sym3 field (not OUT either).
  ASSERT_FALSE(is_out(info(field_named("a"))));
  const auto sym = fields_where([](const FieldInfo& f) { return f.type == FieldType::S; });
  ASSERT_FALSE(sym.empty());
  opt.extra_fields = {"a"};
  for (const FieldInfo* fi : sym) opt.extra_fields.emplace_back(fi->name);
  SnapshotWriter writer(dir_, opt, attributes);
  SnapshotReader rd(writer.write(st, 0, 0));
  const std::string xmf = read_text(dir_ / "series.xmf");
  EXPECT_EQ(rd.shape("/particles/a"), (std::vector<std::uint64_t>{n, 3}));
  EXPECT_NE(xmf.find("Name=\"a\" AttributeType=\"Vector\""), std::string::npos);
  for (const FieldInfo* fi : sym) {
    const std::string path = "/particles/" + std::string(fi->name);
    EXPECT_EQ(rd.shape(path), (std::vector<std::uint64_t>{n, 6}));
    EXPECT_EQ(rd.attribute_string("components", path), "xx yy zz xy yz xz");
    // Stored in Tensor6 order; fields.def order is xx xy xz yy yz zz and component c = 10 c + i.
    const auto values = rd.read_double(path);
    const int stored_from[6] = {0, 3, 5, 1, 4, 2};
    for (Index i = 0; i < n; ++i)
      for (int c = 0; c < 6; ++c) EXPECT_EQ(values[6 * i + c], 10.0 * stored_from[c] + i);
    EXPECT_NE(xmf.find("Name=\"" + std::string(fi->name) + "\" AttributeType=\"Tensor6\""),
              std::string::npos);
  }

  // With every effect off, an extra field of an effect exists in no store: skipped, no error.
  const auto* effect_field = fields_where([](const FieldInfo& f) { return f.owner != "core"; })[0];
  SnapshotOptions off;
  off.extra_fields = {std::string(effect_field->name)};
  ParticleStore core_only = make_store(n, false);
  SnapshotReader rd_off(SnapshotWriter(dir_ / "off", off, attributes).write(core_only, 0, 0));
  EXPECT_FALSE(rd_off.has_dataset("/particles/" + std::string(effect_field->name)));
}

TEST_F(Snapshot, RejectsUnknownExtraFieldListingValidNames) {
  SnapshotOptions opt;
  opt.extra_fields = {"bogus"};
  try {
    SnapshotWriter writer(dir_, opt, attributes);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("bogus"), std::string::npos) << what;
    EXPECT_NE(what.find("rho"), std::string::npos) << what;
    EXPECT_NE(what.find("n_hat"), std::string::npos) << what;
  }
  SnapshotOptions bad_level;
  bad_level.deflate = 10;
  EXPECT_THROW(SnapshotWriter(dir_, bad_level, attributes), std::invalid_argument);
  EXPECT_THROW(SnapshotWriter(dir_, {}, {{"time", "0"}}), std::invalid_argument);
}

TEST_F(Snapshot, HdfFailureNamesTheFileAndLeavesNoTemporary) {
  ParticleStore st = make_store(3);
  SnapshotWriter writer(dir_, {}, attributes);
  fs::create_directories(dir_ / "snap_000000.h5.tmp" / "blocker");  // H5Fcreate cannot truncate
  try {
    writer.write(st, 0, 0);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("snap_000000.h5.tmp"), std::string::npos) << what;
    EXPECT_NE(what.find("H5Fcreate"), std::string::npos) << what;
  }
  EXPECT_FALSE(fs::exists(dir_ / "snap_000000.h5"));
  EXPECT_FALSE(fs::exists(dir_ / "series.xmf"));
  EXPECT_THROW(SnapshotReader(dir_ / "missing.h5"), std::runtime_error);
}

TEST_F(Snapshot, XdmfSeriesListsEverySnapshotInTimeOrder) {
  const Index n = 5;
  ParticleStore st = make_store(n);
  SnapshotWriter writer(dir_, {}, attributes);
  for (int k = 0; k < 3; ++k) writer.write(st, 0.1 * k, 100 * k);
  EXPECT_FALSE(fs::exists(dir_ / "series.xmf.tmp"));
  const std::string xmf = read_text(dir_ / "series.xmf");

  EXPECT_NE(xmf.find("<Xdmf Version=\"3.0\""), std::string::npos);
  EXPECT_EQ(count(xmf, "GridType=\"Collection\" CollectionType=\"Temporal\""), 1u);
  EXPECT_EQ(count(xmf, "GridType=\"Uniform\""), 3u);
  EXPECT_EQ(count(xmf, "<Time Value="), 3u);
  EXPECT_EQ(count(xmf, "TopologyType=\"Polyvertex\" NumberOfElements=\"5\""), 3u);
  EXPECT_EQ(count(xmf, "<Geometry GeometryType=\"XYZ\">"), 3u);
  EXPECT_EQ(count(xmf, ":/xdmf/polyvertex</DataItem>\n        </Topology>"), 3u);
  for (const char* f : {"snap_000000.h5", "snap_000001.h5", "snap_000002.h5"}) {
    EXPECT_EQ(count(xmf, std::string(">") + f + ":/particles/position<"), 1u) << f;
    // the geometry and one attribute per OUT field other than r
    EXPECT_EQ(count(xmf, std::string(">") + f + ":/particles/"), fields_where(is_out).size()) << f;
  }
  const std::string real_item =
      "NumberType=\"Float\" Precision=\"" + std::to_string(sizeof(Real)) + "\"";
  EXPECT_EQ(count(xmf, "Dimensions=\"5 3\" " + real_item), 3 * count_out(FieldType::V));
  EXPECT_EQ(count(xmf, "Dimensions=\"5\" " + real_item), 3 * count_out(FieldType::R));
  // int32 fields and the topology's connectivity
  EXPECT_EQ(count(xmf, "Dimensions=\"5\" NumberType=\"Int\" Precision=\"4\""),
            3 * (count_out(FieldType::I) + 1));
  EXPECT_EQ(count(xmf, "Dimensions=\"5\" NumberType=\"Int\" Precision=\"8\""),
            3 * count_out(FieldType::L));
  EXPECT_EQ(count(xmf, "<Attribute Name=\"rho\" AttributeType=\"Scalar\" Center=\"Node\">"), 3u);
  EXPECT_EQ(count(xmf, "<Attribute Name=\"v\" AttributeType=\"Vector\""), 3u);
  EXPECT_EQ(count(xmf, "<Attribute Name=\"r\""), 0u);  // the geometry is not repeated
  const auto t0 = xmf.find("<Time Value=\"0\"/>");
  const auto t1 = xmf.find("<Time Value=\"0.1\"/>");
  const auto t2 = xmf.find("<Time Value=\"0.2");
  EXPECT_TRUE(t0 < t1 && t1 < t2 && t2 != std::string::npos);
}
