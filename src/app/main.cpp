/// @file main.cpp
/// The jetsph command line (CLI11): run, check, info, keys. Exit codes: 0 success, 1 usage,
/// 2 bad input (file:line: key: message), 3 a run that went bad, 4 any other failure.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <fmt/format.h>
#include <omp.h>

#include "analysis/jet_monitor.hpp"
#include "analysis/summary.hpp"
#include "core/error.hpp"
#include "core/progress.hpp"
#include "integrator/simulation.hpp"
#include "io/snapshot.hpp"
#include "jetsph/build_info.hpp"
#include "particles/field_table.hpp"
#include "physics/effect.hpp"
#include "scene/scene.hpp"

namespace fs = std::filesystem;
using namespace jetsph;

namespace {

std::string simd_arch() {
#if defined(__AVX512F__)
  return "avx512";
#elif defined(__AVX2__)
  return "avx2";
#elif defined(__SSE4_2__)
  return "sse4.2";
#else
  return "scalar";
#endif
}

std::string info_text() {
  return fmt::format(
      "jetsph {} (git {})\n"
      "build       {}, {}\n"
      "precision   {}\n"
      "simd        {} (JETSPH_SIMD_ARCHS={})\n"
      "openmp      {} threads available (spec {})\n"
      "mpi         {} (domain decomposition {})\n"
      "hdf5        {} (parallel build)\n",
      build::version, build::git_hash, build::build_type, build::compiler, real_name, simd_arch(),
      build::simd_archs, omp_get_max_threads(), _OPENMP, build::mpi_version,
#if defined(JETSPH_WITH_MPI)
      "on",
#else
      "off",
#endif
      build::hdf5_version);
}

/// Everything a run reads from the scene, validated; nothing written.
struct Prepared {
  scene::Scene scene;
  io::SnapshotOptions output;
  bool snapshots = true;
  std::unique_ptr<integrator::Simulation> sim;
  analysis::JetSetup jet;                              // the set-up the analysis refers to
  std::optional<analysis::JetAnalysisParams> analysis;  // [analysis], if present
};

/// The [output] table.
void read_output(scene::Scene& scene, io::SnapshotOptions& options, bool& snapshots) {
  auto out = scene.table("output", "snapshots");
  snapshots = out.get_bool("snapshots", true, "write HDF5 snapshots and the XDMF series");
  options.deflate = static_cast<int>(out.get_int("deflate", 0, scene::Range::closed(0, 9),
                                                 "gzip level of the snapshot datasets (0: none)"));
  options.chunk = static_cast<std::size_t>(out.get_int("chunk", 65536, scene::Range::closed(1, 1 << 24),
                                                       "HDF5 chunk length [particles]"));
  std::vector<std::string> names;
  for (const auto& f : particles::field_table) names.emplace_back(f.name);
  options.extra_fields = out.get_string_list("fields", names, "fields written in addition to the OUT-flagged ones");
}

Prepared prepare(const std::string& path, const std::vector<std::string>& overrides) {
  Prepared p{scene::Scene::from_file(path, overrides), {}, true, nullptr, {}, std::nullopt};
  read_output(p.scene, p.output, p.snapshots);
  p.sim = std::make_unique<integrator::Simulation>(p.scene);
  p.jet = analysis::jet_setup_of(p.scene, *p.sim);
  p.analysis = analysis::read_jet_analysis(p.scene, p.jet, p.sim->run_params().end_time);
  p.scene.finish();
  return p;
}

int run_command(const std::string& path, const std::string& out_dir, int threads,
                const std::vector<std::string>& overrides, bool quiet) {
  if (threads > 0) omp_set_num_threads(threads);
  Prepared p = prepare(path, overrides);  // validates everything before anything is written
  auto& sim = *p.sim;
  fmt::print("jetsph {} (git {}), {} precision, {} OpenMP threads\nscene        {}\n{}", build::version,
             build::git_hash, real_name, omp_get_max_threads(), path, sim.describe());
  std::unique_ptr<io::SnapshotWriter> writer;
  if (p.snapshots) {
    writer = std::make_unique<io::SnapshotWriter>(
        fs::path(out_dir), p.output,
        std::map<std::string, std::string>{{"scene_path", path},
                                           {"scene_text", p.scene.text()},
                                           {"git_hash", build::git_hash},
                                           {"version", build::version},
                                           {"build_type", build::build_type},
                                           {"build_info", info_text()}});
    fmt::print("output       {}\n", fs::absolute(out_dir).string());
  }
  std::fflush(stdout);
  // Observers: run statistics for the summary of every run, the jet analysis if [analysis].
  analysis::RunInfo run_info;
  run_info.scene = path;
  run_info.git_hash = build::git_hash;
  run_info.precision = real_name;
  run_info.threads = omp_get_max_threads();
  analysis::RunStats stats(run_info);
  sim.add_observer(&stats);
  std::unique_ptr<analysis::JetMonitor> monitor;
  if (p.analysis) {
    monitor = std::make_unique<analysis::JetMonitor>(*p.analysis, p.jet, fs::path(out_dir));
    sim.add_observer(monitor.get());
  }
  Progress progress(quiet ? nullptr : stderr, sim.run_params().end_time, sim.run_params().progress_interval);
  sim.run(writer.get(), &progress);
  const double wall = progress.elapsed();
  const auto d = sim.diagnostics();
  const auto& mb = sim.mass_budget();
  fmt::print("\nstages ({} steps, {:.3f} s wall, {:.3g} particle-steps/s)\n{}", sim.steps(), wall,
             wall > 0 ? double(sim.steps()) * double(sim.store().n_local()) / wall : 0.0,
             sim.timers().table(wall));
  fmt::print("final        t = {:.6e} s, {} fluid particles, max |v| = {:.4g} m/s, rho in [{:.6g}, {:.6g}]\n",
             sim.time(), d.n_fluid, d.max_speed, d.rho_min, d.rho_max);
  fmt::print("mass budget  initial {:.6e} kg, added {:.3e}, removed {:.3e}, now {:.6e} (closure {:.2e})\n",
             mb.initial, mb.added, mb.removed, d.mass_fluid,
             mb.initial > 0 ? (mb.initial + mb.added - mb.removed - d.mass_fluid) / mb.initial : 0.0);
  const auto summary = analysis::make_summary(stats.info(), monitor.get(), analysis::shared_dir());
  analysis::write_summary(fs::path(out_dir), summary);
  fmt::print("summary      {}\n", (fs::absolute(out_dir) / "summary.md").string());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"jetsph — weakly compressible SPH for vibrated liquid-jet break-up"};
  app.require_subcommand(1);
  app.set_version_flag("--version", fmt::format("jetsph {} (git {})", build::version, build::git_hash));

  std::string scene_path, out_dir = "out";
  std::vector<std::string> overrides;
  int threads = 0;
  bool quiet = false;
  auto* run = app.add_subcommand("run", "run a scene and write its snapshots");
  run->add_option("scene", scene_path, "scene file (TOML), e.g. cases/small/dam_break.toml")->required();
  run->add_option("--out,-o", out_dir, "output directory (created)")->capture_default_str();
  run->add_option("--threads,-t", threads, "OpenMP threads (default: OMP_NUM_THREADS or all cores)");
  run->add_option("--set,-s", overrides, "override a scene value: table.key=value (TOML syntax), repeatable");
  run->add_flag("--quiet,-q", quiet, "no progress line");
  std::string shared;
  run->add_option("--shared", shared, "folder of the paper's reference tables (default $JETSPH_SHARED_DIR, else "
                                      "<source>/../shared)");

  std::vector<std::string> check_paths;
  auto* check = app.add_subcommand("check", "validate scenes (parse, ranges, geometry); writes nothing");
  check->add_option("scenes", check_paths, "scene files")->required();
  check->add_option("--set,-s", overrides, "override a scene value: table.key=value, repeatable");

  app.add_subcommand("info", "version, git hash, SIMD architecture, precision, MPI and HDF5 versions");
  auto* keys = app.add_subcommand("keys", "print every scene key with unit, default and range (markdown)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  if (!shared.empty()) setenv("JETSPH_SHARED_DIR", shared.c_str(), 1);  // read by analysis::shared_dir()
  try {
    if (app.got_subcommand("info")) {
      fmt::print("{}", info_text());
      return 0;
    }
    if (app.got_subcommand(keys)) {
      auto s = scene::Scene::schema_only();
      integrator::Simulation::schema(s);
      analysis::read_jet_analysis(s, analysis::JetSetup{}, 0.0);
      io::SnapshotOptions options;
      bool snapshots = true;
      read_output(s, options, snapshots);
      fmt::print("{}", scene::schema_markdown(s.schema()));
      return 0;
    }
    if (app.got_subcommand(check)) {
      int failed = 0;
      for (const auto& path : check_paths) {
        try {
          Prepared p = prepare(path, overrides);
          fmt::print("{}: ok ({} particles)\n", path, p.sim->store().n_local());
        } catch (const InputError& e) {
          fmt::print(stderr, "{}\n", e.what());
          ++failed;
        }
      }
      return failed ? 2 : 0;
    }
    return run_command(scene_path, out_dir, threads, overrides, quiet);
  } catch (const InputError& e) {
    fmt::print(stderr, "{}\n", e.what());
    return 2;
  } catch (const RunError& e) {
    fmt::print(stderr, "\nrun stopped: {}\n", e.what());
    return 3;
  } catch (const std::exception& e) {
    fmt::print(stderr, "\nerror: {}\n", e.what());
    return 4;
  }
}
