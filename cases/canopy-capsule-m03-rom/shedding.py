"""The shedding's Strouhal number and loads of forced runs held at an angle, per dataset.

Usage: /usr/bin/python3 shedding.py [--from S] DATASET.h5... (Debian's python3 with python3-h5py).

For every forced run of each dataset, over s >= S (default 15, after the wake has grown): the
mean and standard deviation of c_n and c_a, the largest peak of c_n's periodogram (Hann window,
zero-padded eightfold, refined by a parabola through the log powers) as St = f D / U, the share
of c_n's fluctuation power within 0.8-1.25 of that frequency, and the number of its cycles in the
window.
"""
import sys

import h5py
import numpy as np


def peak(x, ds):
    n = len(x)
    x = x - x.mean()
    power = np.abs(np.fft.rfft(x * np.hanning(n), 8 * n)) ** 2
    f = np.fft.rfftfreq(8 * n, ds)
    lowest = 2.0 / (n * ds)  # two periods in the window
    power[f < lowest] = 0.0
    i = int(np.argmax(power))
    offset = 0.0
    if 0 < i < len(power) - 1 and min(power[i - 1], power[i + 1]) > 0.0:
        a, b, c = np.log(power[i - 1 : i + 2])
        if a - 2 * b + c < 0.0:
            offset = 0.5 * (a - c) / (a - 2 * b + c)
    st = (i + offset) * (f[1] - f[0])
    band = (f >= 0.8 * st) & (f <= 1.25 * st)
    return st, power[band].sum() / power.sum()


def main(argv):
    start = 15.0
    if len(argv) >= 2 and argv[0] == "--from":
        start = float(argv[1])
        argv = argv[2:]
    if not argv:
        sys.exit("usage: shedding.py [--from S] DATASET.h5...")
    for path in argv:
        with h5py.File(path, "r") as f:
            for run_id, run in f["runs"].items():
                if run.attrs.get("kind", "") not in (b"forced", "forced") or "s" not in run:
                    continue
                s, c_n, c_a = run["s"][()], run["c_n"][()], run["c_a"][()]
                dt = float(run.attrs["time_step_convective"])
                kept = s >= start
                if kept.sum() < 16:
                    print(f"{path} {run_id}: fewer than 16 samples after s = {start:g}")
                    continue
                st, share = peak(c_n[kept], dt)
                cycles = st * (s[kept][-1] - s[kept][0])
                print(f"{path} {run_id}: dt {dt:g}, s {s[kept][0]:.1f}-{s[kept][-1]:.1f}: "
                      f"St {st:.4f} ({share * 100:.0f} % of the power near it, {cycles:.1f} "
                      f"cycles); c_n {c_n[kept].mean():+.4f} ± {c_n[kept].std():.4f}; "
                      f"c_a {c_a[kept].mean():.4f} ± {c_a[kept].std():.4f}")


if __name__ == "__main__":
    main(sys.argv[1:])
