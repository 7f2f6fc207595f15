"""The shedding's Strouhal number and loads of forced runs held at an angle, per dataset.

Usage: /usr/bin/python3 shedding.py [--from S] DATASET.h5... (Debian's python3 with python3-h5py).

For every forced run of each dataset, over s >= S (default 15, after the wake has grown): the
mean and standard deviation of c_n and c_a, the largest peak of c_n's periodogram (Hann window,
zero-padded eightfold, refined by a parabola through the log powers) as St = f D / U, the share
of c_n's fluctuation power within 0.8-1.25 of that frequency, the number of its cycles in the
window, St again from the upward crossings of c_n's mean, and how far each step's
sub-iterations converged.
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


def crossings(x, s):
    """St from the upward crossings of c_n's mean (linear interpolation between samples): the
    number of whole periods between the first and the last crossing over the time they span.
    Unlike the periodogram's peak it does not depend on the window's length, and it is exact for
    a periodic signal up to the interpolation's error; None with fewer than three crossings."""
    x = x - x.mean()
    up = np.nonzero((x[:-1] < 0.0) & (x[1:] >= 0.0))[0]
    if len(up) < 3:
        return None
    times = s[up] + (s[up + 1] - s[up]) * (-x[up]) / (x[up + 1] - x[up])
    return (len(times) - 1) / (times[-1] - times[0])


def convergence(run):
    """The median over the steps of the decades the unsteady residual fell in each step's
    sub-iterations (mean flow and turbulence model), and the limiter's setting."""
    if "sub_iteration_drop" not in run:
        return ""
    text = f"; sub-iterations: R* down a median {np.median(run['sub_iteration_drop'][()]):.2f}"
    if "turbulence_sub_iteration_drop" in run:
        text += f" decades (turbulence {np.median(run['turbulence_sub_iteration_drop'][()]):.2f})"
    else:
        text += " decades"
    updates = int(run.attrs.get("limiter_updates", 0))
    return text + (f", limiter held after {updates}" if updates > 0 else ", limiter every one")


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
                st_crossings = crossings(c_n[kept], s[kept])
                by_crossings = (f", {st_crossings:.4f} by the crossings of its mean"
                                if st_crossings is not None else "")
                print(f"{path} {run_id}: dt {dt:g}, s {s[kept][0]:.1f}-{s[kept][-1]:.1f}: "
                      f"St {st:.4f} ({share * 100:.0f} % of the power near it, {cycles:.1f} "
                      f"cycles{by_crossings}); c_n {c_n[kept].mean():+.4f} ± {c_n[kept].std():.4f}; "
                      f"c_a {c_a[kept].mean():.4f} ± {c_a[kept].std():.4f}{convergence(run)}")


if __name__ == "__main__":
    main(sys.argv[1:])
