#pragma once
// The one wrapper around SUNDIALS CVODE used by dynamics: owns the context, vectors, matrix,
// linear and nonlinear solvers, and checks every setup return code. Private to the module.

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_matrix.h>
#include <sundials/sundials_nonlinearsolver.h>

#include <span>
#include <string>
#include <vector>

namespace dynamics::cvode {

enum class Method { adams, bdf };

/// Outcome of advancing to an output time.
enum class AdvanceResult { reached, root, failed };

class Solver {
 public:
  using Rhs = int (*)(sunrealtype t, N_Vector y, N_Vector ydot, void* user_data);
  using Roots = int (*)(sunrealtype t, N_Vector y, sunrealtype* g, void* user_data);

  /// `roots` may be null when `root_directions` is empty; one root function per direction
  /// (-1: reported when it falls through zero, +1: when it rises, 0: either way). `user_data` is
  /// passed to both callbacks. `compiled_kernels`: the vectors use fast_serial_ops (false:
  /// SUNDIALS' own serial kernels, kept for the benchmark's comparison).
  Solver(int size, Method method, Rhs rhs, Roots roots, std::vector<int> root_directions,
         void* user_data, bool compiled_kernels = true);
  ~Solver();
  Solver(const Solver&) = delete;
  Solver& operator=(const Solver&) = delete;

  /// Starts a new integration from (t0, y0) with the given tolerances.
  void start(double t0, std::span<const double> y0, double relative_tolerance,
             std::span<const double> absolute_tolerances, long max_steps);
  /// Integrates to `t_out` (or to an event before it).
  AdvanceResult advance(double t_out);
  /// Marks the root functions that triggered the last `root` result.
  std::vector<int> roots_found() const;

  double time() const { return time_; }
  std::span<const double> state() const;
  long steps() const;
  long rhs_evaluations() const;
  /// Steps rejected by the local error test.
  long error_test_failures() const;
  /// The CVODE message of the last failure.
  const std::string& failure() const { return failure_; }

 private:
  void check(int flag, const char* call) const;

  SUNContext context_ = nullptr;
  N_Vector y_ = nullptr;
  N_Vector atol_ = nullptr;
  SUNMatrix matrix_ = nullptr;
  SUNLinearSolver linear_solver_ = nullptr;
  SUNNonlinearSolver nonlinear_solver_ = nullptr;
  void* memory_ = nullptr;
  int size_;
  int root_count_;
  Rhs rhs_;
  double time_ = 0.0;
  std::string failure_;
};

}  // namespace dynamics::cvode
