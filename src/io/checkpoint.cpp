/// @file checkpoint.cpp
/// Checkpoint files (layout in checkpoint.hpp) on the HDF5 C API; every call checked.
#include "io/checkpoint.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <omp.h>
#include <stdexcept>
#include <thread>
#include <type_traits>

#include "integrator/simulation.hpp"
#include "io/hdf5_handle.hpp"
#include "io/state_io.hpp"
#include "jetsph/build_info.hpp"
#include "particles/field_table.hpp"

namespace jetsph::io {
namespace {

namespace fs = std::filesystem;
using particles::Field;
using particles::FieldInfo;
using particles::FieldType;
using particles::field_table;

// Fields a checkpoint holds: CKPT (the state the run goes on from) and OUT (the derived fields of
// the last force pass that snapshots show: a restart with no step left writes them unchanged).
constexpr unsigned kSavedFields = particles::CKPT | particles::OUT;

constexpr const char* kFormat = "jetsph-checkpoint";
constexpr std::int64_t kFormatVersion = 1;

hid_t real_type() { return std::is_same_v<Real, double> ? H5T_NATIVE_DOUBLE : H5T_NATIVE_FLOAT; }

/// Dataset name of component c of a field: r_x, Linv_xy, m.
std::string column_name(const FieldInfo& f, int c) {
  const auto suffix = particles::component_suffix(f.type, c);
  return suffix.empty() ? std::string(f.name) : fmt::format("{}_{}", f.name, suffix);
}

void write_array(const std::string& file, hid_t group, const std::string& name, hid_t type, const void* data,
                 std::size_t n) {
  const std::string what = "dataset " + name + ": ";
  const hsize_t dims[1] = {static_cast<hsize_t>(n)};
  h5::Handle space(H5Screate_simple(1, dims, nullptr), H5Sclose, file, what + "H5Screate_simple");
  h5::Handle dset(H5Dcreate2(group, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Dclose,
                  file, what + "H5Dcreate2");
  if (n > 0) h5::check(H5Dwrite(dset, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), file, what + "H5Dwrite");
  dset.close(file, what + "H5Dclose");
}

/// Reads a whole 1-D dataset as `type` (HDF5 converts; the checkpoint's own types read exactly).
template <class T>
std::vector<T> read_array(const std::string& file, hid_t group, const std::string& name, hid_t type) {
  const std::string what = "dataset " + name + ": ";
  if (H5Lexists(group, name.c_str(), H5P_DEFAULT) <= 0)
    throw std::runtime_error(file + ": checkpoint has no " + name);
  h5::Handle dset(H5Dopen2(group, name.c_str(), H5P_DEFAULT), H5Dclose, file, what + "H5Dopen2");
  h5::Handle space(H5Dget_space(dset), H5Sclose, file, what + "H5Dget_space");
  if (H5Sget_simple_extent_ndims(space) != 1) throw std::runtime_error(file + ": " + name + " is not 1-D");
  hsize_t n = 0;
  H5Sget_simple_extent_dims(space, &n, nullptr);
  std::vector<T> v(static_cast<std::size_t>(n));
  if (n > 0) h5::check(H5Dread(dset, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), file, what + "H5Dread");
  return v;
}

void write_string_attribute(const std::string& file, hid_t object, const std::string& name, const std::string& value) {
  const std::string what = "string attribute '" + name + "': ";
  h5::Handle type(H5Tcopy(H5T_C_S1), H5Tclose, file, what + "H5Tcopy");
  h5::check(H5Tset_size(type, H5T_VARIABLE), file, what + "H5Tset_size");
  h5::check(H5Tset_cset(type, H5T_CSET_UTF8), file, what + "H5Tset_cset");
  h5::Handle space(H5Screate(H5S_SCALAR), H5Sclose, file, what + "H5Screate");
  h5::Handle attr(H5Acreate2(object, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose, file,
                  what + "H5Acreate2");
  const char* text = value.c_str();
  h5::check(H5Awrite(attr, type, &text), file, what + "H5Awrite");
}

std::string read_string_attribute(const std::string& file, hid_t object, const std::string& name) {
  const std::string what = "string attribute '" + name + "': ";
  if (H5Aexists(object, name.c_str()) <= 0) throw std::runtime_error(file + ": checkpoint has no attribute " + name);
  h5::Handle attr(H5Aopen(object, name.c_str(), H5P_DEFAULT), H5Aclose, file, what + "H5Aopen");
  h5::Handle type(H5Aget_type(attr), H5Tclose, file, what + "H5Aget_type");
  if (H5Tget_class(type) != H5T_STRING || H5Tis_variable_str(type) <= 0)
    throw std::runtime_error(file + ": attribute " + name + " is not a variable-length string");
  h5::Handle mem(H5Tcopy(H5T_C_S1), H5Tclose, file, what + "H5Tcopy");
  h5::check(H5Tset_size(mem, H5T_VARIABLE), file, what + "H5Tset_size");
  h5::check(H5Tset_cset(mem, H5Tget_cset(type)), file, what + "H5Tset_cset");
  char* text = nullptr;
  h5::check(H5Aread(attr, mem, &text), file, what + "H5Aread");
  std::string value = text ? text : "";
  h5::Handle space(H5Aget_space(attr), H5Sclose, file, what + "H5Aget_space");
  H5Dvlen_reclaim(mem, space, H5P_DEFAULT, &text);
  return value;
}

template <class T>
void write_scalar_attribute(const std::string& file, hid_t object, const std::string& name, hid_t type, T value) {
  const std::string what = "attribute '" + name + "': ";
  h5::Handle space(H5Screate(H5S_SCALAR), H5Sclose, file, what + "H5Screate");
  h5::Handle attr(H5Acreate2(object, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose, file,
                  what + "H5Acreate2");
  h5::check(H5Awrite(attr, type, &value), file, what + "H5Awrite");
}

template <class T>
T read_scalar_attribute(const std::string& file, hid_t object, const std::string& name, hid_t type) {
  if (H5Aexists(object, name.c_str()) <= 0) throw std::runtime_error(file + ": checkpoint has no attribute " + name);
  h5::Handle attr(H5Aopen(object, name.c_str(), H5P_DEFAULT), H5Aclose, file, "H5Aopen " + name);
  T value{};
  h5::check(H5Aread(attr, type, &value), file, "H5Aread " + name);
  return value;
}

/// StateWriter / StateReader over one group.
class GroupWriter final : public StateWriter {
 public:
  GroupWriter(std::string file, hid_t group) : file_(std::move(file)), group_(group) {}
  void write_doubles(std::string_view name, std::span<const double> v) override {
    write_array(file_, group_, std::string(name), H5T_NATIVE_DOUBLE, v.data(), v.size());
  }
  void write_int64s(std::string_view name, std::span<const std::int64_t> v) override {
    write_array(file_, group_, std::string(name), H5T_NATIVE_INT64, v.data(), v.size());
  }
  void write_string(std::string_view name, const std::string& value) override {
    write_string_attribute(file_, group_, std::string(name), value);
  }

 private:
  std::string file_;
  hid_t group_;
};

class GroupReader final : public StateReader {
 public:
  GroupReader(std::string file, hid_t group, std::string path)
      : file_(std::move(file)), group_(group), path_(std::move(path)) {}
  bool has(std::string_view name) const override {
    const std::string n(name);
    return H5Lexists(group_, n.c_str(), H5P_DEFAULT) > 0 || H5Aexists(group_, n.c_str()) > 0;
  }
  std::vector<double> read_doubles(std::string_view name) const override {
    return read_array<double>(file_, group_, path_ + "/" + std::string(name), H5T_NATIVE_DOUBLE);
  }
  std::vector<std::int64_t> read_int64s(std::string_view name) const override {
    return read_array<std::int64_t>(file_, group_, path_ + "/" + std::string(name), H5T_NATIVE_INT64);
  }
  std::string read_string(std::string_view name) const override {
    return read_string_attribute(file_, group_, std::string(name));
  }

 private:
  std::string file_;
  hid_t group_;
  std::string path_;
};

h5::Handle open_group(const std::string& file, hid_t parent, const std::string& name) {
  if (H5Lexists(parent, name.c_str(), H5P_DEFAULT) <= 0)
    throw std::runtime_error(file + ": checkpoint has no group " + name +
                             " (was it written by a run of another scene or build?)");
  return {H5Gopen2(parent, name.c_str(), H5P_DEFAULT), H5Gclose, file, "H5Gopen2 " + name};
}

h5::Handle create_group(const std::string& file, hid_t parent, const std::string& name) {
  return {H5Gcreate2(parent, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose, file,
          "H5Gcreate2 " + name};
}

/// The test hook of checkpoint.hpp: "N:S" sleeps S seconds inside the N-th write.
void test_hook_sleep(int write_number) {
  const char* hook = std::getenv("JETSPH_TEST_CHECKPOINT_SLEEP");
  if (!hook) return;
  int n = 0;
  double seconds = 0;
  if (std::sscanf(hook, "%d:%lf", &n, &seconds) == 2 && n == write_number)
    std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
}

}  // namespace

std::vector<fs::path> list_checkpoints(const fs::path& dir) {
  std::vector<fs::path> files;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return files;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (e.is_regular_file() && name.starts_with("ckpt_") && name.ends_with(".h5")) files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());  // zero-padded step: name order is step order
  return files;
}

CheckpointWriter::CheckpointWriter(fs::path dir, int keep, std::map<std::string, std::string> attributes)
    : dir_(std::move(dir)), keep_(std::max(1, keep)), attributes_(std::move(attributes)) {
  h5::silence_error_stack();
  fs::create_directories(dir_);
  for (const auto& e : fs::directory_iterator(dir_)) {
    const std::string name = e.path().filename().string();
    if (name.starts_with("ckpt_") && name.ends_with(".h5.tmp")) fs::remove(e.path());
  }
}

fs::path CheckpointWriter::write(const integrator::Simulation& sim) {
  const auto& store = sim.store();
  const integrator::SavedState st = sim.saved_state();
  const std::string name = fmt::format("ckpt_{:09d}.h5", st.step);
  const fs::path path = dir_ / name, tmp = dir_ / (name + ".tmp");
  const std::string file = tmp.string();
  ++writes_;
  try {
    h5::Handle h5file(H5Fcreate(file.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose, file,
                      "H5Fcreate");
    write_string_attribute(file, h5file, "format", kFormat);
    write_scalar_attribute(file, h5file, "format_version", H5T_NATIVE_INT64, kFormatVersion);
    write_scalar_attribute(file, h5file, "time", H5T_NATIVE_DOUBLE, st.time);
    write_scalar_attribute(file, h5file, "step", H5T_NATIVE_INT64, static_cast<std::int64_t>(st.step));
    write_scalar_attribute(file, h5file, "threads", H5T_NATIVE_INT64, static_cast<std::int64_t>(omp_get_max_threads()));
    write_string_attribute(file, h5file, "precision", real_name);
    write_string_attribute(file, h5file, "version", build::version);
    write_string_attribute(file, h5file, "git_hash", build::git_hash);
    for (const auto& [key, value] : attributes_) write_string_attribute(file, h5file, key, value);

    {  // particles: CKPT and OUT fields in store order (kSavedFields)
      h5::Handle g = create_group(file, h5file, "particles");
      const Index n = store.n_local();
      write_scalar_attribute(file, g, "n_local", H5T_NATIVE_INT64, static_cast<std::int64_t>(n));
      for (int f = 0; f < particles::field_count; ++f) {
        const FieldInfo& fi = field_table[f];
        const Field field = static_cast<Field>(f);
        if (!(fi.flags & kSavedFields) || !store.has(field)) continue;
        for (int c = 0; c < particles::components(fi.type); ++c) {
          const std::string col = column_name(fi, c);
          if (fi.type == FieldType::I) write_array(file, g, col, H5T_NATIVE_INT32, store.i32(field), std::size_t(n));
          else if (fi.type == FieldType::L) write_array(file, g, col, H5T_NATIVE_INT64, store.i64(field), std::size_t(n));
          else write_array(file, g, col, real_type(), store.real(field, c), std::size_t(n));
        }
      }
    }
    test_hook_sleep(writes_);
    {
      h5::Handle g = create_group(file, h5file, "state");
      GroupWriter w(file, g);
      w.write_double("time", st.time);
      w.write_double("dt", st.dt);
      w.write_double("dt_initial", st.dt_initial);
      w.write_int64("step", st.step);
      w.write_int64("forces_ready", st.forces_ready);
      w.write_int64("lists_built", st.lists_built);
      w.write_double("budget_initial", st.budget.initial);
      w.write_double("budget_added", st.budget.added);
      w.write_double("budget_removed", st.budget.removed);
      w.write_int64("budget_n_added", st.budget.n_added);
      w.write_int64("budget_n_removed", st.budget.n_removed);
      w.write_int64("next_id", st.next_id);
      w.write_double("next_output", st.next_output);
      w.write_int64("snapshots", st.snapshots);
    }
    {
      h5::Handle g = create_group(file, h5file, "effects");
      for (const auto& e : sim.effects()) {
        h5::Handle eg = create_group(file, g, std::string(e->name()));
        GroupWriter w(file, eg);
        e->save_state(w);
      }
    }
    {
      h5::Handle g = create_group(file, h5file, "components");
      for (const Checkpointable* c : sim.checkpointables()) {
        h5::Handle cg = create_group(file, g, c->checkpoint_key());
        GroupWriter w(file, cg);
        c->save_state(w);
      }
    }
    h5::check(H5Fflush(h5file, H5F_SCOPE_GLOBAL), file, "H5Fflush");
    h5file.close(file, "H5Fclose");
  } catch (...) {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    throw;
  }
  fs::rename(tmp, path);  // atomic on POSIX: the old name set is complete before and after
  auto all = list_checkpoints(dir_);
  for (std::size_t k = 0; k + static_cast<std::size_t>(keep_) < all.size(); ++k) fs::remove(all[k]);
  return path;
}

CheckpointInfo read_checkpoint_info(const fs::path& path) {
  h5::silence_error_stack();
  const std::string file = path.string();
  h5::Handle h5file(H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose, file, "H5Fopen");
  if (H5Aexists(h5file, "format") <= 0 || read_string_attribute(file, h5file, "format") != kFormat)
    throw std::runtime_error(file + ": not a jetsph checkpoint (no format = \"jetsph-checkpoint\")");
  const auto version = read_scalar_attribute<std::int64_t>(file, h5file, "format_version", H5T_NATIVE_INT64);
  if (version != kFormatVersion)
    throw std::runtime_error(fmt::format("{}: checkpoint format version {}, this build reads {}", file, version,
                                         kFormatVersion));
  CheckpointInfo info;
  info.scene_path = read_string_attribute(file, h5file, "scene_path");
  info.scene_text = read_string_attribute(file, h5file, "scene_text");
  const std::string overrides = read_string_attribute(file, h5file, "scene_overrides");
  for (std::size_t b = 0; b < overrides.size();) {
    const std::size_t e = std::min(overrides.find('\n', b), overrides.size());
    if (e > b) info.overrides.push_back(overrides.substr(b, e - b));
    b = e + 1;
  }
  info.precision = read_string_attribute(file, h5file, "precision");
  info.version = read_string_attribute(file, h5file, "version");
  info.git_hash = read_string_attribute(file, h5file, "git_hash");
  info.threads = static_cast<int>(read_scalar_attribute<std::int64_t>(file, h5file, "threads", H5T_NATIVE_INT64));
  info.time = read_scalar_attribute<double>(file, h5file, "time", H5T_NATIVE_DOUBLE);
  info.step = read_scalar_attribute<std::int64_t>(file, h5file, "step", H5T_NATIVE_INT64);
  return info;
}

void load_checkpoint(const fs::path& path, integrator::Simulation& sim) {
  h5::silence_error_stack();
  const std::string file = path.string();
  {
    const CheckpointInfo info = read_checkpoint_info(path);
    if (info.precision != real_name)
      throw std::runtime_error(fmt::format("{}: written in {} precision, this build is {}", file, info.precision,
                                           real_name));
  }
  h5::Handle h5file(H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose, file, "H5Fopen");
  auto& store = sim.store();
  {
    h5::Handle g = open_group(file, h5file, "particles");
    const auto n = read_scalar_attribute<std::int64_t>(file, g, "n_local", H5T_NATIVE_INT64);
    if (n < 0 || n > std::numeric_limits<Index>::max()) throw std::runtime_error(file + ": bad n_local");
    std::vector<char> none(static_cast<std::size_t>(store.n_local()), 0);
    store.compact(none);
    store.append_local(static_cast<Index>(n));
    for (int f = 0; f < particles::field_count; ++f) {
      const FieldInfo& fi = field_table[f];
      const Field field = static_cast<Field>(f);
      if (!(fi.flags & kSavedFields)) continue;
      const bool stored = H5Lexists(g, column_name(fi, 0).c_str(), H5P_DEFAULT) > 0;
      // OUT-only fields are optional (checkpoints before 2026-12-15 lack them): the next force
      // pass recomputes them.
      if (!stored && store.has(field) && !(fi.flags & particles::CKPT)) continue;
      if (stored != store.has(field))
        throw std::runtime_error(fmt::format("{}: field {} is {} in the checkpoint but {} by the scene", file,
                                             fi.name, stored ? "present" : "absent",
                                             store.has(field) ? "allocated" : "not allocated"));
      if (!stored) continue;
      for (int c = 0; c < particles::components(fi.type); ++c) {
        const std::string col = column_name(fi, c);
        auto copy = [&](auto* dst, hid_t type) {
          using T = std::remove_pointer_t<decltype(dst)>;
          const std::vector<T> v = read_array<T>(file, g, col, type);
          if (static_cast<std::int64_t>(v.size()) != n)
            throw std::runtime_error(fmt::format("{}: /particles/{} has {} rows, n_local is {}", file, col, v.size(), n));
          std::copy(v.begin(), v.end(), dst);
        };
        if (fi.type == FieldType::I) copy(store.i32(field), H5T_NATIVE_INT32);
        else if (fi.type == FieldType::L) copy(store.i64(field), H5T_NATIVE_INT64);
        else copy(store.real(field, c), real_type());
      }
    }
  }
  integrator::SavedState st;
  {
    h5::Handle g = open_group(file, h5file, "state");
    GroupReader r(file, g, "/state");
    st.time = r.read_double("time");
    st.dt = r.read_double("dt");
    st.dt_initial = r.read_double("dt_initial");
    st.step = r.read_int64("step");
    st.forces_ready = r.read_int64("forces_ready") != 0;
    st.lists_built = r.read_int64("lists_built") != 0;
    st.budget.initial = r.read_double("budget_initial");
    st.budget.added = r.read_double("budget_added");
    st.budget.removed = r.read_double("budget_removed");
    st.budget.n_added = r.read_int64("budget_n_added");
    st.budget.n_removed = r.read_int64("budget_n_removed");
    st.next_id = r.read_int64("next_id");
    st.next_output = r.read_double("next_output");
    st.snapshots = r.read_int64("snapshots");
  }
  {
    h5::Handle g = open_group(file, h5file, "effects");
    for (const auto& e : sim.effects()) {
      h5::Handle eg = open_group(file, g, std::string(e->name()));
      e->load_state(GroupReader(file, eg, "/effects/" + std::string(e->name())));
    }
  }
  {
    h5::Handle g = open_group(file, h5file, "components");
    for (Checkpointable* c : sim.checkpointables()) {
      h5::Handle cg = open_group(file, g, c->checkpoint_key());
      c->load_state(GroupReader(file, cg, "/components/" + c->checkpoint_key()));
    }
  }
  sim.restore(st);
}

}  // namespace jetsph::io
