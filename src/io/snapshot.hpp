/// @file snapshot.hpp
/// HDF5 snapshots of the local particles and an XDMF series that opens in ParaView.
///
/// Layout of DIR/snap_NNNNNN.h5:
///   /particles/<field>[_<comp>]   one 1-D dataset per component of every OUT field (and every
///                                 field named in `extra_fields`), chunked, optionally deflated;
///   /particles/position           N x 3 (x, y, z) for XDMF geometry;
///   root attributes: time [s], step, n_particles, scene_path, scene_text, git_hash, version,
///                    precision, build_type, and any `attributes` given to the writer.
/// DIR/series.xmf is rewritten (atomically: temporary file + rename) after each snapshot and
/// lists every snapshot as a temporal collection, each field as an XDMF attribute.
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
  const std::filesystem::path& dir() const { return dir_; }

 private:
  void write_xdmf() const;
  std::filesystem::path dir_;
  SnapshotOptions options_;
  std::map<std::string, std::string> attributes_;
  struct Entry {
    std::string file;
    double time;
    long long n;
    std::vector<std::pair<std::string, int>> fields;  // dataset name, components (1 or 3)
  };
  std::vector<Entry> series_;
};

}  // namespace jetsph::io
