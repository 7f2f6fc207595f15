#!/bin/bash
# The paper's validation configuration (canopy + capsule, M 0.3, Re_D 2e6, SA, medium 2D mesh)
# through the Section III check, rigid and flexible. Stage 1: the forced sine of forced.toml on the
# rigid canopy and on the canopy breathing by Eq. (4) at the paper's subsonic dynamic pressure,
# side by side: phase lead and Eq. (5)'s A1, A2. Stage 2 (free-template.toml.in filled in with the
# rigid canopy's A1, A2), four strongly coupled free responses side by side: A1, A1 - 10 % and
# A1 + 10 % of |A1| on the rigid canopy, A1 on the breathing one. Prints README.md's tables.
# Each generate runs on OMP_NUM_THREADS threads (default 1: the runs of a stage share the cores);
# about 15 minutes on 2 cores. PARAROM and OUT may be set.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
PARAROM=${PARAROM:-$root/build/release/app/pararom}
out=${OUT:-$root/out/canopy-capsule-m03-coupled}
mkdir -p "$out"
. "$root/cases/lib/h5.sh"

# Breathing (Eq. 4) at the paper's subsonic q = 73.5 Pa (rho 0.0141 kg/m^3 at U = 102 m/s;
# t = 0.1 mm, E = 90 MPa by default): inserted into a case's [system] table.
flexible() {  # flexible IN OUT: IN with the canopy breathing
  sed -e 's/^checkpoint_every = 100$/&\nflexible = true\ndensity_kg_m3 = 0.0141/' \
    -e '/-flexible"$/!s/^name = "\(.*\)"$/name = "\1-flexible"/' "$1" > "$2"
  grep -q '^flexible = true' "$2" || { echo "run.sh: no [system] checkpoint line in $1" >&2; exit 1; }
}
export OMP_NUM_THREADS=${OMP_NUM_THREADS:-1}
generate() {  # generate CASE DIR [START]: a campaign into DIR (log DIR/log.txt), from the steady
  # start START if given. A failed run (a diverging response) is recorded with its reason and
  # last state; generate exits non-zero, and the tables are printed all the same.
  mkdir -p "$2/checkpoints"
  if [ -n "${3:-}" ] && [ -f "$3" ]; then cp -n "$3" "$2/checkpoints/" || true; fi
  echo "run.sh: generate $1 -> $2 (progress in $2/log.txt)"
  "$PARAROM" generate "$1" -o "$2" > "$2/log.txt" 2>&1 ||
    echo "run.sh: a run of $1 failed: $(grep -m1 FAILED "$2/log.txt" || tail -1 "$2/log.txt")"
}
harmonic() {  # harmonic FILE: the forced sine's first harmonic, one line
  printf "C_N %+.4f per rad in phase, %+.4f out of phase, lead %.2f deg; A1 %.5f (single cycles %.4f to %.4f), A2 %.5f\n" \
    "$(h5_attr "$1" sine-k0.4 harmonic.c_n_in_phase_per_rad)" \
    "$(h5_attr "$1" sine-k0.4 harmonic.c_n_out_of_phase_per_rad)" \
    "$(h5_attr "$1" sine-k0.4 harmonic.c_n_phase_lead_deg)" \
    "$(h5_attr "$1" sine-k0.4 harmonic.a1_convective)" \
    "$(h5_attr "$1" sine-k0.4 harmonic.a1_cycle_min_convective)" \
    "$(h5_attr "$1" sine-k0.4 harmonic.a1_cycle_max_convective)" \
    "$(h5_attr "$1" sine-k0.4 harmonic.a2_convective)"
}
# Stage 1: the forced sine, rigid and breathing, side by side.
flexible "$here/forced.toml" "$out/flexible-forced.toml"
generate "$here/forced.toml" "$out/forced" &
generate "$out/flexible-forced.toml" "$out/flexible-forced" &
wait
forced="$out/forced/dataset.h5"
a1=$(h5_attr "$forced" sine-k0.4 harmonic.a1_convective)
a2=$(h5_attr "$forced" sine-k0.4 harmonic.a2_convective)
[ -n "$a1" ] && [ -n "$a2" ] || { echo "run.sh: the forced sine gave no A1, A2" >&2; exit 1; }
echo
echo "steady start: $(h5_attr "$forced" sine-k0.4 start_orders_dropped) orders in $(h5_attr "$forced" sine-k0.4 start_iterations) iterations; c_a $(h5_attr "$forced" steady-0 c_a) c_n $(h5_attr "$forced" steady-0 c_n)"
echo "rigid forced sine k 0.4, 5 deg: $(harmonic "$forced")"
echo "breathing forced sine:          $(harmonic "$out/flexible-forced/dataset.h5")"
if awk -v a="$a1" 'BEGIN {exit !(a <= 0)}'; then
  # The loads lag the motion: Eq. (5)'s A1 = out-of-phase part / k is a negative structural
  # damping, with which the free runs grow by construction; the neutral check does not apply.
  echo "run.sh: A1 = $a1 <= 0 (C_N lags theta): no free runs; see README.md"
  exit 0
fi
read -r less more < <(awk -v a="$a1" 'BEGIN {m = a < 0 ? -a : a;
  printf "%.17g %.17g\n", a - 0.1 * m, a + 0.1 * m}')

# Stage 2: the free runs, each its own campaign, side by side, from the forced runs' steady starts.
free_case() {  # free_case ID A1: the template filled in, into OUT/ID.toml
  sed -e "s/@ID@/$1/g; s/@A1@/$2/; s/@A2@/$a2/" "$here/free-template.toml.in" > "$out/$1.toml"
}
free_case free-a1 "$a1"
free_case free-a1-less "$less"
free_case free-a1-more "$more"
free_case free-a1-flexible "$a1"
flexible "$out/free-a1-flexible.toml" "$out/free-a1-flexible.tmp"
mv "$out/free-a1-flexible.tmp" "$out/free-a1-flexible.toml"
for run in free-a1 free-a1-less free-a1-more; do
  generate "$out/$run.toml" "$out/$run" "$out/forced/checkpoints/steady-0mdeg.h5" &
done
generate "$out/free-a1-flexible.toml" "$out/free-a1-flexible" \
  "$out/flexible-forced/checkpoints/steady-0mdeg-flexible.h5" &
wait

echo
printf "| run | A1 | extrema of theta, deg (at s) | period (t U/D) | peaks x per cycle | verdict |\n"
printf "| --- | --- | --- | --- | --- | --- |\n"
for run in free-a1 free-a1-less free-a1-more free-a1-flexible; do
  file="$out/$run/dataset.h5"
  growth=$(h5_attr "$file" "$run" response.growth_per_cycle)
  printf "| %s | %.5g |%s | %s | %s | %s |\n" "$run" "$(h5_attr "$file" "$run" a1)" \
    "$(h5_extrema "$file" "$run")" "$(h5_attr "$file" "$run" response.period_convective)" \
    "${growth:-—}" "$(h5_attr "$file" "$run" response.verdict) $(h5_attr "$file" "$run" failure_message)"
done
