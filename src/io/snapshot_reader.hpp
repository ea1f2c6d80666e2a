/// @file snapshot_reader.hpp
/// Read-only access to a jetsph HDF5 file (snapshot, later checkpoint and regression reference):
/// datasets by path as double or int64 (HDF5 converts the stored type), their shape, stored
/// type and layout (chunking, shuffle, deflate), and scalar attributes. It keeps <hdf5.h> out of
/// its users, so tests and tools need not see HDF5's (and MPI's) include paths.
#pragma once
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace jetsph::io {

/// Element type of a dataset or attribute as stored in the file.
struct StoredType {
  enum class Class { floating, integer, string, other };
  Class cls = Class::other;
  std::size_t bytes = 0;  // size of one value (a variable-length string reports its pointer)
  bool variable_length = false;
  bool operator==(const StoredType&) const = default;
};

/// Storage layout of a dataset.
struct DatasetLayout {
  bool chunked = false;
  std::vector<std::uint64_t> chunk;  // chunk extents, empty unless chunked
  bool shuffle = false;
  int deflate = 0;  // gzip level, 0 = no deflate filter
};

class SnapshotReader {
 public:
  /// Opens `file` read-only; throws std::runtime_error naming the file if that fails.
  explicit SnapshotReader(const std::filesystem::path& file);
  ~SnapshotReader();
  SnapshotReader(const SnapshotReader&) = delete;
  SnapshotReader& operator=(const SnapshotReader&) = delete;

  const std::filesystem::path& file() const { return path_; }

  /// Paths are absolute inside the file: "/particles/rho".
  bool has_dataset(const std::string& path) const;
  /// Names of the datasets directly in `group` (hard links included: "position" and "r").
  std::vector<std::string> datasets(const std::string& group = "/particles") const;
  std::vector<std::uint64_t> shape(const std::string& path) const;
  StoredType type(const std::string& path) const;
  DatasetLayout layout(const std::string& path) const;
  /// All values, row-major, converted by HDF5 (integers to double, float to double, ...).
  std::vector<double> read_double(const std::string& path) const;
  std::vector<std::int64_t> read_int64(const std::string& path) const;

  /// Attributes of `object` ("/" the root group, or a dataset path).
  bool has_attribute(const std::string& name, const std::string& object = "/") const;
  StoredType attribute_type(const std::string& name, const std::string& object = "/") const;
  double attribute_double(const std::string& name, const std::string& object = "/") const;
  std::int64_t attribute_int64(const std::string& name, const std::string& object = "/") const;
  /// A fixed- or variable-length string attribute.
  std::string attribute_string(const std::string& name, const std::string& object = "/") const;

 private:
  std::filesystem::path path_;
  std::int64_t file_ = -1;  // hid_t (int64_t since HDF5 1.10), opaque here to keep hdf5.h out
};

}  // namespace jetsph::io
