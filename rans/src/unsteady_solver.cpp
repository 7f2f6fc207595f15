#include "rans/unsteady_solver.hpp"

#include "admissibility.hpp"
#include "turbulence_update.hpp"

#include <cmath>
#include <stdexcept>

namespace rans {

std::string to_string(InnerSolver solver) {
  return solver == InnerSolver::newton_krylov ? "newton-krylov" : "defect-correction";
}

std::optional<InnerSolver> inner_solver_from_string(const std::string& name) {
  if (name == "newton-krylov") return InnerSolver::newton_krylov;
  if (name == "defect-correction") return InnerSolver::defect_correction;
  return std::nullopt;
}

std::optional<std::string> DualTimeOptions::validate() const {
  if (!(time_step > 0.0) || !std::isfinite(time_step)) return "time_step must be > 0";
  if (sub_iterations < 1) return "sub_iterations must be >= 1";
  if (!(sub_iteration_drop_orders > 0.0)) return "sub_iteration_drop_orders must be > 0";
  if (!(cfl > 0.0)) return "cfl must be > 0";
  if (!(max_relative_change > 0.0)) return "max_relative_change must be > 0";
  if (limiter_updates < 0) return "limiter_updates must be >= 0";
  if (!(turbulence_relaxation > 0.0 && turbulence_relaxation <= 1.0)) {
    return "turbulence_relaxation must be in (0, 1]";
  }
  if (!(upstream_check_distance >= 0.0)) return "upstream_check_distance must be >= 0";
  if (newton_linear.restart < 1 || newton_linear.max_iterations < 1) {
    return "the Newton-Krylov solve needs at least one Krylov iteration";
  }
  return std::nullopt;
}

namespace {
// The cells the dual-time steps check for the free stream ahead of the walls, where the mesh is
// now. Not in a supersonic free stream: a descent's flow slows in the mesh frame, and its bow
// shock's standoff grows past the one the region was set by (4.9 D at M 1.2).
UpstreamCheck upstream_region(const Discretisation& disc, const DualTimeOptions& options) {
  return UpstreamCheck(disc, freestream_mach(disc) < 1.0 ? options.upstream_check_distance : 0.0);
}
}  // namespace

DualTimeIntegrator::DualTimeIntegrator(Discretisation& discretisation, DualTimeOptions options)
    : disc_(discretisation), options_(options), matrix_(discretisation.make_matrix()) {
  if (auto p = options_.validate()) throw std::invalid_argument(*p);
  if (disc_.turbulent()) turbulence_ = std::make_shared<TurbulenceUpdate>(disc_);
  upstream_ = upstream_region(disc_, options_);
}

void DualTimeIntegrator::start(const FlowState& state, double t0) {
  current_ = state;
  previous_ = state;
  time_ = t0;
  steps_ = 0;
  if (mesh_) {
    x_current_ = x_previous_ = mesh_->node_x();
    y_current_ = y_previous_ = mesh_->node_y();
    area_current_ = area_previous_ = mesh_->cell_area();
    grid_motion_stale_ = true;
  }
}

void DualTimeIntegrator::restart(const FlowState& state, const FlowState& previous, double t,
                                 int steps, const std::vector<double>& previous_x,
                                 const std::vector<double>& previous_y) {
  start(state, t);
  previous_ = previous;
  steps_ = steps;
  if (mesh_ && !previous_x.empty()) {
    // The areas of level n-1 from its node positions (the mesh is moved there and back).
    x_previous_ = previous_x;
    y_previous_ = previous_y;
    mesh_->move_nodes(x_previous_, y_previous_);
    area_previous_ = mesh_->cell_area();
    mesh_->move_nodes(x_current_, y_current_);
    disc_.update_geometry();
  }
}

void DualTimeIntegrator::enable_moving_mesh(Mesh& mesh) {
  if (&mesh != &disc_.mesh()) {
    throw std::invalid_argument("the moving mesh must be the discretisation's mesh");
  }
  mesh_ = &mesh;
  x_current_ = x_previous_ = mesh.node_x();
  y_current_ = y_previous_ = mesh.node_y();
  area_current_ = area_previous_ = mesh.cell_area();
}

void DualTimeIntegrator::move_mesh(const std::vector<double>& x, const std::vector<double>& y,
                                   bool deforming) {
  if (!mesh_) throw std::logic_error("move_mesh needs enable_moving_mesh first");
  mesh_->move_nodes(x, y);
  disc_.update_geometry(deforming);
  grid_motion_stale_ = true;
}

void DualTimeIntegrator::update_grid_motion(double a0, double a2) {
  const Mesh& m = *mesh_;
  const double dt = options_.time_step;
  const int n_faces = m.face_count(), n_interior = m.interior_face_count();
  const auto& x = m.node_x();
  const auto& y = m.node_y();
  volume_rate_.resize(n_faces);
  boundary_velocity_.resize(2 * static_cast<size_t>(n_faces - n_interior));
#pragma omp parallel for schedule(static)
  for (int f = 0; f < n_faces; ++f) {
    const auto [a, b] = m.face_nodes()[f];
    const double now = swept_area(x_current_[a], y_current_[a], x_current_[b], y_current_[b], x[a],
                                  y[a], x[b], y[b]);
    const double before =
        a2 == 0.0 ? 0.0
                  : swept_area(x_previous_[a], y_previous_[a], x_previous_[b], y_previous_[b],
                               x_current_[a], y_current_[a], x_current_[b], y_current_[b]);
    volume_rate_[f] = (a0 * now - a2 * before) / dt;
    if (f >= n_interior) {
      // The same backward difference of the nodes' positions, at the face's midpoint.
      auto rate = [&](const std::vector<double>& p1, const std::vector<double>& p0,
                      const std::vector<double>& pm,
                      int i) { return (a0 * p1[i] - (a0 + a2) * p0[i] + a2 * pm[i]) / dt; };
      const size_t k = 2 * static_cast<size_t>(f - n_interior);
      boundary_velocity_[k] =
          0.5 * (rate(x, x_current_, x_previous_, a) + rate(x, x_current_, x_previous_, b));
      boundary_velocity_[k + 1] =
          0.5 * (rate(y, y_current_, y_previous_, a) + rate(y, y_current_, y_previous_, b));
    }
  }
  disc_.set_grid_motion(volume_rate_, boundary_velocity_);
  grid_motion_stale_ = false;
}

void DualTimeIntegrator::newton_product(const FlowState& iterate, double a0, double q_rms,
                                        ConstVectorRef x, VectorRef y) {
  const Mesh& mesh = disc_.mesh();
  const int n = mesh.cell_count();
  const double dt = options_.time_step;
  const double x_rms = x.norm() / std::sqrt(static_cast<double>(x.size()));
  if (x_rms == 0.0) {
    y.setZero();
    return;
  }
  // The step of the difference: sqrt(machine epsilon) relative to the state (Knoll & Keyes).
  const double eps = 1.5e-8 * (1.0 + q_rms) / x_rms;
  for (int k = 0; k < kFlowVariables; ++k) {
#pragma omp parallel for schedule(static)
    for (int c = 0; c < n; ++c) trial_.q[k][c] = iterate.q[k][c] + eps * x(4 * c + k);
  }
  disc_.residual(trial_, perturbed_residual_, /*turbulence=*/false);
#pragma omp parallel for schedule(static)
  for (int c = 0; c < n; ++c) {
    const double diagonal = wave_sums_[c] / options_.cfl + a0 * mesh.cell_area()[c] / dt;
    for (int k = 0; k < kFlowVariables; ++k) {
      const int i = 4 * c + k;
      y(i) = (perturbed_residual_(i) - base_residual_(i)) / eps + diagonal * x(i);
    }
  }
}

StepReport DualTimeIntegrator::step(const SubIterationHook& hook) {
  const Mesh& mesh = disc_.mesh();
  const int n = mesh.cell_count();
  const double dt = options_.time_step;
  // BDF2 weights a0 Q^(n+1) + a1 Q^n + a2 Q^(n-1); backward Euler on the first step.
  const bool first = steps_ == 0;
  const double a0 = first ? 1.0 : 1.5, a1 = first ? -1.0 : -2.0, a2 = first ? 0.0 : 0.5;
  StepReport report;
  report.step = steps_ + 1;
  report.time = time_ + dt;
  FlowState iterate = current_;
  const bool newton = options_.inner == InnerSolver::newton_krylov;
  // Cell areas of levels n and n-1 (all the same on a fixed mesh).
  const std::vector<double>& area_n = mesh_ ? area_current_ : mesh.cell_area();
  const std::vector<double>& area_nm1 = mesh_ ? area_previous_ : mesh.cell_area();
  // A limiter frozen by the caller stays frozen; otherwise the step may hold it after
  // limiter_updates sub-iterations.
  const bool caller_froze_limiter = disc_.limiter_frozen();
  struct LimiterRestore {
    Discretisation& disc;
    bool frozen;
    ~LimiterRestore() { disc.freeze_limiter(frozen); }
  } restore{disc_, caller_froze_limiter};
  for (int sub = 1; sub <= options_.sub_iterations; ++sub) {
    if (sub > 1 && hook) {
      // The wall loads of the latest iterate (the last evaluation was a Krylov product's, or the
      // iterate's before its update): with them the structure's exchange is the fixed-point map
      // of the present state, which its relaxation needs.
      disc_.evaluate_wall_faces(iterate);
      hook(sub);
    }
    if (!caller_froze_limiter && options_.limiter_updates > 0) {
      disc_.freeze_limiter(sub > options_.limiter_updates);
    }
    if (mesh_ && grid_motion_stale_) update_grid_motion(a0, a2);
    disc_.residual(iterate, residual_);
    if (newton) base_residual_ = residual_;
    double sum = 0.0;
    for (int c = 0; c < n; ++c) {
      const double area = mesh.cell_area()[c];
      for (int k = 0; k < kFlowVariables; ++k) {
        residual_(4 * c + k) += (a0 * area * iterate.q[k][c] + a1 * area_n[c] * current_.q[k][c] +
                                 a2 * area_nm1[c] * previous_.q[k][c]) /
                                dt;
      }
      const double v = residual_(4 * c) / area;
      sum += v * v;
    }
    const double rms = std::sqrt(sum / n);
    if (turbulence_) {
      turbulence_residual_ = disc_.turbulence_residual();
      double t_sum = 0.0;
      for (int c = 0; c < n; ++c) {
        turbulence_residual_(c) +=
            (a0 * mesh.cell_area()[c] * iterate.turbulence[c] +
             a1 * area_n[c] * current_.turbulence[c] + a2 * area_nm1[c] * previous_.turbulence[c]) /
            dt;
        const double v = turbulence_residual_(c) / mesh.cell_area()[c];
        t_sum += v * v;
      }
      report.turbulence_residuals.push_back(std::sqrt(t_sum / n));
    }
    report.residuals.push_back(rms);
    if (sub == 1) report.initial_residual = rms;
    report.final_residual = rms;
    report.sub_iterations = sub - 1;
    if (!std::isfinite(rms)) {
      report.admissible = false;
      const int c = first_non_finite(residual_, 4);
      report.message = "non-finite residual in step " + std::to_string(report.step) +
                       (c >= 0 ? " in " + cell_position(mesh, c) : std::string());
      return report;
    }
    if (rms == 0.0 || (sub > 1 && std::log10(report.initial_residual / rms) >=
                                      options_.sub_iteration_drop_orders)) {
      break;
    }
    disc_.jacobian(iterate, matrix_, &wave_sums_);
    for (int c = 0; c < n; ++c) {
      const double diagonal = wave_sums_[c] / options_.cfl + a0 * mesh.cell_area()[c] / dt;
      matrix_.block(matrix_.diagonal(c)).diagonal().array() += static_cast<float>(diagonal);
    }
    if (!ilu_.factorise(matrix_)) {
      report.admissible = false;
      report.message = "singular implicit operator in step " + std::to_string(report.step) + ": " +
                       cell_position(disc_.mesh(), ilu_.singular_row()) +
                       " (pivot block of the ILU)";
      return report;
    }
    // The turbulence update first: it uses the model's Jacobian of this sub-iteration's residual
    // evaluation, which the Newton-Krylov products would overwrite.
    if (turbulence_) {
      const bool solved = turbulence_->solve(
          disc_,
          [&](int c) { return wave_sums_[c] / options_.cfl + a0 * mesh.cell_area()[c] / dt; },
          turbulence_residual_, d_turbulence_, krylov_, options_.linear, ilu_);
      if (!solved) {
        report.admissible = false;
        report.message = "singular turbulence operator in step " + std::to_string(report.step);
        return report;
      }
    }
    residual_ *= -1.0;  // the right-hand side
    bool defect_correction = !newton;
    if (newton) {
      // Products of the second-order residual with the limiter of this sub-iteration's state.
      const bool was_frozen = disc_.limiter_frozen();
      disc_.freeze_limiter(true);  // the limiter of the residual evaluation above
      trial_.q = iterate.q;
      double q_sum = 0.0;  // the state's RMS, for the difference steps of this solve
      for (int k = 0; k < kFlowVariables; ++k) {
        for (int c = 0; c < n; ++c) q_sum += iterate.q[k][c] * iterate.q[k][c];
      }
      const double q_rms = std::sqrt(q_sum / (kFlowVariables * static_cast<double>(n)));
      trial_.turbulence = iterate.turbulence;
      report.linear_iterations +=
          krylov_
              .solve(
                  [&](ConstVectorRef x, VectorRef y) { newton_product(iterate, a0, q_rms, x, y); },
                  [&](ConstVectorRef x, VectorRef y) { ilu_.solve(x, y); }, residual_, dq_,
                  options_.newton_linear)
              .iterations;
      disc_.freeze_limiter(was_frozen);
      // A difference step can push a near-vacuum cell (the lee of a supersonic cup) to a
      // negative pressure, whose residual is not finite: this sub-iteration then takes the
      // defect-correction update of the first-order operator instead.
      if (!dq_.allFinite()) {
        ++report.newton_fallbacks;
        defect_correction = true;
      }
    }
    if (defect_correction) {
      report.linear_iterations +=
          krylov_
              .solve([&](ConstVectorRef x, VectorRef y) { matrix_.multiply(x, y); },
                     [&](ConstVectorRef x, VectorRef y) { ilu_.solve(x, y); }, residual_, dq_,
                     options_.linear)
              .iterations;
    }
    report.cut_cells +=
        add_admissible_update(iterate, dq_, disc_.gas(), options_.max_relative_change);
    if (turbulence_) {
      const double w = options_.turbulence_relaxation;
      for (int c = 0; c < n; ++c) iterate.turbulence[c] += w * d_turbulence_(c);
    }
    if (const int c = first_inadmissible(iterate, disc_.gas()); c >= 0) {
      report.admissible = false;
      report.message = "step " + std::to_string(report.step) + ", sub-iteration " +
                       std::to_string(sub) + ": " + cell_position(mesh, c) +
                       " would get a non-positive density or pressure (" +
                       inadmissible_state(iterate, c, disc_.gas()) + ")";
      return report;  // the integrator keeps the last completed step
    }
    report.sub_iterations = sub;
  }
  // On a moving mesh, the cells ahead of the walls as they are now: the mesh turns with the
  // body, and a large swing carries cells that lay ahead at the start to the bodies' side, into
  // flow they disturb (a canopy + capsule swinging to 47 deg brought a cell from more than 3 D
  // ahead to 1.7 D, where its density fell to 0.66 of the free stream's: cases/
  // canopy-capsule-m03-rom).
  if (mesh_) upstream_ = upstream_region(disc_, options_);
  if (const auto departure = upstream_.first_departure(iterate, disc_); departure.cell >= 0) {
    report.admissible = false;
    report.message = "step " + std::to_string(report.step) + ": " +
                     cell_position(mesh, departure.cell) + ", ahead of the walls, " +
                     departure.what;
    return report;  // the integrator keeps the last completed step
  }
  previous_ = std::move(current_);
  current_ = std::move(iterate);
  time_ += dt;
  ++steps_;
  if (mesh_) {
    x_previous_.swap(x_current_);
    y_previous_.swap(y_current_);
    area_previous_.swap(area_current_);
    x_current_ = mesh_->node_x();
    y_current_ = mesh_->node_y();
    area_current_ = mesh_->cell_area();
    grid_motion_stale_ = true;  // the next step's weights see one more level of motion
  }
  return report;
}

}  // namespace rans
