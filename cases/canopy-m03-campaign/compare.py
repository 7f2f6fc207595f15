"""Compare two pararom datasets bit for bit: every series and attribute under /runs and /case.

    /usr/bin/python3 compare.py A.h5 B.h5      (Debian's Python with python3-h5py)

Left out: each run's wall_time_s (how long it took) and mesh (the mesh file's path; run.sh
compares the files themselves), and /provenance (it names the command line). Exits 1 and lists
what differs when anything does; floating-point series are compared as raw bytes.
"""
import sys

import h5py
import numpy as np

SKIPPED = ("wall_time_s", "mesh")


def main(path_a, path_b):
    a, b = h5py.File(path_a, "r"), h5py.File(path_b, "r")
    diffs, counts, skipped = [], {"series": 0, "attributes": 0}, set()

    def compare_attrs(path, x, y):
        if set(x.attrs) != set(y.attrs):
            diffs.append(f"{path}: attributes {sorted(set(x.attrs) ^ set(y.attrs))} in one only")
        for name in sorted(set(x.attrs) & set(y.attrs)):
            if name in SKIPPED:
                skipped.add(name)
                continue
            counts["attributes"] += 1
            if not np.array_equal(np.asarray(x.attrs[name]), np.asarray(y.attrs[name])):
                diffs.append(f"{path}@{name}: {x.attrs[name]!r} vs {y.attrs[name]!r}")

    def walk(path, x, y):
        compare_attrs(path, x, y)
        if isinstance(x, h5py.Dataset):
            counts["series"] += 1
            u, v = x[()], y[()]
            if u.shape != v.shape or u.dtype != v.dtype:
                diffs.append(f"{path}: {u.dtype}{u.shape} vs {v.dtype}{v.shape}")
            elif u.tobytes() != v.tobytes():
                worst = np.max(np.abs(u - v)) if u.dtype.kind == "f" else "values"
                diffs.append(f"{path}: differs (largest difference {worst})")
            return
        if set(x) != set(y):
            diffs.append(f"{path}: members {sorted(set(x) ^ set(y))} in one only")
        for name in sorted(set(x) & set(y)):
            walk(f"{path}/{name}", x[name], y[name])

    walk("/runs", a["runs"], b["runs"])
    walk("/case", a["case"], b["case"])
    print(f"runs: {', '.join(sorted(a['runs']))}")
    print(f"compared {counts['series']} series and {counts['attributes']} attributes; "
          f"left out: {', '.join(sorted(skipped))}")
    for d in diffs:
        print("differs:", d)
    print("the two datasets are identical" if not diffs else f"{len(diffs)} differences")
    return 1 if diffs else 0


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit("usage: compare.py A.h5 B.h5")
    sys.exit(main(sys.argv[1], sys.argv[2]))
