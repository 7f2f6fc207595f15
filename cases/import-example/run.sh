#!/usr/bin/env bash
# Bring your own RANS data: a campaign handed over as CSV files (here written from a synthetic
# dataset with coloured noise, so that the answer is known) imported, fitted and validated.
# Usage: bash cases/import-example/run.sh   (OUT=folder to choose where; default out/import-example)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
top="$(cd "$here/../.." && pwd)"
pararom="$top/build/release/app/pararom"
out="${OUT:-$top/out/import-example}"
rm -rf "$out" && mkdir -p "$out"
"$pararom" synthetic "$out/synthetic.h5" --noise-correlation 0.9 --seed 3
/usr/bin/python3 "$here/export_csv.py" "$out/synthetic.h5" "$out/csv"
"$pararom" import "$out/csv/campaign.toml" -o "$out/dataset.h5"
"$pararom" fit "$out/dataset.h5" -o "$out/model.h5" | tee "$out/fit.txt"
"$pararom" validate "$out/model.h5" "$out/dataset.h5" -o "$out/report" | tee "$out/validate.txt"
