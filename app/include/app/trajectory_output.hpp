#pragma once
// Trajectory results as files: a `trajectory` run record in a dataset file (HDF5, SCHEMA.md) and
// a CSV table with the same columns.

#include <filesystem>

#include "app/case_file.hpp"
#include "datasets/dataset_file.hpp"
#include "dynamics/trajectory.hpp"

namespace app {

/// The run record of one simulated trajectory (kind "trajectory", SI series, degrees nowhere).
datasets::RunRecord trajectory_record(const std::string& run_id, const SimulateCase& c,
                                      const dynamics::TrajectoryResult& result);

/// The case-level attributes written under /case for a trajectory case.
datasets::CaseAttributes case_attributes(const SimulateCase& c);

/// Writes the record's series as CSV columns (header with units), atomically (tmp + rename).
void write_csv(const std::filesystem::path& file, const datasets::RunRecord& record);

}  // namespace app
