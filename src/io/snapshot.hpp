/// @file snapshot.hpp
/// HDF5 snapshots of the local particles and an XDMF series that opens in ParaView.
///
/// Layout of DIR/snap_NNNNNN.h5 (NNNNNN counts the writes of this writer: 000000, 000001, ...):
///   /particles/<field>     one dataset per OUT field (and per field named in `extra_fields`),
///                          named as in fields.def: scalars (R, I, L) 1-D [N], Vec3 [N x 3],
///                          Sym3 [N x 6] in VTK/XDMF Tensor6 order (xx yy zz xy yz xz); chunked,
///                          optionally shuffled + deflated; attributes unit, description and,
///                          for Vec3/Sym3, components ("x y z" / "xx yy zz xy yz xz");
///   /particles/position    a hard link to /particles/r (N x 3), the XDMF geometry;
///   /xdmf/polyvertex       0..N-1, the XDMF topology's connectivity (int32, int64 past 2^31);
///   root attributes: time [s], step, n_particles, precision, version, git_hash, build_type,
///                    hdf5_version, and every `attributes` entry (scene_path, scene_text, ...;
///                    the caller's value wins over the build's).
/// Only local particles are written (no ghosts, no dummy). Files are written atomically
/// (NAME.tmp, then rename). DIR/series.xmf (XDMF 3) is rewritten the same way after each
/// snapshot and lists every snapshot as a temporal collection, each field as an XDMF attribute.
#pragma once
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "particles/particle_store.hpp"

namespace jetsph::io {

struct SnapshotOptions {
  int deflate = 0;                        // 0 = no compression, 1..9 gzip level
  std::size_t chunk = 65536;              // chunk length in particles
  std::vector<std::string> extra_fields;  // fields written although not flagged OUT
};

class SnapshotWriter {
 public:
  /// Creates `dir` if needed. `attributes` are written to every file (scene text, build info...).
  SnapshotWriter(std::filesystem::path dir, SnapshotOptions options,
                 std::map<std::string, std::string> attributes);
  /// Writes the local particles (ghosts excluded) and updates the XDMF series. Returns the file.
  std::filesystem::path write(particles::ParticleStore& store, double time, long long step);
  /// One file of the same layout at `path`, outside the series (diagnostic snapshot of a blow-up).
  void write_file(particles::ParticleStore& store, double time, long long step,
                  const std::filesystem::path& path);
  /// A restarted run: numbering goes on at `count`; the files snap_000000 .. count-1 found in
  /// dir() are taken back into the series (a new output directory starts the series afresh).
  void resume(std::size_t count);
  const std::filesystem::path& dir() const { return dir_; }

 private:
  struct Entry;
  Entry write_to(particles::ParticleStore& store, double time, long long step, const std::filesystem::path& path);
  void write_xdmf() const;
  std::filesystem::path dir_;
  SnapshotOptions options_;
  std::map<std::string, std::string> attributes_;
  /// One dataset as the XDMF series describes it.
  struct Column {
    std::string name;  // dataset under /particles
    int components;    // 1 (Scalar), 3 (Vector) or 6 (Tensor6)
    bool integer;      // NumberType Int, otherwise Float
    int precision;     // bytes per value
  };
  struct Entry {
    std::string file;
    double time;
    long long n;
    std::vector<Column> fields;  // without the geometry (r)
    int vertex_bytes;            // integer size of /xdmf/polyvertex
  };
  std::vector<Entry> series_;
  std::size_t next_index_ = 0;
};

}  // namespace jetsph::io
