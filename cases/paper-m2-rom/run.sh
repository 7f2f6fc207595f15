#!/bin/bash
# ROMs at the paper's supersonic demonstration point (M 2, Mars CO2): the RANS campaign
# (campaign.toml: steady states to 10 deg, two sines and a step for training, a sine held out),
# pararom fit on the training runs and pararom validate against the held-out sine; then, when the
# RANS descent of ../paper-m2-descent exists (DESCENT=..., default its run.sh's output), the ROMs
# flown along it in closed loop (Eq. 1 with translation). About 25 minutes on 2 cores.
# PARAROM, OUT, DESCENT and DESCENT_DAMPED may be set.
# `run.sh amplitudes`: the sines of 5 and 10 deg of amplitudes.toml instead, and their first
# harmonics against the self-excited fluctuation (harmonics.py: Debian's /usr/bin/python3 with
# python3-h5py, which scripts/setup.sh installs). About 12 minutes on 2 cores.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
PARAROM=${PARAROM:-$root/build/release/app/pararom}
out=${OUT:-$root/out/paper-m2-rom}
descent=${DESCENT:-$root/out/paper-m2-descent/undamped/dataset.h5}
mkdir -p "$out"
if [ "${1:-}" = amplitudes ]; then
  "$PARAROM" generate "$here/amplitudes.toml" -o "$out/amplitudes"
  /usr/bin/python3 "$here/harmonics.py" "$out/amplitudes/dataset.h5"
  "$PARAROM" fit "$out/amplitudes/dataset.h5" -o "$out/amplitudes-models.h5"
  exit 0
fi
"$PARAROM" generate "$here/campaign.toml" -o "$out/campaign"
"$PARAROM" fit "$out/campaign/dataset.h5" -o "$out/models.h5"
# validate exits non-zero when a model fails its thresholds: the report is written all the same.
"$PARAROM" validate "$out/models.h5" "$out/campaign/dataset.h5" -o "$out/validation" ||
  echo "run.sh: some models fail their validation thresholds (see $out/validation)"
if [ -f "$descent" ]; then
  echo "== ROMs against the RANS descent $descent"
  "$PARAROM" validate "$out/models.h5" "$descent" -o "$out/descent-validation" ||
    echo "run.sh: the ROMs fail their thresholds on the descent (see $out/descent-validation)"
else
  echo "run.sh: no RANS descent at $descent (bash cases/paper-m2-descent/run.sh makes it)"
fi
# The descent with structural damping, which ../paper-m2-descent/run.sh writes beside it.
damped=${DESCENT_DAMPED:-$(dirname "$(dirname "$descent")")/damped/dataset.h5}
if [ -f "$damped" ]; then
  echo "== ROMs against the damped RANS descent $damped"
  "$PARAROM" validate "$out/models.h5" "$damped" -o "$out/damped-validation" ||
    echo "run.sh: the ROMs fail their thresholds on the damped descent (see $out/damped-validation)"
fi
