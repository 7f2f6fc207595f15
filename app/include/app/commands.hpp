#pragma once
// The subcommands of `pararom`, callable from main and from tests. Each returns the process exit
// code: 0 success, 1 a numerical failure (reported, files written), and throws CaseError or
// datasets::FormatError for bad input (main turns those into a one-line message and exit 2).

#include <filesystem>
#include <functional>
#include <iosfwd>
#include <string>
#include <vector>

#include "rom/synthetic.hpp"

namespace app {

/// `pararom simulate CASE.toml`: one trajectory into OUTPUT_DIR/trajectory.h5 and .csv.
int run_simulate(const std::filesystem::path& case_file, const std::filesystem::path& output_dir,
                 const std::string& command_line, std::ostream& out);

/// `pararom steady CASE.toml`: a steady flow on the case's mesh into OUTPUT_DIR (steady.h5,
/// summary.json, flow.vtk, surface.csv). Exit 0 converged, 1 diverged or not converged.
int run_steady(const std::filesystem::path& case_file, const std::filesystem::path& output_dir,
               const std::string& command_line, std::ostream& out);

/// `pararom generate CASE.toml`: the campaign's runs into OUTPUT_DIR/dataset.h5 (with
/// `shards` > 1: the runs i, i + N, ... into dataset-shard-i-of-N.h5), checkpoints in
/// OUTPUT_DIR/checkpoints; complete runs are skipped, interrupted ones resume. Exit 0 when every
/// run is complete, 1 when some failed (recorded with their reason).
int run_generate(const std::filesystem::path& case_file, const std::filesystem::path& output_dir,
                 const std::string& command_line, int shard, int shards, std::ostream& out);

/// `mpirun -np N pararom generate CASE.toml`: rank `rank` of `ranks` runs its shard (as
/// --shard rank/ranks); after `barrier` (all ranks done) rank 0 merges the shards into
/// OUTPUT_DIR/dataset.h5 (replacing an earlier merge). Returns 0 when every run is complete and
/// merged, 1 otherwise (the shard files stay).
int run_generate_ranks(const std::filesystem::path& case_file,
                       const std::filesystem::path& output_dir, const std::string& command_line,
                       int rank, int ranks, const std::function<void()>& barrier,
                       std::ostream& out);

/// `pararom merge OUTPUT.h5 SHARD.h5...`: the shards of one campaign into one dataset; refuses
/// shards of different case files, a run present twice, a run of the case missing or not
/// complete (FormatError / CaseError, exit 2), and an existing output.
int run_merge(const std::filesystem::path& output, const std::vector<std::filesystem::path>& shards,
              std::ostream& out);

/// `pararom synthetic OUTPUT.h5`: a dataset with known answers (rom/synthetic.hpp) for trying
/// and testing the fitters.
int run_synthetic(const std::filesystem::path& output, const rom::SyntheticOptions& options,
                  const std::string& command_line, std::ostream& out);

/// `pararom import CAMPAIGN.toml -o DATASET.h5`: another solver's runs (a CSV of t, theta or
/// theta_deg [, theta_dot, theta_ddot], c_n, c_a [, c_m] per run, named with its role, kind,
/// motion and flight condition in the TOML) into a new dataset for `fit` and `validate`. Every
/// file is read and checked before the dataset is written; an existing output is refused.
int run_import(const std::filesystem::path& campaign, const std::filesystem::path& output,
               const std::string& command_line, std::ostream& out);

/// `pararom fit DATASET.h5 -o MODEL.h5`: every model family the training runs allow (the indicial
/// model from the forced runs of `indicial_motions` only, when given); prints the
/// parameters with their uncertainties. Bad datasets (no held-out runs, nothing to fit) throw
/// CaseError.
/// `wake_lock_in_fraction`: the wake-oscillator model's forced part is fitted without the
/// sinusoids at k above this fraction of the shedding frequency (rom::WakeFitOptions).
int run_fit(const std::filesystem::path& dataset, const std::filesystem::path& model,
            const std::vector<std::string>& indicial_motions, const std::string& command_line,
            std::ostream& out, double wake_lock_in_fraction = 0.6);

/// `pararom validate MODEL.h5 DATASET.h5`: every model against every held-out run, the report
/// in OUTPUT_DIR (report.html, report.md, metrics.csv, plots/). Thresholds from
/// `thresholds_file`'s [validation] (if given) or the dataset case's. Exit 0 when every required
/// model passes, 1 otherwise.
int run_validate(const std::filesystem::path& model, const std::filesystem::path& dataset,
                 const std::filesystem::path& output_dir,
                 const std::filesystem::path& thresholds_file, const std::string& command_line,
                 std::ostream& out);

/// `pararom montecarlo MODEL.h5 CASE.toml`: the case's dispersed descents flown with one ROM
/// of the model file (OpenMP over samples); `samples` > 0 overrides the case's count; `shard`
/// "i/N" flies samples i, i + N, ... only. Writes OUTPUT_DIR/montecarlo.h5 (or
/// montecarlo-shard-i-of-N.h5), .csv, summary.json, report.md, report.html. Failed samples are
/// recorded with their reasons; exit 0 unless the inputs are bad.
int run_montecarlo(const std::filesystem::path& model_file, const std::filesystem::path& case_file,
                   const std::filesystem::path& output_dir, long samples, const std::string& shard,
                   const std::string& command_line, std::ostream& out);

/// `mpirun -np N pararom montecarlo ...`: this rank (of `ranks`) flies shard rank/ranks (only rank
/// 0 prints), all wait at `barrier`, and rank 0 merges the shards into montecarlo.h5.
int run_montecarlo_ranks(const std::filesystem::path& model_file,
                         const std::filesystem::path& case_file,
                         const std::filesystem::path& output_dir, long samples,
                         const std::string& command_line, int rank, int ranks,
                         const std::function<void()>& barrier, std::ostream& out);

/// `pararom montecarlo-merge DIR SHARD.h5...`: the shards of one study (each present once, all
/// its samples there exactly once) into DIR/montecarlo.h5 and its reports. CaseError otherwise.
int run_montecarlo_merge(const std::filesystem::path& output_dir,
                         const std::vector<std::filesystem::path>& shards, std::ostream& out);

/// `pararom mesh CASE.toml`: generates the case's mesh into OUTPUT_DIR/mesh.msh and writes its
/// statistics (mesh.json); prints them.
int run_mesh(const std::filesystem::path& case_file, const std::filesystem::path& output_dir,
             std::ostream& out);

/// `pararom demo`: the whole pipeline on a built-in case into OUTPUT_DIR — the RANS training
/// campaign with held-out runs (demo_campaign_text(), or `campaign_file` when not empty) into
/// campaign/dataset.h5, the ROM fits (model.h5), their validation against the held-out runs
/// (validation/report.html) and a Monte-Carlo study of descents with the fitted indicial ROM
/// (demo_montecarlo_text(); montecarlo/report.html), and index.html linking them. Exit 0 when
/// the pipeline ran to the end (whatever the validation's verdict), 1 when the campaign failed.
/// `samples` > 0 overrides the Monte-Carlo case's 2000.
int run_demo(const std::filesystem::path& output_dir, const std::filesystem::path& campaign_file,
             long samples, const std::string& command_line, std::ostream& out);

/// The demo's campaign and Monte-Carlo case texts (cases/demo/campaign.toml and montecarlo.toml
/// are copies kept in sync by a test).
const char* demo_campaign_text();
const char* demo_montecarlo_text();

/// The descent case of `pararom demo-case` and `pararom bench trajectories`: the paper's system
/// from its subsonic deployment point on Mars with an analytic aerodynamic model
/// (cases/demo/case.toml is a copy kept in sync by a test).
const char* demo_case_text();

/// `pararom bench trajectories`: `count` 60 s descents with the analytic model on one core,
/// `repeats` times, at the given relative tolerance; prints the median cost per trajectory.
int run_bench_trajectories(int count, int repeats, double relative_tolerance, std::ostream& out);

/// `pararom bench rom`: fit time of all ROMs on a synthetic campaign, cost of one evaluation of
/// each, and of a 60 s descent with the indicial ROM (`trajectories` per repeat).
int run_bench_rom(int repeats, int trajectories, std::ostream& out);

struct BenchRansOptions {
  int nx = 300, ny = 200;  ///< ramp mesh size (cells)
  int iterations = 40;     ///< nonlinear iterations per repeat
  int repeats = 3;
  int threads = 0;  ///< 0: OpenMP's default
  bool laminar = false;
  double linear_tolerance = 1e-2;  ///< GMRES relative tolerance per nonlinear iteration
  int linear_iterations = 60;      ///< most GMRES iterations per nonlinear iteration
  int restart = 20;                ///< GMRES restart length
  double cfl_max = 1000.0;         ///< largest pseudo-time CFL of the ramp
  double cfl_cut_on_growth = 2.0;  ///< as rans::SteadyOptions (0: never)
  /// "ramp" (M 2 ramp of nx x ny quadrilaterals, Euler or laminar) or "canopy" (the generated
  /// medium canopy mesh, RANS SA at M 0.3, Re_D 2e6).
  std::string flow = "ramp";
  bool rusanov = false;           ///< the Rusanov-type implicit operator instead of Roe's matrix
  bool vertex_gradients = false;  ///< node-neighbour gradients on triangles (gradient_stencil)
  bool skip_convergence = false;  ///< skip the run to a 3-order residual drop
  int coarse_levels = 0;          ///< coarse levels of the multilevel preconditioner (0: ILU only)
  int coarse_cycles = 2;  ///< cycles of the multilevel preconditioner on its first coarse level
  int history_every = 0;  ///< print the convergence run's residuals every this many iterations
};

/// `pararom bench rans`: microseconds per cell per nonlinear iteration of the implicit solver,
/// split by component, peak memory per cell, and the iterations to a 3-order residual drop.
int run_bench_rans(const BenchRansOptions& options, std::ostream& out);

/// `pararom bench coupled`: seconds per physical step (10 sub-iterations) on the medium canopy
/// mesh with SA for the fixed-mesh solver, a forced pitch (ALE) and a strongly coupled free pitch,
/// alternating, `repeats` times; prints medians and the overhead over the fixed mesh.
int run_bench_coupled(int steps, int repeats, int threads, const std::string& inner,
                      std::ostream& out);

}  // namespace app
