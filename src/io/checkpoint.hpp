/// @file checkpoint.hpp
/// Checkpoint / restart: one HDF5 file holds everything a run needs to continue bitwise
/// identically (the same thread count and build; any rank layout when the neighbour rows are
/// summed in id order, decomposition.rows_by_id, which several ranks always do).
///
/// Layout of DIR/ckpt_SSSSSSSSS.h5 (S = step, zero-padded; written as NAME.tmp, then renamed):
///   root attributes  format = "jetsph-checkpoint", format_version, time [s], step, precision,
///                    version, git_hash, threads, ranks (that wrote it), and the writer's
///                    attributes: scene_path,
///                    scene_text (the scene as read), scene_overrides (the --set values, one a
///                    line), so that `jetsph restart FILE` needs nothing else;
///   /particles/<f>   every allocated field flagged CKPT or OUT in fields.def (kSavedFields: what
///                    the run needs to go on, and what a snapshot shows, so that a restart with
///                    no step left writes the final snapshot of the uninterrupted run), one 1-D
///                    dataset per component (r_x r_y r_z, m, kind, ...), native Real / int32 /
///                    int64 (bit-exact); attributes n_local (all rows) and order: "store" (one
///                    rank: the store's order, which a 1-rank restart rebuilds the same lists in)
///                    or "id" (several ranks: ascending id, the same file on any layout);
///   /state           the driver's state (integrator::SavedState): time, dt, dt_initial, step,
///                    forces_ready, lists_built, budget_* (mass budget), next_id, next_output,
///                    snapshots;
///   /effects/<name>  one group per enabled effect, filled by Effect::save_state;
///   /components/<k>  one group per io::Checkpointable registered with the simulation.
/// The Verlet lists are not stored: r_build (CKPT) is the position of the last build, and
/// Simulation::restore rebuilds the same lists from it.
///
/// MPI: every rank calls write() (collective: the file is opened on MPI-IO, every dataset created
/// and written by all ranks). The particle rows go to rank q for ids in [q, q+1)·next_id/P (one
/// Alltoallv per column), sorted there and written at the offset of the ranks before. The other
/// groups are recorded first on every rank (Effect/Checkpointable::save_state may gather: inflow
/// seeds, free-surface hysteresis, run statistics; the jet monitor's state lives on rank 0) and
/// rank 0's values, the global state, are broadcast and written (the mass budget: the sum over
/// ranks). load_checkpoint on P ranks: every rank opens the file read-only, reads rows
/// [q N/P, (q+1) N/P) of /particles and all of the rest; Simulation::restore re-cuts the slabs and
/// migrates, rank 0 takes the budget, the inflow's pending seeds and the particle-step count.
///
/// Only the newest `keep` checkpoints of DIR are kept (older ones are deleted after a new one is
/// in place), so a kill at any moment leaves at least the previous checkpoint intact.
///
/// Test hook (tests/scripts/test_restart.py only): with JETSPH_TEST_CHECKPOINT_SLEEP="N:S" in
/// the environment, the N-th checkpoint write of the process sleeps S seconds half-way through
/// (particles written, file still NAME.tmp), so that a test can SIGKILL the run inside a write.
#pragma once
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace jetsph::integrator {
class Simulation;
}

namespace jetsph::io {

class CheckpointWriter {
 public:
  /// Creates `dir`; removes stale NAME.tmp files of an interrupted write. `attributes` go to the
  /// root of every file (scene_path, scene_text, scene_overrides, ...).
  CheckpointWriter(std::filesystem::path dir, int keep, std::map<std::string, std::string> attributes);
  /// Writes the state of `sim` after its last step; returns the file.
  std::filesystem::path write(const integrator::Simulation& sim);
  const std::filesystem::path& dir() const { return dir_; }
  int writes() const { return writes_; }

 private:
  std::filesystem::path dir_;
  int keep_;
  std::map<std::string, std::string> attributes_;
  int writes_ = 0;
};

/// What a restart needs before it can build the simulation.
struct CheckpointInfo {
  std::string scene_path, scene_text;
  std::vector<std::string> overrides;
  std::string precision, version, git_hash;
  int threads = 0;
  double time = 0;
  long long step = 0;
};
/// Reads the root attributes; throws std::runtime_error for a file that is not a checkpoint.
CheckpointInfo read_checkpoint_info(const std::filesystem::path& file);

/// Loads particles, driver state, effects' and registered components' state into `sim`, which was
/// built from the checkpoint's own scene (read_checkpoint_info). Throws std::runtime_error when
/// the file does not match (precision, fields, effects).
void load_checkpoint(const std::filesystem::path& file, integrator::Simulation& sim);

/// The checkpoints of `dir` (ckpt_*.h5), oldest first.
std::vector<std::filesystem::path> list_checkpoints(const std::filesystem::path& dir);

}  // namespace jetsph::io
