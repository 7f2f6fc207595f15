"""The forced sines' first harmonic of c_n against what the loads do by themselves.

Usage: /usr/bin/python3 harmonics.py DATASET.h5 (Debian's python3 with python3-h5py).

For each forced sinusoid of the dataset, after its first half cycle: the least-squares fit
c_n = c0 + A sin(k s) + B cos(k s) over the rest of the run (in and out of phase per radian of
the forcing, and the harmonic's amplitude), the same fit cycle by cycle, and the standard
deviation of what the fit leaves (the self-excited part), with c_a's mean and spread.
"""
import sys

import h5py
import numpy as np


def harmonic(s, k, c):
    basis = np.column_stack([np.sin(k * s), np.cos(k * s), np.ones_like(s)])
    coefficients = np.linalg.lstsq(basis, c, rcond=None)[0]
    return coefficients, c - basis @ coefficients


def main(path):
    with h5py.File(path, "r") as f:
        for run_id, run in f["runs"].items():
            if run.attrs.get("motion_kind", "") not in (b"sinusoid", "sinusoid"):
                continue
            s, c_n, c_a = run["s"][()], run["c_n"][()], run["c_a"][()]
            k = float(run.attrs["reduced_frequency"])
            amplitude = float(run.attrs["amplitude_rad"])
            period = 2.0 * np.pi / k
            kept = s > 0.5 * period
            (a, b, _), left = harmonic(s[kept], k, c_n[kept])
            cycles = []
            start = 0.5 * period
            while start + period <= s[-1] + 1e-9:
                window = (s >= start) & (s < start + period)
                (ca, cb, _), _ = harmonic(s[window], k, c_n[window])
                cycles.append(f"{ca / amplitude:+.3f}/{cb / amplitude:+.3f}")
                start += period
            print(f"{run_id}: {np.degrees(amplitude):.0f} deg at k {k:g}; c_n per rad in/out of "
                  f"phase {a / amplitude:+.3f}/{b / amplitude:+.3f} (harmonic amplitude "
                  f"{np.hypot(a, b):.4f}); cycle by cycle {', '.join(cycles)}; what the fit "
                  f"leaves: standard deviation {left.std():.4f}; c_a {c_a[kept].mean():.3f} "
                  f"± {c_a[kept].std():.3f}")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: harmonics.py DATASET.h5")
    main(sys.argv[1])
