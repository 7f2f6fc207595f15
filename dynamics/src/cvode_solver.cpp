#include "cvode_solver.hpp"

#include "fast_serial_ops.hpp"

#include <cvode/cvode_ls.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <algorithm>
#include <cstdlib>
#include <stdexcept>

namespace dynamics::cvode {

namespace {
// CVODE's own error printing is switched off; failures are reported through failure().
void silent_error_handler(int, const char*, const char*, char*, void*) {}

// CVodeGetReturnFlagName returns a string the caller must free (SUNDIALS 6).
std::string flag_name(int flag) {
  char* name = CVodeGetReturnFlagName(flag);
  std::string text = name != nullptr ? name : "unknown CVODE flag";
  std::free(name);
  return text;
}
}  // namespace

void Solver::check(int flag, const char* call) const {
  if (flag < 0) {
    throw std::runtime_error(std::string("CVODE setup failed in ") + call + ": " + flag_name(flag));
  }
}

Solver::Solver(int size, Method method, Rhs rhs, Roots roots, std::vector<int> root_directions,
               void* user_data, bool compiled_kernels)
    : size_(size), root_count_(static_cast<int>(root_directions.size())), rhs_(rhs) {
  if (SUNContext_Create(nullptr, &context_) != 0) throw std::runtime_error("SUNContext_Create");
  y_ = N_VNew_Serial(size, context_);
  atol_ = N_VNew_Serial(size, context_);
  if (y_ == nullptr || atol_ == nullptr) throw std::runtime_error("N_VNew_Serial");
  N_VConst(0.0, y_);
  if (compiled_kernels) {
    install_fast_serial_ops(y_);  // the vectors CVODE clones from y_ inherit them
    install_fast_serial_ops(atol_);
  }
  memory_ = CVodeCreate(method == Method::bdf ? CV_BDF : CV_ADAMS, context_);
  if (memory_ == nullptr) throw std::runtime_error("CVodeCreate");
  check(CVodeSetErrHandlerFn(memory_, silent_error_handler, nullptr), "CVodeSetErrHandlerFn");
  check(CVodeInit(memory_, rhs_, 0.0, y_), "CVodeInit");
  check(CVodeSetUserData(memory_, user_data), "CVodeSetUserData");
  if (method == Method::bdf) {
    matrix_ = SUNDenseMatrix(size, size, context_);
    linear_solver_ = SUNLinSol_Dense(y_, matrix_, context_);
    if (matrix_ == nullptr || linear_solver_ == nullptr) throw std::runtime_error("dense solver");
    check(CVodeSetLinearSolver(memory_, linear_solver_, matrix_), "CVodeSetLinearSolver");
  } else {
    nonlinear_solver_ = SUNNonlinSol_FixedPoint(y_, 0, context_);
    if (nonlinear_solver_ == nullptr) throw std::runtime_error("SUNNonlinSol_FixedPoint");
    check(CVodeSetNonlinearSolver(memory_, nonlinear_solver_), "CVodeSetNonlinearSolver");
  }
  if (root_count_ > 0) {
    check(CVodeRootInit(memory_, root_count_, roots), "CVodeRootInit");
    check(CVodeSetRootDirection(memory_, root_directions.data()), "CVodeSetRootDirection");
    check(CVodeSetNoInactiveRootWarn(memory_), "CVodeSetNoInactiveRootWarn");
  }
}

Solver::~Solver() {
  if (memory_ != nullptr) CVodeFree(&memory_);
  if (nonlinear_solver_ != nullptr) SUNNonlinSolFree(nonlinear_solver_);
  if (linear_solver_ != nullptr) SUNLinSolFree(linear_solver_);
  if (matrix_ != nullptr) SUNMatDestroy(matrix_);
  if (atol_ != nullptr) N_VDestroy(atol_);
  if (y_ != nullptr) N_VDestroy(y_);
  if (context_ != nullptr) SUNContext_Free(&context_);
}

void Solver::start(double t0, std::span<const double> y0, double relative_tolerance,
                   std::span<const double> absolute_tolerances, long max_steps) {
  if (y0.size() != static_cast<size_t>(size_) ||
      absolute_tolerances.size() != static_cast<size_t>(size_)) {
    throw std::invalid_argument("cvode::Solver::start: wrong state size");
  }
  std::copy(y0.begin(), y0.end(), N_VGetArrayPointer(y_));
  std::copy(absolute_tolerances.begin(), absolute_tolerances.end(), N_VGetArrayPointer(atol_));
  check(CVodeReInit(memory_, t0, y_), "CVodeReInit");
  check(CVodeSVtolerances(memory_, relative_tolerance, atol_), "CVodeSVtolerances");
  check(CVodeSetMaxNumSteps(memory_, max_steps), "CVodeSetMaxNumSteps");
  time_ = t0;
  failure_.clear();
}

AdvanceResult Solver::advance(double t_out) {
  sunrealtype t_reached = time_;
  const int flag = CVode(memory_, t_out, y_, &t_reached, CV_NORMAL);
  time_ = t_reached;
  if (flag == CV_ROOT_RETURN) return AdvanceResult::root;
  if (flag >= 0) return AdvanceResult::reached;
  failure_ = "CVODE " + flag_name(flag) + " at t = " + std::to_string(t_reached) + " s";
  return AdvanceResult::failed;
}

std::vector<int> Solver::roots_found() const {
  std::vector<int> found(static_cast<size_t>(root_count_), 0);
  if (root_count_ > 0) CVodeGetRootInfo(memory_, found.data());
  return found;
}

std::span<const double> Solver::state() const {
  return {N_VGetArrayPointer(y_), static_cast<size_t>(size_)};
}

long Solver::steps() const {
  long n = 0;
  CVodeGetNumSteps(memory_, &n);
  return n;
}

long Solver::error_test_failures() const {
  long n = 0;
  CVodeGetNumErrTestFails(memory_, &n);
  return n;
}

long Solver::rhs_evaluations() const {
  long n = 0;
  CVodeGetNumRhsEvals(memory_, &n);
  return n;
}

}  // namespace dynamics::cvode
