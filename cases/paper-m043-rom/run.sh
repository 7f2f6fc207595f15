#!/bin/bash
# ROMs at the paper's subsonic demonstration point: the RANS campaign (campaign.toml: steady
# sweep, two sines, a step and a chirp for training; a sine and a free Eq. (5) response held
# out), then pararom fit on the training runs and pararom validate against the held-out ones.
# About 20 minutes on 2 cores. PARAROM and OUT may be set.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
PARAROM=${PARAROM:-$root/build/release/app/pararom}
out=${OUT:-$root/out/paper-m043-rom}
mkdir -p "$out"
"$PARAROM" generate "$here/campaign.toml" -o "$out/campaign"
"$PARAROM" fit "$out/campaign/dataset.h5" -o "$out/models.h5"
# validate exits non-zero when a model fails its thresholds: the report is written all the same.
"$PARAROM" validate "$out/models.h5" "$out/campaign/dataset.h5" -o "$out/validation" ||
  echo "run.sh: some models fail their validation thresholds (see $out/validation)"
