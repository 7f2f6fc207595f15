// `pararom generate CASE.toml`: the runs of a campaign (steady points, forced motions, free
// responses) into one dataset file, with checkpoints, resumption and shards.

#include <fmt/format.h>
#include <fmt/ostream.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <map>
#include <numeric>
#include <optional>
#include <ostream>
#include <sstream>

#include "app/build_info.hpp"
#include "app/campaign_case.hpp"
#include "app/case_file.hpp"
#include "app/commands.hpp"
#include "case_mesh.hpp"
#include "coupling/body_flow.hpp"
#include "coupling/free_pitch.hpp"
#include "datasets/checkpoint.hpp"
#include "datasets/dataset_file.hpp"
#include "dual_time_record.hpp"
#include "dynamics/atmosphere.hpp"
#include "dynamics/equations_of_motion.hpp"
#include "dynamics/harmonic_analysis.hpp"
#include "dynamics/pendulum_equation.hpp"
#include "flow_picture.hpp"
#include "rans/loads.hpp"
#include "rans/steady_solver.hpp"
#include "rans/vtk_output.hpp"
#include "report_tools.hpp"

namespace app {
namespace fs = std::filesystem;
namespace {

using Clock = std::chrono::steady_clock;

constexpr double kDeg = M_PI / 180.0;

// Flow states in checkpoints: one array per conserved variable (and rho nu~).
void put_state(datasets::Checkpoint& c, const std::string& prefix, const rans::FlowState& s) {
  for (int k = 0; k < rans::kFlowVariables; ++k) c.arrays[prefix + std::to_string(k)] = s.q[k];
  if (!s.turbulence.empty()) c.arrays[prefix + "t"] = s.turbulence;
}

rans::FlowState get_state(const datasets::Checkpoint& c, const std::string& prefix, int cells,
                          const fs::path& file) {
  rans::FlowState s;
  for (int k = 0; k < rans::kFlowVariables; ++k) {
    const auto it = c.arrays.find(prefix + std::to_string(k));
    if (it == c.arrays.end() || static_cast<int>(it->second.size()) != cells) {
      throw datasets::FormatError(
          file, "checkpoint does not match the mesh (" + std::to_string(cells) + " cells)");
    }
    s.q[k] = it->second;
  }
  if (const auto it = c.arrays.find(prefix + "t"); it != c.arrays.end()) s.turbulence = it->second;
  return s;
}

double number(const datasets::Checkpoint& c, const std::string& key, const fs::path& file) {
  const auto it = c.numbers.find(key);
  if (it == c.numbers.end()) throw datasets::FormatError(file, "checkpoint lacks " + key);
  return it->second;
}

// Flow snapshots of one run every `every` steps: snapshots/<run>/step-NNNNNN.vtk (the moved mesh
// and its flow, for ParaView), mach-NNNNNN.png (gnuplot, when it is installed) and
// flow.vtk.series, ParaView's time-series file of the snapshots present with their times in
// seconds, rewritten after each one so that it is complete at every moment (a resumed run adds
// to it).
class Snapshots {
 public:
  Snapshots(const fs::path& campaign_dir, const std::string& run_id, int every, double tau_s)
      : folder_(campaign_dir / "snapshots" / run_id),
        run_id_(run_id),
        every_(every),
        tau_s_(tau_s) {}
  bool due(int step) const { return every_ > 0 && step % every_ == 0; }
  const fs::path& folder() const { return folder_; }

  void write(int step, double s, double theta_rad, const rans::Discretisation& disc,
             const rans::FlowState& state, std::ostream& out) {
    fs::create_directories(folder_);
    rans::write_vtk(folder_ / fmt::format("step-{:06d}.vtk", step), disc, state);
    const auto no_picture =
        write_mach_picture(folder_ / fmt::format("mach-{:06d}.png", step), disc, state,
                           fmt::format("{}: t = {:.4f} s (s = {:.2f}), theta = {:+.2f} deg",
                                       run_id_, s * tau_s_, s, theta_rad / kDeg));
    if (no_picture && !warned_) {
      fmt::print(out, "  run {}: snapshots without Mach pictures: {}\n", run_id_, *no_picture);
      warned_ = true;
    }
    // The time series for ParaView (its JSON ".series" file, read by the legacy VTK reader):
    // every snapshot file present, in step order, at its time in seconds.
    std::ostringstream series;
    series << "{\n  \"file-series-version\": \"1.0\",\n  \"files\": [";
    const char* separator = "\n";
    for (int k = 0; k <= step; k += every_) {
      const std::string name = fmt::format("step-{:06d}.vtk", k);
      if (!fs::exists(folder_ / name)) continue;
      // The run's time step is uniform: step k is at s = k * (s / step).
      const double t = step > 0 ? tau_s_ * s * k / step : 0.0;
      series << separator << fmt::format("    {{ \"name\": \"{}\", \"time\": {:.9g} }}", name, t);
      separator = ",\n";
    }
    series << "\n  ]\n}\n";
    const fs::path file = folder_ / "flow.vtk.series";
    const fs::path temporary = file.string() + ".tmp";
    {
      std::ofstream f(temporary);
      f << series.str();
      if (!f) throw std::runtime_error("cannot write " + temporary.string());
    }
    fs::rename(temporary, file);
  }

 private:
  fs::path folder_;
  std::string run_id_;
  int every_;
  double tau_s_;
  bool warned_ = false;
};

// The time series of one run, by name, in the order of the dataset.
struct Recorder {
  std::vector<datasets::Series> series;
  void add(const std::string& name, const std::string& units, double value) {
    for (auto& s : series) {
      if (s.name == name) {
        s.values.push_back(value);
        return;
      }
    }
    series.push_back({name, units, {value}});
  }
  const std::vector<double>& values(const std::string& name) const {
    static const std::vector<double> none;
    for (const auto& s : series) {
      if (s.name == name) return s.values;
    }
    return none;
  }
  void save(datasets::Checkpoint& c) const {
    for (const auto& s : series) {
      c.arrays["series." + s.name] = s.values;
      c.texts["units." + s.name] = s.units;
    }
  }
  void load(const datasets::Checkpoint& c) {
    series.clear();
    for (const auto& [key, values] : c.arrays) {
      if (key.rfind("series.", 0) != 0) continue;
      const std::string name = key.substr(7);
      const auto units = c.texts.find("units." + name);
      series.push_back({name, units != c.texts.end() ? units->second : "", values});
    }
  }
};

class Campaign {
 public:
  Campaign(const CampaignCase& c, const fs::path& output_dir, const std::string& command_line,
           std::ostream& out)
      : c_(c), dir_(output_dir), command_line_(command_line), out_(out) {
    if (c_.atmosphere) atmosphere_.emplace(*c_.atmosphere);
  }

  // Returns 0 when every run of the shard is complete, 1 when some failed.
  int run(int shard, int shards) {
    create_output_folder(dir_ / "checkpoints");
    dataset_ = shards > 1 ? dir_ / fmt::format("dataset-shard-{}-of-{}.h5", shard, shards)
                          : dir_ / "dataset.h5";
    const bool resumed = check_existing_dataset();
    // Shards running at once (MPI ranks, job arrays) each generate their own copy of the mesh
    // (the generator is reproducible: the copies are the same file).
    base_mesh_ = build_case_mesh(
        c_.flow, dir_, mesh_name_, "generate", out_,
        shards > 1 ? fmt::format("mesh-shard-{}-of-{}.msh", shard, shards) : "mesh.msh");
    // The dataset only once the mesh is there: a bad mesh leaves nothing that would block the
    // corrected case's run ("written from a different case file").
    if (!resumed) create_dataset();
    const auto stats = base_mesh_.statistics();
    fmt::print(
        out_,
        "pararom generate: campaign '{}', {} runs{}; mesh {} ({} cells); {} flow at M {:.3f}\n",
        c_.flow.name, c_.runs.size(),
        shards > 1 ? fmt::format(" (shard {} of {})", shard, shards) : "", mesh_name_, stats.cells,
        c_.flow.flow_model, c_.flow.freestream.mach);
    fmt::print(out_, "  writing {}\n", dataset_.string());
    // Eq. (4) from the loads of the step before is stable only above a time step (the canopy's
    // own inflation is an apparent-mass load fed back with a gain ~ 1 / dt^2): on the canopy,
    // dt U/D = 0.1 runs and 0.05 diverges (docs/coupling.md, "Breathing").
    constexpr double kBreathingStep = 0.1;
    if (c_.flexible && c_.flow.unsteady) {
      for (const auto& run : c_.runs) {
        if (run.kind == "steady") continue;
        const double ds = time_step(run);
        if (ds < kBreathingStep) {
          fmt::print(out_,
                     "  warning: run {} breathes (flexible) at dt U/D {:.3g} < {}: the breathing "
                     "diverged at such steps on the canopy (docs/coupling.md)\n",
                     run.id, ds, kBreathingStep);
        }
      }
    }
    out_.flush();
    int failed = 0, done = 0, skipped = 0, index = 0;
    // What is complete already is read once: this process writes the rest itself.
    const datasets::Dataset existing = datasets::read_file(dataset_);
    for (const auto& run : c_.runs) {
      if (index++ % shards != shard) continue;
      if (const auto* r = existing.find(run.id); r && r->status == datasets::RunStatus::complete) {
        fmt::print(out_, "  run {}: complete already, skipped\n", run.id);
        ++skipped;
        continue;
      }
      datasets::RunRecord record = run_one(run);
      if (record.status == datasets::RunStatus::failed)
        ++failed;
      else
        ++done;
      datasets::write_run(dataset_, record);
      if (record.status == datasets::RunStatus::complete) {
        std::error_code ec;
        fs::remove(checkpoint_path(run.id), ec);
      }
    }
    fmt::print(
        out_,
        "pararom generate: {} runs complete, {} skipped (complete before), {} failed; dataset {}\n",
        done, skipped, failed, dataset_.string());
    if (failed > 0) {
      report_failure(out_, fmt::format("pararom generate: {} of the runs failed (their reasons "
                                       "above; recorded in {})",
                                       failed, dataset_.string()));
      return 1;
    }
    return 0;
  }

 private:
  fs::path checkpoint_path(const std::string& id) const {
    return dir_ / "checkpoints" / (id + ".h5");
  }

  // Whether the dataset exists (a resumed campaign); CaseError when another case wrote it.
  bool check_existing_dataset() const {
    if (!fs::exists(dataset_)) return false;
    const auto d = datasets::read_file(dataset_);
    if (d.provenance.case_text != c_.text) {
      throw CaseError(dataset_.string() +
                      " was written from a different case file; remove it or give another "
                      "--output folder");
    }
    return true;
  }

  void create_dataset() {
    datasets::CaseAttributes a;
    a.texts["name"] = c_.flow.name;
    a.texts["flow_model"] = c_.flow.flow_model;
    a.texts["formulation"] = c_.formulation;
    a.texts["coefficient_reference"] =
        "q D per unit span (2D planar RANS), D = reference_length; body axes turn with theta";
    a.texts["time_reference"] = "s = t U / D; t in seconds from diameter_m and speed_m_s";
    a.numbers["mach"] = c_.flow.freestream.mach;
    a.numbers["reynolds_d"] = c_.flow.freestream.reynolds * c_.flow.reference.length;
    a.numbers["gamma"] = c_.flow.freestream.gas.gamma;
    a.numbers["reference_length"] = c_.flow.reference.length;
    a.numbers["canopy_diameter_m"] = c_.diameter_m;
    a.numbers["speed_m_s"] = c_.speed_m_s;
    a.numbers["density_kg_m3"] = c_.density_kg_m3;
    a.numbers["pivot_x"] = c_.pivot_x;
    a.numbers["pivot_y"] = c_.pivot_y;
    a.numbers["riser_length_m"] = c_.riser_length_m;
    a.numbers["canopy_mass_kg"] = c_.canopy_mass_kg;
    a.numbers["payload_mass_kg"] = c_.payload_mass_kg;
    a.numbers["added_mass_kg"] = c_.added_mass_kg;
    a.numbers["gravity_m_s2"] = c_.gravity_m_s2;
    datasets::create_file(dataset_, provenance_of(c_.text, c_.source_name, command_line_), a);
  }

  coupling::BodyFrame frame() const {
    coupling::BodyFrame f;
    f.pivot_x = c_.pivot_x;
    f.pivot_y = c_.pivot_y;
    f.reference_length = c_.flow.reference.length;
    if (c_.flexible) {
      f.breathing.patch = "wall_canopy";  // scaled about the rim centre (the origin)
      f.breathing.outer_radius = 1.0 * c_.flow.reference.length;
      f.breathing.inner_radius = 0.05 * c_.flow.reference.length;
    }
    return f;
  }

  // The run's step in s (its own, or the campaign's) and its dual-time options.
  double time_step(const CampaignRun& run) const {
    return run.time_step_convective > 0.0 ? run.time_step_convective
                                          : c_.flow.unsteady->time_step_convective;
  }
  rans::DualTimeOptions dual_time(const CampaignRun& run) const {
    rans::DualTimeOptions o = c_.flow.unsteady->dual_time;
    o.time_step = time_step(run) * c_.flow.reference.length / c_.flow.freestream.mach;
    return o;
  }

  // Seconds per unit s = t U / D.
  double seconds_per_s() const { return c_.diameter_m / c_.speed_m_s; }

  // The pose a run starts in: at theta, the canopy at the shape of its steady start.
  coupling::BodyPose start_pose(double theta) const { return {theta, 0.0, 0.0, start_scale_}; }

  // The steady flow with the body at theta, cached in checkpoints/steady-<mdeg>.h5 (shared by
  // the runs that start there). A flexible canopy's start is the steady flow on its breathed
  // shape: the steady solve is repeated on the canopy scaled by Eq. (4) from the last solve's
  // c_d until the scale settles (to 1e-4), so that the runs do not start with a sudden
  // inflation (at M 2 the 2D c_d breathes the canopy by 11 %); its cache is steady-<mdeg>-
  // flexible.h5 and holds the scale. Sets start_scale_.
  rans::FlowState steady_start(coupling::BodyFlow& flow, rans::Discretisation& disc, double theta,
                               rans::SteadySummary& summary) {
    const rans::Mesh& mesh = flow.mesh();
    const auto breathe = breathing();
    const fs::path cache = dir_ / "checkpoints" /
                           fmt::format("steady-{}mdeg{}.h5", std::lround(theta / kDeg * 1000),
                                       breathe ? "-flexible" : "");
    start_scale_ = 1.0;
    flow.start(disc.uniform_state(), start_pose(theta));  // places the body
    if (fs::exists(cache)) {
      try {
        const auto cp = datasets::read_checkpoint(cache);
        summary.iterations = static_cast<int>(number(cp, "iterations", cache));
        summary.orders_dropped = number(cp, "orders_dropped", cache);
        summary.message = cp.texts.count("message") ? cp.texts.at("message") : "";
        summary.status = static_cast<rans::SolveStatus>(number(cp, "status", cache));
        if (breathe) start_scale_ = number(cp, "scale", cache);
        return get_state(cp, "q", mesh.cell_count(), cache);
      } catch (const datasets::FormatError& e) {
        fmt::print(out_, "  {} unreadable ({}); computing it again\n", cache.string(), e.what());
      }
    }
    fmt::print(out_, "  steady flow at theta {:.3f} deg ...\n", theta / kDeg);
    out_.flush();
    rans::FlowState state = disc.ramped_state(c_.flow.start_ramp_length * c_.flow.reference.length);
    constexpr int kShapePasses = 5;
    for (int pass = 1;; ++pass) {
      auto last_print = Clock::now();
      summary =
          rans::solve_steady(disc, state, c_.flow.solver, [&](const rans::IterationReport& r) {
            const auto now = Clock::now();
            if (now - last_print >= std::chrono::seconds(5)) {
              last_print = now;
              fmt::print(out_, "    iteration {:5d}/{}  residual {:.3e}  CFL {:.0f}\n", r.iteration,
                         c_.flow.solver.max_iterations, r.residual_rms, r.cfl);
              out_.flush();
            }
          });
      fmt::print(out_,
                 "  steady flow at theta {:.3f} deg{}: {} after {} iterations ({:.2f} orders)\n",
                 theta / kDeg, breathe ? fmt::format(", D/D0 {:.5f}", start_scale_) : std::string(),
                 rans::to_string(summary.status), summary.iterations, summary.orders_dropped);
      if (!breathe || summary.status == rans::SolveStatus::diverged) break;
      flow.start(state, start_pose(theta));
      const double scale = breathe(flow.loads());
      const bool settled = std::abs(scale - start_scale_) < 1e-4;
      if (settled || pass == kShapePasses) {
        if (!settled) {
          fmt::print(out_,
                     "  the breathed shape did not settle in {} passes (D/D0 {:.5f} -> {:.5f}): "
                     "the runs start from the last\n",
                     kShapePasses, start_scale_, scale);
        }
        break;
      }
      start_scale_ = scale;
      flow.start(state, start_pose(theta));  // the canopy at the new shape, the flow as it was
    }
    if (summary.status != rans::SolveStatus::diverged) {
      datasets::Checkpoint cp;
      put_state(cp, "q", state);
      cp.numbers["iterations"] = summary.iterations;
      cp.numbers["orders_dropped"] = summary.orders_dropped;
      cp.numbers["status"] = static_cast<double>(summary.status);
      cp.numbers["scale"] = start_scale_;
      cp.texts["message"] = summary.message;
      datasets::write_checkpoint(cache, cp);
    }
    return state;
  }

  datasets::RunRecord run_one(const CampaignRun& run) {
    datasets::RunRecord record;
    record.id = run.id;
    record.kind = run.kind;
    record.role = run.role;
    record.numbers["theta0_rad"] = run.theta0_rad;
    record.texts["mesh"] = mesh_name_;
    const auto start = Clock::now();
    try {
      rans::Mesh mesh = base_mesh_;
      rans::Discretisation disc(mesh, c_.flow.freestream, c_.flow.spatial);
      fmt::print(out_, "  run {} ({}, {}):\n", run.id, run.kind, run.role);
      out_.flush();
      // One moving body for the whole run: its motion is relative to the mesh as built.
      coupling::BodyFlow flow(mesh, disc, dual_time(run), frame());
      rans::SteadySummary steady;
      rans::FlowState state = steady_start(flow, disc, run.theta0_rad, steady);
      record.texts["start_status"] = rans::to_string(steady.status);
      record.numbers["start_iterations"] = steady.iterations;
      record.numbers["start_orders_dropped"] = steady.orders_dropped;
      if (steady.status == rans::SolveStatus::diverged) {
        record.status = datasets::RunStatus::failed;
        record.failure_message = "the steady start diverged: " + steady.message;
      } else if (run.kind == "steady") {
        steady_record(run, flow, state, record);
      } else {
        unsteady_record(run, flow, disc, state, record);
      }
    } catch (const rans::MeshError& e) {
      record.status = datasets::RunStatus::failed;
      record.failure_message = e.what();
    } catch (const std::invalid_argument& e) {  // e.g. no wall_canopy patch to breathe
      record.status = datasets::RunStatus::failed;
      record.failure_message = e.what();
    }
    record.numbers["wall_time_s"] = std::chrono::duration<double>(Clock::now() - start).count();
    if (record.status == datasets::RunStatus::failed) {
      fmt::print(out_, "  run {} FAILED: {}\n", run.id, record.failure_message);
    }
    return record;
  }

  void steady_record(const CampaignRun& run, coupling::BodyFlow& flow, const rans::FlowState& state,
                     datasets::RunRecord& record) {
    flow.start(state, start_pose(run.theta0_rad));
    const auto loads = flow.loads();
    record.status = datasets::RunStatus::complete;
    record.numbers["c_a"] = loads.c_a;
    record.numbers["c_n"] = loads.c_n;
    record.numbers["c_m"] = loads.c_m;
    record.numbers["c_d"] = loads.c_d;
    record.numbers["c_l"] = loads.c_l;
    record.series = {{"theta", "rad", {run.theta0_rad}}, {"c_a", "1", {loads.c_a}},
                     {"c_n", "1", {loads.c_n}},          {"c_m", "1", {loads.c_m}},
                     {"c_d", "1", {loads.c_d}},          {"c_l", "1", {loads.c_l}}};
    fmt::print(out_, "  run {}: theta {:.3f} deg  c_a {:+.5f}  c_n {:+.5f}  c_m {:+.5f}\n", run.id,
               run.theta0_rad / kDeg, loads.c_a, loads.c_n, loads.c_m);
  }

  coupling::PitchEquation pitch_equation(const CampaignRun& run,
                                         datasets::RunRecord& record) const {
    coupling::PitchEquation e = pitch_dynamics(run, record);
    e.breathing = breathing();
    return e;
  }

  // Distance travelled along the descent since the release (m): the mesh frame's U0 t less the
  // mass centre's falling back in it.
  double descent(const coupling::PitchState& st, double s, double tau) const {
    return c_.speed_m_s * s * tau - st.x * c_.diameter_m / c_.flow.reference.length;
  }

  // The far field of a trajectory run takes the atmosphere's density and pressure at the
  // system's altitude (relative to the release's, in the solver's units); its velocity stays the
  // initial free stream's, the system's own deceleration being the mesh's motion.
  void follow_atmosphere(rans::Discretisation& disc, const coupling::FreePitch& pitch, double s,
                         double tau) const {
    const double x = descent(pitch.state(), s, tau);
    const auto air = atmosphere_->at(c_.altitude_m - x);
    const auto release = atmosphere_->at(c_.altitude_m);
    rans::Primitive w = disc.freestream();
    w.rho *= air.density_kg_m3 / release.density_kg_m3;
    w.p *= air.pressure_pa / release.pressure_pa;
    disc.set_farfield_state([w](double, double) { return w; });
  }

  // Eqs. (2)-(3) in the mesh frame moving with the initial velocity
  // (coupling::TranslationEquation): paper formulation m_s X'' = F_x - m_t g, consistent m_t X'' =
  // F_x - m_s g, in mesh units and s.
  coupling::TranslationEquation translation_equation(const CampaignRun& run,
                                                     datasets::RunRecord& record) const {
    coupling::TranslationEquation t;
    if (!run.translation) return t;
    t.enabled = true;
    dynamics::MassProperties masses;
    masses.canopy_kg = c_.canopy_mass_kg;
    masses.payload_kg = c_.payload_mass_kg;
    masses.added_kg = c_.added_mass_kg;
    const bool paper = c_.formulation == "paper";
    const auto scales = dynamics::translation_scales(
        paper ? dynamics::Formulation::paper : dynamics::Formulation::consistent, masses,
        c_.flow.reference.length, c_.diameter_m, c_.speed_m_s, c_.density_kg_m3, c_.gravity_m_s2);
    t.force_per_coefficient = scales.force_per_coefficient;
    t.gravity = scales.gravity;
    record.texts["translation"] = paper ? "Eqs. (2)-(3) as printed (m_s X'' = F_x - m_t g)"
                                        : "consistent (m_t X'' = F_x - m_s g)";
    return t;
  }

  // Eq. (4), D / D_0 = 1 + q c_d D (1 - nu) / (4 E t), with the 2D drag coefficient: on q D per
  // unit span it is the mean pressure difference across the cross-section over q, which is what
  // the membrane formula needs. Empty for a rigid canopy.
  std::function<double(const coupling::BodyLoads&)> breathing() const {
    if (!c_.flexible) return {};
    const double q = 0.5 * c_.density_kg_m3 * c_.speed_m_s * c_.speed_m_s;
    const double factor = q * c_.diameter_m * (1.0 - c_.poisson_ratio) /
                          (4.0 * c_.fabric_modulus_pa * c_.fabric_thickness_m);
    return [factor](const coupling::BodyLoads& loads) { return 1.0 + factor * loads.c_d; };
  }

  coupling::PitchEquation pitch_dynamics(const CampaignRun& run,
                                         datasets::RunRecord& record) const {
    if (run.equation == "eq5") {
      record.numbers["a1"] = run.a1;
      record.numbers["a2"] = run.a2;
      record.numbers["a3"] = run.a3;
      return coupling::equation5(run.a1, run.a2, run.a3);
    }
    // The paper's Eq. (1) in s: theta_ss = (D/U)^2 (-k theta - c theta_t + F_N / (L (m_a + m_c)))
    // with F_N = c_n q S, S = pi D^2 / 4: the 2D coefficient applied as the canopy's.
    dynamics::MassProperties masses;
    masses.canopy_kg = c_.canopy_mass_kg;
    masses.payload_kg = c_.payload_mass_kg;
    masses.added_kg = c_.added_mass_kg;
    const auto formulation = c_.formulation == "paper" ? dynamics::Formulation::paper
                                                       : dynamics::Formulation::consistent;
    const auto eq = dynamics::pendulum_equation(formulation, masses, c_.riser_length_m,
                                                c_.gravity_m_s2, c_.damping);
    const double tau = seconds_per_s();
    const double q = 0.5 * c_.density_kg_m3 * c_.speed_m_s * c_.speed_m_s;
    const double area = M_PI * c_.diameter_m * c_.diameter_m / 4.0;
    coupling::PitchEquation e;
    e.damping = eq.damping_per_s * tau;
    e.stiffness = eq.stiffness_per_s2 * tau * tau;
    e.forcing = [eq, tau, q, area](double theta, const coupling::BodyLoads& loads) {
      return tau * tau * eq.generalized_force(theta, loads.c_n * q * area);
    };
    record.numbers["stiffness_per_s2"] = eq.stiffness_per_s2;
    record.numbers["damping_per_s"] = eq.damping_per_s;
    record.texts["equation"] = "pendulum (Eq. 1, " + c_.formulation + "), F_N = c_n q pi D^2 / 4";
    return e;
  }

  void unsteady_record(const CampaignRun& run, coupling::BodyFlow& flow, rans::Discretisation& disc,
                       const rans::FlowState& start_state, datasets::RunRecord& record) {
    const auto& u = *c_.flow.unsteady;
    const rans::Mesh& mesh = flow.mesh();
    const double ds = time_step(run);  // in s = t U / D (D = reference_length)
    const int steps = static_cast<int>(std::ceil(run.duration / ds - 1e-9));
    const double tau = seconds_per_s();
    record.numbers["time_step_convective"] = ds;
    record.numbers["time_step_s"] = ds * tau;
    record.numbers["sub_iterations"] = u.dual_time.sub_iterations;
    record_inner_iterations(u.dual_time, record);
    record.numbers["duration_convective"] = steps * ds;
    record.numbers["mach"] = c_.flow.freestream.mach;
    std::unique_ptr<coupling::FreePitch> pitch;
    record.texts["canopy"] = c_.flexible ? "flexible (Eq. 4, volume kept)" : "rigid";
    if (run.kind == "forced") {
      record.texts["motion"] = run.motion.describe();
      record.texts["motion_kind"] = dynamics::to_string(run.motion.kind);
      record.numbers["amplitude_rad"] = run.motion.amplitude_rad;
      record.numbers["reduced_frequency"] = run.motion.reduced_frequency;
      record.numbers["start_time_convective"] = run.motion.start_time;
    } else {
      record.texts["coupling"] = run.coupling == coupling::Coupling::strong ? "strong" : "loose";
      if (run.coupling == coupling::Coupling::strong) {
        record.texts["coupling_relaxation"] =
            run.relaxation == coupling::Relaxation::aitken ? "aitken" : "none";
      }
      record.numbers["rate0"] = run.rate0;
      record.texts["equation"] = run.equation;
    }
    const coupling::PitchEquation equation =
        run.kind == "free" ? pitch_equation(run, record) : coupling::PitchEquation{};
    Recorder rec;
    int first_step = 1;
    const fs::path cp_file = checkpoint_path(run.id);
    auto record_sample = [&](double s, double theta, double rate, double acc,
                             const coupling::BodyLoads& loads, const rans::StepReport* step,
                             double coupling_change) {
      coupling::BodyLoads l = loads;
      if (run.translation && pitch) {
        // The trajectory in the paper's terms: x along the descent from the release, z across
        // (mesh y); speed, Mach and q relative to the air; coefficients on the current q.
        const auto& st = pitch->state();
        const double to_m = c_.diameter_m / c_.flow.reference.length;
        const double x_dot = c_.speed_m_s * (1.0 - st.x_rate / c_.flow.reference.length);
        const double z_dot = c_.speed_m_s * st.y_rate / c_.flow.reference.length;
        const double speed = std::hypot(x_dot, z_dot);
        const double x = descent(st, s, tau);
        // The air where the system is: the release's, or the atmosphere's at the altitude.
        double density = c_.density_kg_m3, sound = c_.speed_m_s / c_.flow.freestream.mach;
        if (atmosphere_) {
          const auto air = atmosphere_->at(c_.altitude_m - x);
          density = air.density_kg_m3;
          sound = air.speed_of_sound_m_s;
          rec.add("altitude", "m", c_.altitude_m - x);
        }
        rec.add("x", "m", x);
        rec.add("z", "m", st.y * to_m);
        rec.add("x_dot", "m/s", x_dot);
        rec.add("z_dot", "m/s", z_dot);
        rec.add("speed", "m/s", speed);
        rec.add("mach", "1", speed / sound);
        rec.add("q", "Pa", 0.5 * density * speed * speed);
        const double to_current_q =
            c_.density_kg_m3 * c_.speed_m_s * c_.speed_m_s / (density * speed * speed);
        for (double* c : {&l.c_a, &l.c_n, &l.c_m, &l.c_d, &l.c_l, &l.c_x, &l.c_y}) {
          *c *= to_current_q;
        }
      }
      rec.add("t", "s", s * tau);
      rec.add("s", "1 (t U / D)", s);
      rec.add("theta", "rad", theta);
      rec.add("theta_dot", "rad/s", rate / tau);
      rec.add("theta_ddot", "rad/s^2", acc / (tau * tau));
      rec.add("c_a", "1", l.c_a);
      rec.add("c_n", "1", l.c_n);
      rec.add("c_m", "1", l.c_m);
      rec.add("c_d", "1", l.c_d);
      rec.add("c_l", "1", l.c_l);
      rec.add("diameter", "m", flow.pose().scale * c_.diameter_m);
      rec.add("sub_iterations", "1", step ? step->sub_iterations : 0);
      rec.add("sub_iteration_drop", "decades", step ? step->drop() : 0.0);
      rec.add("cut_cells", "1", step ? step->cut_cells : 0);
      rec.add("newton_fallbacks", "1", step ? step->newton_fallbacks : 0);
      if (disc.turbulent()) {
        rec.add("turbulence_sub_iteration_drop", "decades", step ? step->turbulence_drop() : 0.0);
      }
      if (run.kind == "free") rec.add("coupling_change", "rad", coupling_change);
    };
    if (fs::exists(cp_file)) {
      const auto cp = datasets::read_checkpoint(cp_file);
      const int cells = mesh.cell_count();
      coupling::BodyPose pose{number(cp, "theta", cp_file), number(cp, "shift_x", cp_file),
                              number(cp, "shift_y", cp_file), number(cp, "scale", cp_file)};
      const int done = static_cast<int>(number(cp, "steps", cp_file));
      flow.restart(get_state(cp, "q", cells, cp_file), get_state(cp, "p", cells, cp_file), pose,
                   cp.arrays.at("previous_x"), cp.arrays.at("previous_y"),
                   number(cp, "time", cp_file), done);
      rec.load(cp);
      if (run.kind == "free") {
        pitch = std::make_unique<coupling::FreePitch>(
            flow, equation, run.coupling, ds, translation_equation(run, record), run.relaxation);
        coupling::PitchState st;
        st.s = number(cp, "s", cp_file);
        st.theta_rad = pose.theta_rad;
        st.rate = number(cp, "rate", cp_file);
        st.acceleration = number(cp, "acceleration", cp_file);
        st.x = number(cp, "x", cp_file);
        st.y = number(cp, "y", cp_file);
        st.x_rate = number(cp, "x_rate", cp_file);
        st.y_rate = number(cp, "y_rate", cp_file);
        st.x_acceleration = number(cp, "x_acceleration", cp_file);
        st.y_acceleration = number(cp, "y_acceleration", cp_file);
        pitch->restore(
            st, {number(cp, "c_a", cp_file), number(cp, "c_n", cp_file), number(cp, "c_m", cp_file),
                 number(cp, "c_d", cp_file), number(cp, "c_l", cp_file), number(cp, "c_x", cp_file),
                 number(cp, "c_y", cp_file)});
      }
      first_step = done + 1;
      fmt::print(out_, "  run {}: resumed from its checkpoint after step {} of {}\n", run.id, done,
                 steps);
    } else {
      flow.start(start_state, start_pose(run.theta0_rad));
      const auto l0 = flow.loads();
      if (run.kind == "free") {
        pitch = std::make_unique<coupling::FreePitch>(
            flow, equation, run.coupling, ds, translation_equation(run, record), run.relaxation);
        pitch->start(run.theta0_rad, run.rate0);
        const auto& st = pitch->state();
        record_sample(0.0, st.theta_rad, st.rate, st.acceleration, l0, nullptr, 0.0);
      } else {
        const auto v = run.motion.at(0.0);
        record_sample(0.0, v.theta, v.rate, v.acceleration, l0, nullptr, 0.0);
      }
    }
    auto save_checkpoint = [&](int step) {
      datasets::Checkpoint cp;
      put_state(cp, "q", flow.integrator().state());
      put_state(cp, "p", flow.integrator().previous_state());
      cp.arrays["previous_x"] = flow.integrator().previous_node_x();
      cp.arrays["previous_y"] = flow.integrator().previous_node_y();
      cp.numbers["steps"] = step;
      cp.numbers["time"] = flow.integrator().time();
      cp.numbers["theta"] = flow.pose().theta_rad;
      cp.numbers["shift_x"] = flow.pose().shift_x;
      cp.numbers["shift_y"] = flow.pose().shift_y;
      cp.numbers["scale"] = flow.pose().scale;
      if (pitch) {
        const auto& st = pitch->state();
        cp.numbers["s"] = st.s;
        cp.numbers["rate"] = st.rate;
        cp.numbers["acceleration"] = st.acceleration;
        const auto& l = pitch->loads();
        cp.numbers["c_a"] = l.c_a;
        cp.numbers["c_n"] = l.c_n;
        cp.numbers["c_m"] = l.c_m;
        cp.numbers["c_d"] = l.c_d;
        cp.numbers["c_l"] = l.c_l;
        cp.numbers["c_x"] = l.c_x;
        cp.numbers["c_y"] = l.c_y;
        cp.numbers["x"] = st.x;
        cp.numbers["y"] = st.y;
        cp.numbers["x_rate"] = st.x_rate;
        cp.numbers["y_rate"] = st.y_rate;
        cp.numbers["x_acceleration"] = st.x_acceleration;
        cp.numbers["y_acceleration"] = st.y_acceleration;
      }
      rec.save(cp);
      cp.texts["run"] = run.id;
      datasets::write_checkpoint(cp_file, cp);
      // Test hook: die like a killed process after this many checkpoints (the CLI test of
      // resumption); nothing is flushed or cleaned up.
      static int written = 0;
      if (const char* kill = std::getenv("PARAROM_TEST_KILL_AFTER_CHECKPOINTS");
          kill != nullptr && ++written >= std::atoi(kill)) {
        std::_Exit(137);
      }
    };
    const auto breathe = breathing();
    coupling::BodyLoads last_loads = flow.loads();
    Snapshots snapshots(dir_, run.id, run.snapshot_every, tau);
    if (first_step == 1 && snapshots.due(0)) {
      snapshots.write(0, 0.0, rec.values("theta").back(), disc, flow.integrator().state(), out_);
    }
    const auto begin = Clock::now();
    auto last_print = begin;
    std::string failure;
    // One step, forced or free: a pose or a moved mesh that cannot be used (a coupling iteration
    // that drives the pose to NaN, an inverted mesh) ends the run as failed with its history so
    // far, like a flow that fails. False when it did.
    const auto stepped = [&failure](int i, auto&& take_step, auto& result) {
      try {
        result = take_step();
        return true;
      } catch (const rans::MeshError& e) {
        failure = fmt::format("step {}: {}", i, e.what());
        return false;
      }
    };
    for (int i = first_step; i <= steps; ++i) {
      const double s = i * ds;
      if (run.kind == "forced") {
        const auto v = run.motion.at(s);
        coupling::BodyPose pose{v.theta};
        // A flexible canopy breathes with the loads of the step before (the motion is given).
        if (breathe) pose.scale = breathe(last_loads);
        rans::StepReport step;
        if (!stepped(
                i, [&] { return flow.step_to(pose); }, step))
          break;
        if (!step.admissible) {
          failure = step.message;
          break;
        }
        last_loads = flow.loads();
        record_sample(s, v.theta, v.rate, v.acceleration, last_loads, &step, 0.0);
      } else {
        if (run.translation && atmosphere_) follow_atmosphere(disc, *pitch, s - ds, tau);
        coupling::FreeStep step;
        if (!stepped(
                i, [&] { return pitch->step(); }, step))
          break;
        if (!step.flow.admissible) {
          failure = step.flow.message;
          break;
        }
        const auto& st = step.structure;
        if (!std::isfinite(st.theta_rad) || std::abs(st.theta_rad) > 80.0 * kDeg) {
          failure = fmt::format("theta reached {:.1f} deg at step {} (the response diverges)",
                                st.theta_rad / kDeg, i);
          record_sample(s, st.theta_rad, st.rate, st.acceleration, step.loads, &step.flow,
                        step.coupling_change_rad);
          break;
        }
        record_sample(s, st.theta_rad, st.rate, st.acceleration, step.loads, &step.flow,
                      step.coupling_change_rad);
      }
      // The snapshot before the checkpoint: a run killed in between writes it again on resuming.
      if (snapshots.due(i)) {
        snapshots.write(i, s, rec.values("theta").back(), disc, flow.integrator().state(), out_);
      }
      if (i % c_.checkpoint_every == 0 && i < steps) save_checkpoint(i);
      const auto now = Clock::now();
      if (i == first_step || i == steps || now - last_print >= std::chrono::seconds(2)) {
        last_print = now;
        const double elapsed = std::chrono::duration<double>(now - begin).count();
        const int done = i - first_step + 1;
        fmt::print(out_,
                   "  run {}: step {:5d}/{}  s {:8.3f}  theta {:+7.3f} deg  c_n {:+.5f}  c_a "
                   "{:+.5f}  sub-its {:2d}  ETA {:.0f} s\n",
                   run.id, i, steps, s, rec.values("theta").back() / kDeg, rec.values("c_n").back(),
                   rec.values("c_a").back(), static_cast<int>(rec.values("sub_iterations").back()),
                   elapsed / done * (steps - i));
        out_.flush();
      }
    }
    record.series = rec.series;
    record.numbers["steps"] = static_cast<double>(rec.values("s").size() - 1);
    if (!failure.empty()) {
      record.status = datasets::RunStatus::failed;
      record.failure_message = failure;
      const fs::path last = dir_ / (run.id + "-last.vtk");
      rans::write_vtk(last, disc, flow.integrator().state());
      fmt::print(out_, "  run {}: last good state in {}\n", run.id, last.string());
      return;
    }
    record.status = datasets::RunStatus::complete;
    if (run.snapshot_every > 0) {
      fmt::print(out_,
                 "  run {}: flow snapshots every {} steps in {} (open flow.vtk.series in "
                 "ParaView)\n",
                 run.id, run.snapshot_every, snapshots.folder().string());
    }
    if (run.kind == "forced" && run.motion.kind == dynamics::MotionKind::sinusoid) {
      try {
        const auto r = dynamics::analyse_forced_sinusoid(
            rec.values("s"), rec.values("theta"), rec.values("c_n"), run.motion.reduced_frequency,
            run.motion.start_time, 1.0);
        record.numbers["harmonic.cycles"] = r.cycles;
        record.numbers["harmonic.c_n_in_phase_per_rad"] = r.in_phase_per_rad;
        record.numbers["harmonic.c_n_out_of_phase_per_rad"] = r.out_of_phase_per_rad;
        record.numbers["harmonic.c_n_phase_lead_deg"] = r.phase_lead_deg;
        record.numbers["harmonic.c_n_restoring_phase_lead_deg"] = r.restoring_phase_lead_deg;
        record.numbers["harmonic.a1_convective"] = r.a1;
        record.numbers["harmonic.a2_convective"] = r.a2;
        record.numbers["harmonic.a1_per_s"] = r.a1 / tau;
        record.numbers["harmonic.a2_per_s2"] = r.a2 / (tau * tau);
        // How periodic the response is: A1 from each whole cycle alone.
        record.numbers["harmonic.a1_cycle_min_convective"] = r.cycle_a1_min();
        record.numbers["harmonic.a1_cycle_max_convective"] = r.cycle_a1_max();
        fmt::print(out_,
                   "  run {}: first harmonic over {} cycles: c_n {:+.4f} per rad in phase, "
                   "{:+.4f} out of phase; lead on theta {:+.2f} deg (on -theta {:+.2f} deg); "
                   "Eq. (5) A1 {:.5g} (single cycles {:.5g} to {:.5g}), A2 {:.5g} per unit s "
                   "(A3 = 1)\n",
                   run.id, r.cycles, r.in_phase_per_rad, r.out_of_phase_per_rad, r.phase_lead_deg,
                   r.restoring_phase_lead_deg, r.a1, r.cycle_a1_min(), r.cycle_a1_max(), r.a2);
      } catch (const std::invalid_argument& e) {
        fmt::print(out_, "  run {}: no harmonic analysis ({})\n", run.id, e.what());
      }
    }
    if (run.kind == "free") {
      try {
        // About the response's own equilibrium: a wake with a steady side force at theta = 0
        // makes the run settle about an offset.
        const auto r =
            dynamics::analyse_free_response_about_equilibrium(rec.values("s"), rec.values("theta"));
        record.numbers["response.equilibrium_rad"] = r.equilibrium;
        record.numbers["response.period_convective"] = r.period;
        record.numbers["response.period_s"] = r.period * tau;
        record.numbers["response.growth_per_cycle"] = r.growth_per_cycle;
        record.numbers["response.damping_ratio"] = r.damping_ratio;
        record.numbers["response.half_cycles"] = r.half_cycles;
        const std::string verdict =
            dynamics::to_string(dynamics::stability_of(r.growth_per_cycle, 0.02));
        record.texts["response.verdict"] = verdict;
        fmt::print(out_,
                   "  run {}: free response over {} half cycles about {:+.3f} deg: period {:.4g} "
                   "(t U / D; {:.4g} s), peaks x {:.4f} per cycle (damping ratio {:+.4f}): {}\n",
                   run.id, r.half_cycles, r.equilibrium / kDeg, r.period, r.period * tau,
                   r.growth_per_cycle, r.damping_ratio, verdict);
      } catch (const std::invalid_argument& e) {
        fmt::print(out_, "  run {}: no free-response analysis ({})\n", run.id, e.what());
      }
    }
    // Mean drop per step (the first sample is the start, not a step).
    const auto mean_over_steps = [&rec](const std::string& name) {
      const auto& v = rec.values(name);
      double mean = 0.0;
      for (size_t i = 1; i < v.size(); ++i) mean += v[i] / static_cast<double>(v.size() - 1);
      return mean;
    };
    const double mean_drop = mean_over_steps("sub_iteration_drop");
    record.numbers["sub_iteration_drop.mean"] = mean_drop;
    std::string turbulence;
    if (disc.turbulent()) {
      const double t_mean = mean_over_steps("turbulence_sub_iteration_drop");
      record.numbers["turbulence_sub_iteration_drop.mean"] = t_mean;
      turbulence = fmt::format(" (the turbulence model's {:.2f})", t_mean);
    }
    const auto& cuts = rec.values("cut_cells");
    const double cut_total = std::accumulate(cuts.begin(), cuts.end(), 0.0);
    std::string cut_note =
        cut_total > 0.0 ? fmt::format("; {:.0f} cell updates shortened for positivity", cut_total)
                        : std::string();
    record.numbers["cut_cells.total"] = cut_total;
    const auto& fallbacks = rec.values("newton_fallbacks");
    const double fallback_total = std::accumulate(fallbacks.begin(), fallbacks.end(), 0.0);
    record.numbers["newton_fallbacks.total"] = fallback_total;
    if (fallback_total > 0.0) {
      cut_note +=
          fmt::format("; {:.0f} sub-iterations fell back to defect correction", fallback_total);
    }
    fmt::print(out_,
               "  run {}: complete, {} steps, R* fell {:.2f} decades per step on average{}{}\n",
               run.id, steps, mean_drop, turbulence, cut_note);
  }

  const CampaignCase& c_;
  fs::path dir_;
  std::string command_line_;
  std::ostream& out_;
  fs::path dataset_;
  std::optional<dynamics::Atmosphere> atmosphere_;
  rans::Mesh base_mesh_;
  std::string mesh_name_;
  double start_scale_ = 1.0;  ///< D / D_0 of the current run's steady start (steady_start)
};

}  // namespace

int run_generate(const fs::path& case_file, const fs::path& output_dir_arg,
                 const std::string& command_line, int shard, int shards, std::ostream& out) {
  const CampaignCase c = load_campaign_case(case_file);
  if (shards < 1 || shard < 0 || shard >= shards) {
    throw CaseError(fmt::format("--shard {}/{}: give i/N with 0 <= i < N", shard, shards));
  }
  const fs::path dir = output_dir_arg.empty() ? fs::path("out") / c.flow.name : output_dir_arg;
  Campaign campaign(c, dir, command_line, out);
  return campaign.run(shard, shards);
}

namespace {

// Checks the shards and writes their runs into `output` (which must not exist).
size_t merge_shards(const fs::path& output, const std::vector<fs::path>& shards);

}  // namespace

int run_merge(const fs::path& output, const std::vector<fs::path>& shards, std::ostream& out) {
  if (shards.empty()) throw CaseError("merge: no shard files given");
  if (fs::exists(output)) {
    throw CaseError(output.string() + " exists already; merge writes a new file");
  }
  for (size_t i = 0; i < shards.size(); ++i) {
    for (size_t j = 0; j < i; ++j) {
      std::error_code ignored;
      if (shards[i] == shards[j] || fs::equivalent(shards[i], shards[j], ignored)) {
        throw CaseError("merge: " + shards[i].string() + " is given twice");
      }
    }
  }
  const size_t runs = merge_shards(output, shards);
  fmt::print(out, "pararom merge: {} runs from {} shards into {}\n", runs, shards.size(),
             output.string());
  return 0;
}

int run_generate_ranks(const fs::path& case_file, const fs::path& output_dir_arg,
                       const std::string& command_line, int rank, int ranks,
                       const std::function<void()>& barrier, std::ostream& out) {
  const CampaignCase c = load_campaign_case(case_file);
  const fs::path dir = output_dir_arg.empty() ? fs::path("out") / c.flow.name : output_dir_arg;
  int code = 1;
  std::string failure;
  try {
    std::ostringstream log;  // ranks other than 0 report only their summary line
    Campaign campaign(c, dir, command_line, rank == 0 ? out : log);
    code = campaign.run(rank, ranks);
    if (rank != 0) {
      const std::string text = log.str();
      const auto last = text.rfind("pararom generate:");
      fmt::print(out, "rank {}: {}", rank, last == std::string::npos ? text : text.substr(last));
    }
  } catch (const std::exception& e) {
    failure = e.what();
  }
  barrier();  // every rank's shard is written (or failed)
  if (!failure.empty()) throw CaseError("rank " + std::to_string(rank) + ": " + failure);
  if (rank != 0) return code;
  std::vector<fs::path> shards;
  for (int r = 0; r < ranks; ++r) {
    shards.push_back(dir / fmt::format("dataset-shard-{}-of-{}.h5", r, ranks));
  }
  const fs::path merged = dir / "dataset.h5";
  const fs::path tmp = dir / "dataset.h5.merging";
  std::error_code ec;
  fs::remove(tmp, ec);
  try {
    const size_t runs = merge_shards(tmp, shards);
    fs::rename(tmp, merged);
    fmt::print(out, "pararom generate: {} ranks; {} runs merged into {}\n", ranks, runs,
               merged.string());
  } catch (const CaseError& e) {
    fs::remove(tmp, ec);
    fmt::print(out, "pararom generate: the shards were not merged ({}); they stay in {}\n",
               e.what(), dir.string());
    return 1;
  }
  return code;
}

namespace {

size_t merge_shards(const fs::path& output, const std::vector<fs::path>& shards) {
  std::vector<datasets::Dataset> parts;
  for (const auto& file : shards) parts.push_back(datasets::read_file(file));
  const auto& first = parts.front();
  std::map<std::string, fs::path> seen;
  for (size_t i = 0; i < parts.size(); ++i) {
    if (parts[i].provenance.case_text != first.provenance.case_text) {
      throw CaseError(shards[i].string() + " comes from a different case file than " +
                      shards.front().string());
    }
    for (const auto& run : parts[i].runs) {
      if (const auto [it, inserted] = seen.emplace(run.id, shards[i]); !inserted) {
        throw CaseError("run " + run.id + " is in both " + it->second.string() + " and " +
                        shards[i].string());
      }
      if (run.status != datasets::RunStatus::complete) {
        throw CaseError("run " + run.id + " in " + shards[i].string() + " is " +
                        std::string(datasets::to_string(run.status)) +
                        ", not complete (finish the shard first)");
      }
    }
  }
  // Every run of the case must be there: the case text lists them.
  const CampaignCase c =
      parse_campaign_case(first.provenance.case_text, first.provenance.case_path, ".");
  for (const auto& run : c.runs) {
    if (seen.count(run.id) == 0) {
      throw CaseError("run " + run.id + " of the case is in none of the shards");
    }
  }
  datasets::Provenance p = first.provenance;
  p.command = "merge of " + std::to_string(shards.size()) + " shards";
  datasets::create_file(output, datasets::make_provenance(p), first.case_attributes);
  for (const auto& part : parts) {
    for (const auto& run : part.runs) datasets::write_run(output, run);
  }
  return seen.size();
}

}  // namespace

}  // namespace app
