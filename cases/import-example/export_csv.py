#!/usr/bin/env python3
"""Writes the runs of a pararom dataset as another solver would hand them over: one CSV per
unsteady run (t, theta_deg, theta_dot, theta_ddot, c_n, c_a, c_m) and a campaign.toml that names them, for
`pararom import`. Usage: /usr/bin/python3 export_csv.py DATASET.h5 FOLDER"""
import math
import os
import sys

import h5py

dataset, folder = sys.argv[1], sys.argv[2]
os.makedirs(folder, exist_ok=True)
toml = ['[case]', 'source = "pararom synthetic, handed over as CSV files"',
        'reference_length_m = 4.4', '',
        '[validation]', 'c_n_nrmse_percent = 10.0', 'theta_nrmse_percent = 15.0']
with h5py.File(dataset, "r") as f:
    for rid, run in f["runs"].items():
        a = run.attrs
        text = lambda key: a[key].decode() if isinstance(a[key], bytes) else str(a[key])
        kind = text("kind")
        # U / D from the run's steps; the speed for D = 4.4 m.
        speed = 4.4 * a["time_step_convective"] / a["time_step_s"]
        toml += ['', '[[run]]', f'id = "{rid}"', f'role = "{text("role")}"', f'kind = "{kind}"',
                 f'mach = {a["mach"]:.6g}', f'speed_m_s = {speed:.10g}']
        if kind == "steady":
            toml += [f'theta_deg = {math.degrees(a["theta0_rad"]):.10g}',
                     f'c_n = {a["c_n"]:.10g}', f'c_a = {a["c_a"]:.10g}', f'c_m = {a["c_m"]:.10g}']
            continue
        if kind == "forced":
            motion = text("motion_kind")
            toml += [f'motion = "{motion}"',
                     f'amplitude_deg = {math.degrees(a["amplitude_rad"]):.10g}',
                     f'start_time = {a["start_time_convective"]:.10g}']
            if motion in ("sinusoid", "chirp"):
                toml.append(f'reduced_frequency = {a["reduced_frequency"]:.10g}')
            if motion == "chirp":
                toml.append('final_reduced_frequency = 0.5')
        else:
            toml += [f'a1 = {a["a1"]:.10g}', f'a2 = {a["a2"]:.10g}', f'a3 = {a["a3"]:.10g}']
        toml.append(f'csv = "{rid}.csv"')
        # With U = 4.4 m / (D / U of the dataset) the time axis is the dataset's own.
        cols = [run["t"][:], [math.degrees(x) for x in run["theta"][:]], run["theta_dot"][:],
                run["theta_ddot"][:], run["c_n"][:], run["c_a"][:], run["c_m"][:]]
        with open(os.path.join(folder, rid + ".csv"), "w") as out:
            out.write("t, theta_deg, theta_dot, theta_ddot, c_n, c_a, c_m\n")
            for row in zip(*cols):
                out.write(", ".join(f"{v:.9g}" for v in row) + "\n")
with open(os.path.join(folder, "campaign.toml"), "w") as out:
    out.write("\n".join(toml) + "\n")
