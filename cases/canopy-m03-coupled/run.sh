#!/bin/bash
# The paper's Section III check on pararom's 2D canopy (M 0.3, Re_D 2e6, SA, coarse mesh):
# stage 1 (forced.toml) measures the forced sine's phase lead and Eq. (5)'s A1, A2; stage 2
# (free-template.toml.in with those numbers) runs three strongly coupled free responses: A1 as
# measured, A1 - 10 % and A1 + 10 % of |A1|, and A1 loosely coupled. Prints the table of README.md. About 15 minutes on
# 2 cores. `run.sh timestep` runs the time-step study (timestep.toml), `run.sh impulsive` its
# impulsive start down to dt U/D 0.00625 (impulsive.toml, ~3 min). PARAROM, OUT and
# OMP_NUM_THREADS may be set; LEVEL=medium (or fine) runs the check on that mesh level instead of
# the coarse one, CYCLES=7.5 forces the sine for that many cycles instead of 3.5 (the harmonic is
# taken over all whole cycles after the first); their case files are written into OUT.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
PARAROM=${PARAROM:-$root/build/release/app/pararom}
out=${OUT:-$root/out/canopy-m03-coupled}
mkdir -p "$out"

attr() {  # attr FILE RUN NAME: a numeric attribute of a run, full precision (empty if none)
  { h5dump -m %.17g -a "/runs/$2/$3" "$1" 2>/dev/null || true; } | awk '/\(0\):/ {print $2}'
}
series() {  # series FILE RUN SERIES: a run's series, one value per line
  h5dump -A 0 -y -m %.17g -d "/runs/$2/$3" "$1" | sed -n '/DATA {/,/}/p' | tr -s ' ,' '\n\n' |
    grep -E '^-?[0-9.]'
}
last() {  # last FILE RUN SERIES: the last value of a run's series
  series "$1" "$2" "$3" | tail -1
}

theta_at() {  # theta_at FILE RUN S: theta of a run at s = S (the whole series read: no SIGPIPE)
  paste <(series "$1" "$2" s) <(series "$1" "$2" theta) |
    awk -v t="$3" '!done && $1 > t - 1e-6 && $1 < t + 1e-6 {printf "%.8f", $2; done = 1}'
}
generate_from_forced() {  # generate_from_forced NAME: NAME.toml into OUT/NAME, from the forced
  # stage's steady start when there is one (the same mesh and solver).
  mkdir -p "$out/$1/checkpoints"
  if [ -f "$out/forced/checkpoints/steady-0mdeg.h5" ]; then
    cp -n "$out/forced/checkpoints/steady-0mdeg.h5" "$out/$1/checkpoints/" || true
  fi
  "$PARAROM" generate "$here/$1.toml" -o "$out/$1"
}

if [ "${1:-}" = "timestep" ]; then
  # The time-step study (timestep.toml): theta at s = 15.6 for dt U/D = 0.4 ... 0.05.
  generate_from_forced timestep
  file="$out/timestep/dataset.h5"
  at() { theta_at "$file" "$1" "$2"; }
  table() {  # table PREFIX "STEPS" "TIMES": theta at the times for each step, and the orders
    local prefix=$1 steps=$2 times=$3
    printf "\n| dt U/D |"; for t in $times; do printf " theta(%s) |" "$t"; done
    printf " R* drop per step (mean) |\n| --- |"; for t in $times; do printf " --- |"; done
    printf " --- |\n"
    for ds in $steps; do
      printf "| %s |" "$ds"
      for t in $times; do printf " %s |" "$(at "$prefix$ds" "$t")"; done
      printf " %.2f |\n" "$(attr "$file" "$prefix$ds" sub_iteration_drop.mean)"
    done
    for t in $times; do
      printf "theta(%s): differences and observed orders over the halvings:" "$t"
      local values=""; for ds in $steps; do values="$values $(at "$prefix$ds" "$t")"; done
      echo "$values" | awk '{for (i = 1; i < NF; i++) d[i] = $(i + 1) - $i;
        for (i = 1; i < NF; i++) printf " %.2e", d[i];
        for (i = 1; i + 1 < NF; i++) if (d[i] * d[i + 1] > 0) printf "  p=%.2f", log(d[i] / d[i + 1]) / log(2);
        else printf "  p=n/a"; print ""}'
    done
  }
  echo "Impulsive start (initial rate 0.034907, the paper's start):"
  table free-dt "0.4 0.2 0.1 0.05 0.025" "0.4 4 15.6"
  echo
  echo "Smooth start (released from the steady state at 2 deg):"
  table release-dt "0.2 0.1 0.05 0.025" "4 8"
  exit 0
fi

if [ "${1:-}" = "impulsive" ]; then
  # The impulsive start down to dt U/D = 0.00625 (impulsive.toml): theta at s = 0.4, 1, 2.
  generate_from_forced impulsive
  file="$out/impulsive/dataset.h5"
  at() { theta_at "$file" "$1" "$2"; }
  steps="0.1 0.05 0.025 0.0125 0.00625"
  printf "\n| dt U/D | theta(0.4) | theta(1) | theta(2) |\n| --- | --- | --- | --- |\n"
  for ds in $steps; do
    printf "| %s | %s | %s | %s |\n" "$ds" "$(at "impulsive-dt$ds" 0.4)" "$(at "impulsive-dt$ds" 1)" \
      "$(at "impulsive-dt$ds" 2)"
  done
  for t in 0.4 1 2; do
    printf "theta(%s): differences and observed orders over the halvings:" "$t"
    values=""; for ds in $steps; do values="$values $(at "impulsive-dt$ds" "$t")"; done
    echo "$values" | awk '{for (i = 1; i < NF; i++) d[i] = $(i + 1) - $i;
      for (i = 1; i < NF; i++) printf " %.3e", d[i];
      for (i = 1; i + 1 < NF; i++) if (d[i] * d[i + 1] > 0) printf "  p=%.2f", log(d[i] / d[i + 1]) / log(2);
      else printf "  p=n/a"; print ""}'
  done
  exit 0
fi

level=${LEVEL:-coarse}
cycles=${CYCLES:-3.5}
forced_case="$here/forced.toml"
free_template="$here/free-template.toml.in"
if [ "$level" != coarse ] || [ "$cycles" != 3.5 ]; then
  for f in forced.toml free-template.toml.in; do
    sed -e "s/^level = \"coarse\"/level = \"$level\"/" -e "s/^cycles = 3.5/cycles = $cycles/" \
      "$here/$f" > "$out/$level-$f"
    grep -q "^level = \"$level\"" "$out/$level-$f" || { echo "run.sh: no mesh level in $f" >&2; exit 1; }
  done
  grep -q "^cycles = $cycles" "$out/$level-forced.toml" || { echo "run.sh: no cycles in forced.toml" >&2; exit 1; }
  forced_case="$out/$level-forced.toml"
  free_template="$out/$level-free-template.toml.in"
fi
"$PARAROM" generate "$forced_case" -o "$out/forced"

forced="$out/forced/dataset.h5"
a1=$(attr "$forced" sine-k0.4 harmonic.a1_convective)
a2=$(attr "$forced" sine-k0.4 harmonic.a2_convective)
lead=$(attr "$forced" sine-k0.4 harmonic.c_n_phase_lead_deg)
less=$(awk -v a="$a1" 'BEGIN {printf "%.17g", a - 0.1 * (a < 0 ? -a : a)}')
more=$(awk -v a="$a1" 'BEGIN {printf "%.17g", a + 0.1 * (a < 0 ? -a : a)}')
sed -e "s/@A1@/$a1/; s/@A2@/$a2/; s/@A1_LESS@/$less/; s/@A1_MORE@/$more/" \
  "$free_template" > "$out/free.toml"
# The free runs start from the same steady state as the forced one (same mesh and solver).
mkdir -p "$out/free/checkpoints"
cp -n "$out/forced/checkpoints/steady-0mdeg.h5" "$out/free/checkpoints/" 2>/dev/null || true
# A run that fails (a diverging response) is recorded as failed and generate exits non-zero after
# the others: the table is printed all the same.
"$PARAROM" generate "$out/free.toml" -o "$out/free" ||
  echo "run.sh: a free run failed (its reason and last state are in $out/free); the table follows"

free="$out/free/dataset.h5"
a1_lo=$(attr "$forced" sine-k0.4 harmonic.a1_cycle_min_convective)
a1_hi=$(attr "$forced" sine-k0.4 harmonic.a1_cycle_max_convective)
echo
echo "forced sine k 0.4, 5 deg: C_N leads theta by $lead deg; A1 $a1 (single cycles $a1_lo to $a1_hi), A2 $a2 (per unit t U/D)"
printf "| run | A1 | period (t U/D) | peaks x per cycle | damping ratio |\n| --- | --- | --- | --- | --- |\n"
for run in free-a1 free-a1-less free-a1-more free-a1-loose; do
  growth=$(attr "$free" $run response.growth_per_cycle)
  if [ -z "$growth" ]; then
    printf "| %s | %.5g | failed | failed | failed |\n" "$run" "$(attr "$free" $run a1)"
    continue
  fi
  printf "| %s | %.5g | %.4g | %.4f | %+.4f |\n" "$run" "$(attr "$free" $run a1)" \
    "$(attr "$free" $run response.period_convective)" "$growth" \
    "$(attr "$free" $run response.damping_ratio)"
done
