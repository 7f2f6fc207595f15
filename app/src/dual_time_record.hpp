#pragma once
// The inner iterations' settings that every time-accurate run record carries, shared by
// `pararom steady` and `pararom generate` (private to the app; datasets/SCHEMA.md).

#include "datasets/dataset_file.hpp"
#include "rans/unsteady_solver.hpp"

namespace app {

inline void record_inner_iterations(const rans::DualTimeOptions& o, datasets::RunRecord& record) {
  record.texts["inner_solver"] = rans::to_string(o.inner);
  record.numbers["sub_iteration_cfl"] = o.cfl;
  record.numbers["limiter_updates"] = o.limiter_updates;
  record.numbers["turbulence_relaxation"] = o.turbulence_relaxation;
}

}  // namespace app
