#pragma once
// The quasi-steady model: C_A, C_N, C_m as smooth functions of the incidence from steady sweeps,
// one monotone cubic (PCHIP) curve per training Mach number, linear in Mach between them. It is a
// model family of its own and the static part of the nonlinear indicial model.

#include <optional>
#include <string>
#include <vector>

#include "dynamics/aero_model.hpp"

namespace rom {

/// A monotonicity-preserving piecewise-cubic Hermite interpolant (Fritsch-Carlson slopes), C1,
/// extended linearly with its end slopes outside the breakpoints.
/// A curve's value and slope at one abscissa.
struct CurvePoint {
  double value = 0.0, slope = 0.0;
};

class MonotoneCurve {
 public:
  MonotoneCurve() = default;
  /// Breakpoints x strictly increasing (at least one); y the values there.
  MonotoneCurve(std::vector<double> x, std::vector<double> y);
  double value(double x) const;
  double slope(double x) const;
  /// Both, with one search of the breakpoints.
  CurvePoint evaluate(double x) const;
  const std::vector<double>& x() const { return x_; }
  const std::vector<double>& y() const { return y_; }

 private:
  int interval(double x) const;
  std::vector<double> x_, y_, d_;
};

/// A steady load at one incidence and Mach number (one steady run).
struct SteadyPoint {
  std::string run_id;
  double mach = 0.0;
  double alpha_rad = 0.0;
  double c_a = 0.0, c_n = 0.0, c_m = 0.0;
};

struct QuasiSteadySlice {
  double mach = 0.0;
  MonotoneCurve c_a, c_n, c_m;
};

enum class Coefficient { c_a, c_n, c_m };

struct QuasiSteadyOptions {
  /// Mirror one-sided sweeps (all alpha >= 0) by the symmetry of the body: c_a even, c_n and c_m
  /// odd in alpha. Only for symmetric configurations; the model records that it did.
  bool mirror_one_sided = true;
  /// Two steady points closer than this in Mach belong to the same slice.
  double mach_tolerance = 1e-3;
};

class QuasiSteadyTable {
 public:
  QuasiSteadyTable() = default;
  /// Groups the points by Mach number; throws std::invalid_argument when there are none, or two
  /// at the same incidence and Mach.
  QuasiSteadyTable(const std::vector<SteadyPoint>& points, const QuasiSteadyOptions& options);
  /// From stored slices (a model file).
  explicit QuasiSteadyTable(std::vector<QuasiSteadySlice> slices, bool mirrored);

  bool empty() const { return slices_.empty(); }
  const std::vector<QuasiSteadySlice>& slices() const { return slices_; }
  bool mirrored() const { return mirrored_; }

  /// Coefficients at an incidence and Mach (linear in Mach, held outside the slices).
  dynamics::AeroCoefficients at(double alpha_rad, double mach) const;
  /// d(c)/d(alpha) there.
  dynamics::AeroCoefficients slope(double alpha_rad, double mach) const;
  /// One coefficient's value and slope there (what the indicial fitter evaluates per sample).
  CurvePoint evaluate(Coefficient coefficient, double alpha_rad, double mach) const;
  /// The incidence range of the data (after mirroring) and the Mach range.
  double alpha_min() const, alpha_max() const, mach_min() const, mach_max() const;

 private:
  template <typename F>
  auto blend(double mach, F&& evaluate) const;
  std::vector<QuasiSteadySlice> slices_;
  bool mirrored_ = false;
};

/// The quasi-steady model as an AeroModel: the loads at the current incidence, no states.
class QuasiSteadyModel final : public dynamics::AeroModel {
 public:
  explicit QuasiSteadyModel(QuasiSteadyTable table) : table_(std::move(table)) {}
  std::string name() const override { return "quasi-steady"; }
  int internal_state_count() const override { return 0; }
  void initial_internal_states(const dynamics::AeroInput&, std::span<double>) const override {}
  dynamics::AeroCoefficients evaluate(const dynamics::AeroInput& input, std::span<const double>,
                                      std::span<double>) const override {
    return table_.at(input.angle_of_attack_rad, input.mach);
  }
  const QuasiSteadyTable& table() const { return table_; }

 private:
  QuasiSteadyTable table_;
};

}  // namespace rom
