#!/usr/bin/env bash
# The Monte-Carlo benchmark: a ROM of a statically stable synthetic canopy (pararom synthetic
# --stable, fitted by pararom fit), then 10 000 dispersed 60 s descents with it (case.toml),
# three times on all threads and once on one; prints each study's wall time.
# Usage: bash cases/montecarlo-mars-subsonic/run.sh [wake]   (PARAROM, OUT may be set)
# wake: the same canopy with a wake that sheds by itself (pararom synthetic --stable --wake);
# its indicial and wake-oscillator ROMs fly the same 10 000 descents, alternately, twice each.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
pararom="${PARAROM:-$here/../../build/release/app/pararom}"
out="${OUT:-out}/montecarlo-mars-subsonic"
mkdir -p "$out"
if [ "${1:-}" = wake ]; then
  "$pararom" synthetic --stable --wake "$out/synthetic-wake.h5" > "$out/synthetic-wake.log"
  "$pararom" fit "$out/synthetic-wake.h5" -o "$out/model-wake.h5" | grep "wake-oscillator at"
  sed -e 's/^model = "indicial"/model = "wake-oscillator"/' "$here/case.toml" > "$out/case-wake.toml"
  for run in 1 2; do
    for family in indicial wake; do
      case_file="$here/case.toml"
      [ "$family" = wake ] && case_file="$out/case-wake.toml"
      echo "== $family"
      "$pararom" montecarlo "$out/model-wake.h5" "$case_file" -o "$out/study-$family" |
        grep -E "descents in|confidence"
    done
  done
  exit 0
fi
"$pararom" synthetic --stable "$out/synthetic.h5" > "$out/synthetic.log"
"$pararom" fit "$out/synthetic.h5" -o "$out/model.h5" > "$out/fit.log"
for run in 1 2 3; do
  "$pararom" montecarlo "$out/model.h5" "$here/case.toml" -o "$out/study" | grep -E "descents in|confidence"
done
"$pararom" montecarlo "$out/model.h5" "$here/case.toml" -o "$out/study-1-thread" --threads 1 |
  grep -E "descents in"
cmp "$out/study/montecarlo.csv" "$out/study-1-thread/montecarlo.csv" &&
  echo "one thread and all threads: the same samples and results (montecarlo.csv identical)"
