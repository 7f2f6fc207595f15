#!/bin/bash
# ROMs of the paper's validation configuration (canopy + capsule, M 0.3, Re_D 2e6; campaign.toml):
# the RANS campaign (training and held-out runs), pararom fit on the training runs, pararom
# validate against the held-out sine and free response; the sines' harmonics beside the
# shedding's fluctuation. About 20 minutes on 2 cores.
# PARAROM and OUT may be set. FLEXIBLE=1: the same campaign on the canopy breathing by Eq. (4) at
# the paper's subsonic dynamic pressure (density 0.0141 kg/m^3, as ../canopy-capsule-m03-coupled),
# into out/canopy-capsule-m03-rom-flexible.
# `run.sh timestep`: the shedding at 2 deg held, at dt U/D = 0.1, 0.05 and 0.025 (timestep.toml,
# shedding.py), into out/canopy-capsule-m03-rom-timestep; about 10 minutes on 2 cores.
# LIMITER_UPDATES, TURBULENCE_RELAXATION, SUB_ITERATIONS, SUB_ITERATION_DROP_ORDERS: those
# [unsteady] keys for every step; DTS="0.1 0.05 0.025 0.01": the time steps (those three by
# default; 0.01 adds about 6 minutes).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
PARAROM=${PARAROM:-$root/build/release/app/pararom}
if [ "${1:-}" = timestep ]; then
  out=${OUT:-$root/out/canopy-capsule-m03-rom-timestep}
  mkdir -p "$out"
  sets=()
  for dt in ${DTS:-0.1 0.05 0.025}; do
    sed -e "s/^time_step_convective = .*/time_step_convective = $dt/" \
        -e "s/^name = .*/name = \"canopy-capsule-m03-rom-timestep-$dt\"/" \
        "$here/timestep.toml" > "$out/timestep-$dt.toml"
    # The inner iterations' settings, each on a line of [unsteady] after its cfl line.
    for key in limiter_updates turbulence_relaxation sub_iterations sub_iteration_drop_orders; do
      value=$(printenv "${key^^}" || true)
      [ -n "$value" ] || continue
      sed -i -e "/^$key = /d" -e "s/^cfl = 100.0$/&\n$key = $value/" "$out/timestep-$dt.toml"
      grep -q "^$key = $value$" "$out/timestep-$dt.toml" ||
        { echo "run.sh: no cfl line in timestep.toml" >&2; exit 1; }
    done
    "$PARAROM" generate "$out/timestep-$dt.toml" -o "$out/dt-$dt" | grep -v " step " || true
    sets+=("$out/dt-$dt/dataset.h5")
  done
  /usr/bin/python3 "$here/shedding.py" "${sets[@]}" | tee "$out/shedding.txt"
  exit 0
fi
campaign="$here/campaign.toml"
if [ -n "${FLEXIBLE:-}" ]; then
  out=${OUT:-$root/out/canopy-capsule-m03-rom-flexible}
  mkdir -p "$out"
  sed -e 's/^checkpoint_every = 100$/&\nflexible = true\ndensity_kg_m3 = 0.0141/' \
      -e 's/^name = "canopy-capsule-m03-rom"$/name = "canopy-capsule-m03-rom-flexible"/' \
      "$campaign" > "$out/campaign.toml"
  grep -q '^flexible = true' "$out/campaign.toml" || { echo "run.sh: no checkpoint line" >&2; exit 1; }
  campaign="$out/campaign.toml"
else
  out=${OUT:-$root/out/canopy-capsule-m03-rom}
fi
mkdir -p "$out"
# A failed run (a diverging free response) is recorded with its reason; fit skips it.
"$PARAROM" generate "$campaign" -o "$out/campaign" ||
  echo "run.sh: a run of the campaign failed (see above); fitting the complete ones"
# The sines' first harmonics against the shedding's fluctuation (Debian's /usr/bin/python3 with
# python3-h5py, which scripts/setup.sh installs).
/usr/bin/python3 "$root/cases/paper-m2-rom/harmonics.py" "$out/campaign/dataset.h5" |
  tee "$out/harmonics.txt"
"$PARAROM" fit "$out/campaign/dataset.h5" -o "$out/models.h5" | tee "$out/fit.txt"
# validate exits non-zero when a model fails its thresholds: the report is written all the same.
"$PARAROM" validate "$out/models.h5" "$out/campaign/dataset.h5" -o "$out/validation" ||
  echo "run.sh: some models fail their validation thresholds (see $out/validation)"
