# Shell helpers for the cases' run.sh scripts: numbers out of a pararom dataset with h5dump
# (package hdf5-tools). Source it: `. "$root/cases/lib/h5.sh"`.

h5_attr() {  # h5_attr FILE RUN NAME: an attribute of a run, full precision (empty if none)
  { h5dump -m %.17g -a "/runs/$2/$3" "$1" 2>/dev/null || true; } |
    awk '/\(0\):/ {sub(/^[^:]*: */, ""); gsub(/"/, ""); print; exit}'
}
h5_series() {  # h5_series FILE RUN SERIES: a run's series, one value per line
  h5dump -A 0 -y -m %.17g -d "/runs/$2/$3" "$1" | sed -n '/DATA {/,/}/p' | tr -s ' ,' '\n\n' |
    grep -E '^-?[0-9.]'
}
h5_mean() {  # h5_mean FILE RUN SERIES: the mean of a run's series
  h5_series "$1" "$2" "$3" | awk '{s += $1; n++} END {if (n) printf "%.4g", s / n}'
}
h5_extrema() {  # h5_extrema FILE RUN: the extrema of theta (deg) with their s = t U/D
  paste <(h5_series "$1" "$2" s) <(h5_series "$1" "$2" theta) | awk '
    {s[NR] = $1; th[NR] = $2 * 57.29577951308232}
    END {for (i = 2; i < NR; i++)
           if ((th[i] - th[i-1]) * (th[i+1] - th[i]) < 0) printf " %+.2f (%.1f)", th[i], s[i]}'
}
