#!/bin/bash
# The paper's Section III check on a body with linear aerodynamics (laminar cylinder, M 0.2,
# Re_D 20, on a pivot 1 D upstream): stage 1 (forced.toml) measures the forced sine's first
# harmonic and Eq. (5)'s A1, A2; stage 2 (free-template.toml.in) runs, for each A3 in A3S
# (default "0.25 0.5 1"), strongly coupled free responses with A1 as measured, A1 - 10 % and
# A1 + 10 % of |A1|, A1 with unrelaxed exchanges and A1 loosely coupled, and prints a table per A3.
# About 6 minutes on 2 cores. PARAROM, OUT, A3S and OMP_NUM_THREADS may be set.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
PARAROM=${PARAROM:-$root/build/release/app/pararom}
out=${OUT:-$root/out/cylinder-m02-coupled}
a3s=${A3S:-0.25 0.5 1}
mkdir -p "$out"

attr() {  # attr FILE RUN NAME: an attribute of a run (empty if none)
  { h5dump -m %.17g -a "/runs/$2/$3" "$1" 2>/dev/null || true; } |
    awk '/\(0\):/ {sub(/^[^:]*: */, ""); gsub(/"/, ""); print; exit}'
}
last() {  # last FILE RUN SERIES: the last value of a run's series
  h5dump -A 0 -y -m %.17g -d "/runs/$2/$3" "$1" | sed -n '/DATA {/,/}/p' | tr -s ' ,' '\n\n' |
    grep -E '^-?[0-9.]' | tail -1
}
mean() {  # mean FILE RUN SERIES: the mean of a run's series
  h5dump -A 0 -y -m %.17g -d "/runs/$2/$3" "$1" | sed -n '/DATA {/,/}/p' | tr -s ' ,' '\n\n' |
    grep -E '^-?[0-9.]' | awk '{s += $1; n++} END {if (n) printf "%.1f", s / n}'
}

"$PARAROM" generate "$here/forced.toml" -o "$out/forced"
forced="$out/forced/dataset.h5"
a1=$(attr "$forced" sine-k0.4 harmonic.a1_convective)
a2=$(attr "$forced" sine-k0.4 harmonic.a2_convective)
k=$(attr "$forced" sine-k0.4 reduced_frequency)
echo
printf "forced sine k %.3g, 3 deg: c_n %.5f per rad in phase, %.5f out of phase; for A3 = 1:" \
  "$k" "$(attr "$forced" sine-k0.4 harmonic.c_n_in_phase_per_rad)" \
  "$(attr "$forced" sine-k0.4 harmonic.c_n_out_of_phase_per_rad)"
printf " A1 %.5f (single cycles %.5f to %.5f), A2 %.5f\n" "$a1" \
  "$(attr "$forced" sine-k0.4 harmonic.a1_cycle_min_convective)" \
  "$(attr "$forced" sine-k0.4 harmonic.a1_cycle_max_convective)" "$a2"

# The quasi-static slope of c_n per rad (steady 0 and 2 deg): Eq. (5) keeps a static margin
# A2 - A3 slope > 0 only while A3 (a_k - slope) > -k^2, a_k the in-phase part at k.
slope=$(awk -v c0="$(last "$forced" steady-0 c_n)" -v c2="$(last "$forced" steady-2 c_n)" \
  'BEGIN {printf "%.17g", (c2 - c0) / (2 * 3.14159265358979 / 180)}')
printf "quasi-static slope of c_n: %.5f per rad\n" "$slope"

for a3 in $a3s; do
  # Eq. (5) with A3: A1 = A3 b / k and A2 = k^2 + A3 a for the harmonic's parts a, b per rad.
  read -r s_a1 s_a2 less more < <(awk -v a1="$a1" -v a2="$a2" -v k="$k" -v a3="$a3" 'BEGIN {
    x = a3 * a1; y = k * k + a3 * (a2 - k * k); m = (x < 0 ? -x : x);
    printf "%.17g %.17g %.17g %.17g\n", x, y, x - 0.1 * m, x + 0.1 * m}')
  sed -e "s|@A1@|$s_a1|; s|@A2@|$s_a2|; s|@A3@|$a3|g; s|@A1_LESS@|$less|; s|@A1_MORE@|$more|" \
    -e "s|@MESH@|$root/cases/cylinder-euler/cylinder.msh|" "$here/free-template.toml.in" \
    > "$out/free-a3-$a3.toml"
  dir="$out/free-a3-$a3"
  mkdir -p "$dir/checkpoints"
  cp -n "$out/forced/checkpoints/steady-0mdeg.h5" "$dir/checkpoints/" 2>/dev/null || true
  # A failed run (a diverging response or coupling) is recorded with its reason; generate exits
  # non-zero after the others and the table is printed all the same.
  "$PARAROM" generate "$out/free-a3-$a3.toml" -o "$dir" ||
    echo "run.sh: a free run failed (its reason and last state are in $dir); the table follows"
  file="$dir/dataset.h5"
  echo
  printf "A3 = %s: A1 %.5f, A2 %.5f (the forced period %.2f); static margin A2 - A3 slope %+.4f\n" \
    "$a3" "$s_a1" "$s_a2" "$(awk -v k="$k" 'BEGIN {print 2 * 3.14159265358979 / k}')" \
    "$(awk -v a2="$s_a2" -v a3="$a3" -v m="$slope" 'BEGIN {print a2 - a3 * m}')"
  printf "| run | A1 | period (t U/D) | peaks x per cycle | damping ratio | verdict | sub-iterations per step |\n"
  printf "| --- | --- | --- | --- | --- | --- | --- |\n"
  for run in free-a1 free-a1-less free-a1-more free-a1-plain free-a1-loose; do
    growth=$(attr "$file" $run response.growth_per_cycle)
    if [ -z "$growth" ]; then
      printf "| %s | %.5g | failed: %s | | | | |\n" "$run" "$(attr "$file" $run a1)" \
        "$(attr "$file" $run failure_message)"
      continue
    fi
    printf "| %s | %.5g | %.4g | %.4f | %+.4f | %s | %s |\n" "$run" "$(attr "$file" $run a1)" \
      "$(attr "$file" $run response.period_convective)" "$growth" \
      "$(attr "$file" $run response.damping_ratio)" "$(attr "$file" $run response.verdict)" \
      "$(mean "$file" $run sub_iterations)"
  done
done
