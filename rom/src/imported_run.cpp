#include "rom/imported_run.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace rom {
namespace {

bool finite(const std::vector<double>& v) {
  return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}

const char* const kMotions[] = {"step", "ramp", "sinusoid", "chirp", "3211"};

}  // namespace

std::optional<std::string> ImportedRun::validate() const {
  const std::string run = "run " + id + ": ";
  if (role != "train" && role != "heldout") return run + "role must be \"train\" or \"heldout\"";
  if (kind != "steady" && kind != "forced" && kind != "free") {
    return run + "kind must be \"steady\", \"forced\" or \"free\"";
  }
  if (!(mach > 0.0 && mach <= 30.0)) return run + "mach must be > 0 and <= 30";
  if (!(speed_m_s > 0.0 && speed_m_s <= 1e4)) return run + "speed_m_s must be > 0 and <= 1e4";
  if (!(reference_length_m > 0.0 && reference_length_m <= 1e4)) {
    return run + "the reference length must be > 0 and <= 1e4 m";
  }
  if (!(density_kg_m3 >= 0.0 && density_kg_m3 <= 100.0)) {
    return run + "density_kg_m3 must be >= 0 and <= 100";
  }
  if (!(temperature_k >= 0.0 && temperature_k <= 1e4)) {
    return run + "temperature_k must be >= 0 and <= 1e4";
  }
  if (kind == "steady") {
    if (!std::isfinite(theta_rad) || !std::isfinite(steady_c_n) || !std::isfinite(steady_c_a) ||
        (steady_c_m && !std::isfinite(*steady_c_m))) {
      return run + "a steady run needs finite theta, c_n and c_a";
    }
    return std::nullopt;
  }
  if (kind == "forced" &&
      std::find(std::begin(kMotions), std::end(kMotions), motion_kind) == std::end(kMotions)) {
    return run + "a forced run's motion must be step, ramp, sinusoid, chirp or 3211";
  }
  if (kind == "forced" && (motion_kind == "sinusoid" || motion_kind == "chirp") &&
      !(reduced_frequency > 0.0)) {
    return run + "a " + motion_kind + " needs its reduced frequency (> 0)";
  }
  for (double v : {amplitude_rad, mean_rad, reduced_frequency, final_reduced_frequency, start_time,
                   rise_time, unit_time, a1, a2, a3}) {
    if (!std::isfinite(v)) return run + "a motion or structure parameter is not finite";
  }
  const std::size_t n = t.size();
  if (n < 3) return run + "fewer than 3 samples";
  if (theta.size() != n || c_n.size() != n || c_a.size() != n) {
    return run + "t, theta, c_n and c_a must have one value per sample";
  }
  for (const auto* v : {&theta_dot, &theta_ddot, &c_m}) {
    if (!v->empty() && v->size() != n) return run + "a column has a value missing";
  }
  for (const auto* v : {&t, &theta, &theta_dot, &theta_ddot, &c_n, &c_a, &c_m}) {
    if (!finite(*v)) return run + "a value is not a finite number";
  }
  for (std::size_t k = 1; k < n; ++k) {
    if (!(t[k] > t[k - 1])) {
      return run + "time does not increase at sample " + std::to_string(k + 1);
    }
  }
  return std::nullopt;
}

datasets::RunRecord imported_record(const ImportedRun& in) {
  if (const auto problem = in.validate()) throw std::invalid_argument(*problem);
  datasets::RunRecord r;
  r.id = in.id;
  r.kind = in.kind;
  r.role = in.role;
  r.status = datasets::RunStatus::complete;
  r.numbers["mach"] = in.mach;
  r.numbers["speed_m_s"] = in.speed_m_s;
  r.numbers["reference_length_m"] = in.reference_length_m;
  if (in.density_kg_m3 > 0.0) r.numbers["density_kg_m3"] = in.density_kg_m3;
  if (in.temperature_k > 0.0) r.numbers["temperature_k"] = in.temperature_k;
  r.texts["source"] = "imported (pararom import)";
  if (in.kind == "steady") {
    r.numbers["theta0_rad"] = in.theta_rad;
    r.numbers["c_n"] = in.steady_c_n;
    r.numbers["c_a"] = in.steady_c_a;
    if (in.steady_c_m) r.numbers["c_m"] = *in.steady_c_m;
    r.series = {{"theta", "rad", {in.theta_rad}},
                {"c_a", "1", {in.steady_c_a}},
                {"c_n", "1", {in.steady_c_n}}};
    if (in.steady_c_m) r.series.push_back({"c_m", "1", {*in.steady_c_m}});
    return r;
  }
  // s = t U / D from the run's own start; the typical step for the readers that want one.
  const double seconds_per_s = in.reference_length_m / in.speed_m_s;
  std::vector<double> s(in.t.size()), steps;
  for (std::size_t k = 0; k < s.size(); ++k) s[k] = (in.t[k] - in.t[0]) / seconds_per_s;
  for (std::size_t k = 1; k < s.size(); ++k) steps.push_back(in.t[k] - in.t[k - 1]);
  std::nth_element(steps.begin(), steps.begin() + static_cast<long>(steps.size() / 2), steps.end());
  const double step = steps[steps.size() / 2];
  r.numbers["time_step_s"] = step;
  r.numbers["time_step_convective"] = step / seconds_per_s;
  r.numbers["duration_convective"] = s.back();
  if (in.kind == "forced") {
    r.texts["motion_kind"] = in.motion_kind;
    r.numbers["amplitude_rad"] = in.amplitude_rad;
    r.numbers["theta0_rad"] = in.mean_rad;
    r.numbers["reduced_frequency"] = in.reduced_frequency;
    r.numbers["start_time_convective"] = in.start_time;
    if (in.final_reduced_frequency > 0.0) {
      r.numbers["final_reduced_frequency"] = in.final_reduced_frequency;
    }
    if (in.rise_time > 0.0) r.numbers["rise_time_convective"] = in.rise_time;
    if (in.unit_time > 0.0) r.numbers["unit_time_convective"] = in.unit_time;
  } else {
    r.texts["equation"] = "eq5";
    r.numbers["a1"] = in.a1;
    r.numbers["a2"] = in.a2;
    r.numbers["a3"] = in.a3;
    r.numbers["theta0_rad"] = in.theta.front();
  }
  r.series = {{"t", "s", in.t}, {"s", "1", s}, {"theta", "rad", in.theta}};
  if (!in.theta_dot.empty()) r.series.push_back({"theta_dot", "rad/s", in.theta_dot});
  if (!in.theta_ddot.empty()) r.series.push_back({"theta_ddot", "rad/s^2", in.theta_ddot});
  r.series.push_back({"c_a", "1", in.c_a});
  r.series.push_back({"c_n", "1", in.c_n});
  if (!in.c_m.empty()) r.series.push_back({"c_m", "1", in.c_m});
  if (const auto problem = r.validate()) throw std::invalid_argument(*problem);
  return r;
}

}  // namespace rom
