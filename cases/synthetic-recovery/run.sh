#!/usr/bin/env bash
# The recovery study: 20 synthetic campaigns of the harder kind (three training Mach numbers and
# a held-out one, Mach-varying lags, AR(1) noise of rho 0.95, a cubic static curve,
# amplitude-dependent damping), each fitted with every ROM family and validated against its
# held-out runs. Prints every held-out run's c_n NRMSE against its noise floor and the summary.
# Usage: bash cases/synthetic-recovery/run.sh   (STUDY_SEEDS=N for fewer campaigns,
# STUDY_VERBOSE=1 for every parameter against the truth)
set -euo pipefail
top="$(cd "$(dirname "$0")/../.." && pwd)"
"$top/build/release/tests/pararom_tests" "[.recovery-study]"
