/// @file jet_monitor.cpp
/// The [analysis] table and the on-the-fly jet analysis of physics.md §11 (jet_monitor.hpp).
#include "analysis/jet_monitor.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include <fmt/format.h>

#include "core/error.hpp"
#include "geometry/nozzle.hpp"
#include "integrator/simulation.hpp"
#include "particles/particle_store.hpp"
#include "physics/surface_tension/surface_tension.hpp"
#include "physics/vibration/vibration.hpp"
#include "scene/scene.hpp"

namespace jetsph::analysis {

using scene::Range;
constexpr auto kFluid = static_cast<std::int32_t>(Kind::fluid);

double JetSetup::flow_rate() const { return std::numbers::pi * 0.25 * D * D * v_ref; }

JetSetup jet_setup_of(scene::Scene& scene, const integrator::Simulation& sim) {
  JetSetup s;
  const auto& m = sim.model();
  s.dx = m.dx;
  s.rho0 = m.eos.rho0;
  s.mu = m.mu;
  for (const auto& e : sim.effects()) {
    if (const auto* v = dynamic_cast<const physics::Vibration*>(e.get())) {
      s.frequency = v->params().frequency;
      s.amplitude = v->params().amplitude;
    }
    if (const auto* st = dynamic_cast<const physics::SurfaceTension*>(e.get())) s.sigma = st->params().sigma;
  }
  if (const auto noz = geometry::read_nozzle(scene, m.dx)) {
    s.D = noz->D;
    s.v_ref = noz->v_ref;
    s.L_jet = noz->L_jet;
  }
  return s;
}

std::optional<JetAnalysisParams> read_jet_analysis(scene::Scene& scene, const JetSetup& setup, double end_time) {
  auto t = scene.table("analysis", "on-the-fly jet analysis (§11): break-up length, droplets, exit flux, mass budget");
  if (!t.present() && !scene.documenting()) return std::nullopt;
  JetAnalysisParams p;
  const double period = setup.frequency > 0 ? 1.0 / setup.frequency : 0.0;  // 1/F [s]
  const double def_interval = period > 0 ? std::min(period / 20, 5e-6) : 5e-6;
  p.sample_interval = t.get_real("sample_interval", def_interval, "s", Range::positive(),
                                 "physical time between censuses (default min(1/(20 F), 5 µs); ≥ 20 per period "
                                 "required, §11)");
  if (period > 0 && p.sample_interval > period / 20 * (1 + 1e-9))
    t.fail("sample_interval", fmt::format("{:.4g} s gives fewer than 20 samples per vibration period 1/F = {:.4g} s "
                                          "(§11)", p.sample_interval, period));
  const std::string station = t.get_choice("station", "auto", {"auto", "fixed"},
                                           "measuring plane: auto = z_exit − (⟨L_b⟩ + 5 D), or fixed at station_z");
  p.station_auto = station == "auto";
  p.z_exit = t.get_real("z_exit", 0.0, "m", Range{}, "exit plane z0 of L_b and of the exit flux; nozzle component "
                                                     "= the one reaching above it");
  p.station_z = t.get_real("station_z", p.z_exit - 26 * setup.D, "m", Range{},
                           "fixed measuring plane (station = \"fixed\"); default z_exit − 26 D");
  if (!p.station_auto) {
    if (!(p.station_z < p.z_exit)) t.fail("station_z", "the station must lie below the exit plane z_exit");
    if (setup.L_jet > 0 && !(p.station_z > p.z_exit - setup.L_jet))
      t.fail("station_z", fmt::format("the station must lie above the outlet z = {:.4g} m", p.z_exit - setup.L_jet));
  }
  p.station_window = t.get_real("station_window", 3e-4, "s", Range::positive(),
                                "auto station: ⟨L_b⟩ over the samples this long before t_exclude");
  // The keys reference documents the default of the §7.1 geometry (L_jet = 40 D).
  const double L_jet = setup.L_jet > 0 ? setup.L_jet : (scene.documenting() ? 40 * setup.D : 0.0);
  const double def_exclude = (setup.v_ref > 0 ? L_jet / setup.v_ref : 0.0) + 3e-4;
  p.t_exclude = t.get_real("t_exclude", def_exclude, "s", Range::non_negative(),
                           "start-up exclusion: drops detached before it and L_b before it are left out of the "
                           "statistics (default L_jet/v_ref + 0.3 ms, §7.5)");
  if (t.present() && !scene.documenting() && end_time > 0 && p.t_exclude >= end_time && !t.has("t_exclude")) {
    // The default exclusion would leave nothing to measure in a short run: keep it, but say so.
    fmt::print(stderr, "warning: [analysis] t_exclude = {:.4g} s (default) is not before the end time {:.4g} s: "
                       "no drop will be counted\n", p.t_exclude, end_time);
  }
  p.link_factor = t.get_real("link_factor", 1.5, "-", Range::open_closed(0.0, 3.0),
                             "link length ℓ / dx of the connected components (§11; check 1.2 and 2.0)");
  p.n_min = static_cast<Index>(t.get_int("n_min", 20, Range::closed(1, 1e9),
                                         "components with fewer particles are flying particles"));
  p.satellite_diameter = t.get_real("satellite_diameter", 180e-6, "m", Range::positive(),
                                    "drops with D_box below this are satellites (paper: 180 µm)");
  p.use_box_diameter = t.get_choice("diameter", "volume", {"volume", "box"},
                                    "mean droplet diameter from D_V (volume, compares with E37) or D_box "
                                    "(the paper's)") == "box";
  return p;
}

std::optional<JetAnalysisParams> read_jet_analysis(scene::Scene& scene, const integrator::Simulation& sim) {
  return read_jet_analysis(scene, jet_setup_of(scene, sim), sim.run_params().end_time);
}

// ---- files ---------------------------------------------------------------------------------------

struct JetMonitor::Files {
  std::FILE* breakup = nullptr;
  std::FILE* droplets = nullptr;
  std::FILE* flux = nullptr;
  std::FILE* mass = nullptr;
  ~Files() {
    for (std::FILE* f : {breakup, droplets, flux, mass})
      if (f) std::fclose(f);
  }
};

namespace {
std::FILE* open_csv(const std::filesystem::path& path, bool append, const char* header) {
  std::FILE* f = std::fopen(path.c_str(), append ? "a" : "w");
  if (!f) throw RunError(fmt::format("cannot open {} for writing", path.string()));
  if (!append) {
    fmt::print(f, "{}\n", header);
    std::fflush(f);
  }
  return f;
}
}  // namespace

JetMonitor::JetMonitor(const JetAnalysisParams& params, const JetSetup& setup, std::filesystem::path out_dir)
    : p_(params), setup_(setup), dir_(std::move(out_dir)), flux_(params.z_exit, setup.dx, ExitFlux::Params{}) {
  if (!(setup_.dx > 0) || !(p_.sample_interval > 0) || !(setup_.D > 0))
    throw std::invalid_argument("JetMonitor: dx, D and sample_interval must be positive");
}

JetMonitor::~JetMonitor() = default;

void JetMonitor::open_files(bool append) {
  files_.reset();
  if (dir_.empty()) return;
  std::filesystem::create_directories(dir_);
  auto f = std::make_unique<Files>();
  f->breakup = open_csv(dir_ / "breakup.csv", append,
                        "t_s,breakup_length_m,breakup_length_over_D,components,drops,satellites,"
                        "flying_particles,flying_fragments,nozzle_particles");
  f->droplets = open_csv(dir_ / "droplets.csv", append,
                         "serial,t_s,t_cross_s,t_born_s,n,d_v_um,d_box_um,satellite,counted,"
                         "centroid_z_m,v_z_ms,station_z_m");
  f->flux = open_csv(dir_ / "exit_flux.csv", append, "t_s,volume_m3,flux_m3_per_s");
  f->mass = open_csv(dir_ / "mass_budget.csv", append,
                     "t_s,n_fluid,fluid_mass_kg,initial_kg,added_kg,removed_kg,n_added,n_removed,closure_rel");
  files_ = std::move(f);
}

// ---- observer ------------------------------------------------------------------------------------

void JetMonitor::on_start(integrator::Simulation& sim) {
  if (samples_ == 0 || sim.time() >= next_sample_) sample(sim.time(), sim.store(), sim.mass_budget());
}

void JetMonitor::on_step(integrator::Simulation& sim) {
  if (sim.time() >= next_sample_) sample(sim.time(), sim.store(), sim.mass_budget());
}

void JetMonitor::on_end(integrator::Simulation& sim) {
  if (history_.empty() || sim.time() > history_.back().t) sample(sim.time(), sim.store(), sim.mass_budget());
}

const std::vector<DropletTracker::Measurement>& JetMonitor::measurements() const {
  static const std::vector<DropletTracker::Measurement> none;
  return tracker_ ? tracker_->measurements() : none;
}

bool JetMonitor::counted(const DropletTracker::Measurement& m) const {
  return tracker_start_ && m.t_born > *tracker_start_;
}

void JetMonitor::fix_station(double t) {
  const double D = setup_.D;
  if (p_.station_auto) {
    // ⟨L_b⟩ over [t_exclude − window, t] (the samples just before the tracker starts).
    double sum = 0;
    int n = 0;
    for (const auto& s : history_)
      if (s.t >= p_.t_exclude - p_.station_window) {
        sum += s.breakup_length;
        ++n;
      }
    const double mean_lb = n ? sum / n : 0.0;
    double z = p_.z_exit - (mean_lb + 5 * D);  // §11
    if (setup_.L_jet > 0 && z < p_.z_exit - setup_.L_jet + D) {
      z = p_.z_exit - setup_.L_jet + D;
      station_clamped_ = true;
    }
    station_z_ = z;
  } else {
    station_z_ = p_.station_z;
  }
  tracker_start_ = t;
  DropletTracker::Params tp;
  tp.z_station = *station_z_;
  tp.satellite_diameter = p_.satellite_diameter;
  tp.t_exclude = 0;
  tracker_.emplace(tp);
}

void JetMonitor::sample(double t, particles::ParticleStore& store, const physics::MassBudget& budget) {
  if (!history_.empty() && !(t > history_.back().t))
    throw std::invalid_argument("JetMonitor::sample: times must increase");
  if (!files_ && !dir_.empty()) open_files(append_);  // first sample: headers (unless restored)
  const Index n = store.n_local();
  const auto r = store.r(), v = store.v();
  ParticleInput in{r.x, r.y, r.z, store.id(), store.kind(), n, v.x, v.y, v.z};
  DropletParams dp;
  dp.dx = setup_.dx;
  dp.link_factor = p_.link_factor;
  dp.n_min = p_.n_min;
  dp.z_nozzle = p_.z_exit;
  dp.z_exit = p_.z_exit;
  const DropletCensus census = find_droplets(in, dp);

  Sample s;
  s.t = t;
  s.breakup_length = census.breakup_length;
  s.components = static_cast<Index>(census.components.size());
  s.drops = census.n_drops;
  for (const Index k : census.drops())
    if (census.components[static_cast<std::size_t>(k)].d_box < p_.satellite_diameter) ++s.satellites;
  s.flying_particles = census.flying_particles;
  s.flying_fragments = census.flying_fragments;
  s.nozzle_particles = census.nozzle >= 0 ? census.components[static_cast<std::size_t>(census.nozzle)].n : 0;
  // t_b (§11): first sample after t = 0 with a detached drop; it lies in (previous sample, t].
  if (!t_b_ && t > 0 && census.n_drops > 0) {
    t_b_ = t;
    t_b_lower_ = history_.empty() ? 0.0 : history_.back().t;
  }
  history_.push_back(s);

  if (!tracker_ && t >= p_.t_exclude) fix_station(t);
  if (tracker_) tracker_->update(t, census);

  flux_.sample(store, t);
  budget_ = budget;
  double mass = 0;
  Index n_fluid = 0;
  const std::int32_t* kind = store.kind();
  const Real* m = store.m();
  for (Index i = 0; i < n; ++i)
    if (kind[i] == kFluid) {
      mass += m[i];
      ++n_fluid;
    }
  fluid_mass_ = mass;

  if (files_) {
    fmt::print(files_->breakup, "{:.9e},{:.9e},{:.6f},{},{},{},{},{},{}\n", t, s.breakup_length,
               s.breakup_length / setup_.D, s.components, s.drops, s.satellites, s.flying_particles,
               s.flying_fragments, s.nozzle_particles);
    const auto& ms = measurements();
    for (; written_ < ms.size(); ++written_) {
      const auto& q = ms[written_];
      fmt::print(files_->droplets, "{},{:.9e},{:.9e},{:.9e},{},{:.4f},{:.4f},{},{},{:.9e},{:.6g},{:.9e}\n", q.serial,
                 q.t, q.t_cross, q.t_born, q.n, q.d_v * 1e6, q.d_box * 1e6, q.satellite ? 1 : 0, counted(q) ? 1 : 0,
                 q.centroid.z, q.velocity ? q.velocity->z : q.v_z_centroid, *station_z_);
    }
    const auto& vol = flux_.volume();
    const std::size_t k = vol.size();
    const double q = k >= 2 ? (vol[k - 1] - vol[k - 2]) / (flux_.times()[k - 1] - flux_.times()[k - 2]) : 0.0;
    fmt::print(files_->flux, "{:.9e},{:.9e},{:.9e}\n", t, vol.back(), q);
    const double closure =
        budget.initial > 0 ? (budget.initial + budget.added - budget.removed - mass) / budget.initial : 0.0;
    fmt::print(files_->mass, "{:.9e},{},{:.9e},{:.9e},{:.9e},{:.9e},{},{},{:.3e}\n", t, n_fluid, mass,
               budget.initial, budget.added, budget.removed, budget.n_added, budget.n_removed, closure);
    for (std::FILE* f : {files_->breakup, files_->droplets, files_->flux, files_->mass}) std::fflush(f);
  } else {
    written_ = measurements().size();
  }
  ++samples_;
  // Next census one interval after this one (a step overshoots it by < Δt; the spacing stays
  // within Δt of the interval, and dominant_period uses the mean spacing).
  next_sample_ = std::max(next_sample_ + p_.sample_interval, t + 0.5 * p_.sample_interval);
}

JetMonitor::State JetMonitor::state() const {
  State s;
  s.samples = samples_;
  s.next_sample = next_sample_;
  s.history = history_;
  s.t_b = t_b_;
  s.t_b_lower = t_b_lower_;
  s.station_z = station_z_;
  s.station_clamped = station_clamped_;
  s.tracker_start = tracker_start_;
  if (tracker_) s.tracker = tracker_->state();
  s.exit_flux = flux_.state();
  s.measurements_written = written_;
  return s;
}

void JetMonitor::restore(State s) {
  samples_ = s.samples;
  next_sample_ = s.next_sample;
  history_ = std::move(s.history);
  t_b_ = s.t_b;
  t_b_lower_ = s.t_b_lower;
  station_z_ = s.station_z;
  station_clamped_ = s.station_clamped;
  tracker_start_ = s.tracker_start;
  tracker_.reset();
  if (s.tracker) {
    DropletTracker::Params tp;
    tp.z_station = station_z_.value_or(0.0);
    tp.satellite_diameter = p_.satellite_diameter;
    tracker_.emplace(tp, std::move(*s.tracker));
  }
  flux_.restore(s.exit_flux);
  written_ = s.measurements_written;
  append_ = true;
  files_.reset();  // reopened for appending at the next sample
}

}  // namespace jetsph::analysis
