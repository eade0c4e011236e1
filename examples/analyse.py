#!/usr/bin/env python3
"""Reads a kaen run folder: stats.csv (docs/outputs.md) and the NPZ dumps of
`kaen run SCENE --dump-every K` (dumps/state_NNNNNNNN.npz).

    python3 examples/analyse.py runs/campfire

Prints, for each dump, the step, the flame and smoke counts, the mean height and the
temperature range of the flames, and the vortices' radii; then the stats.csv totals. Needs
NumPy for the dumps (stats.csv needs only the standard library).
"""

import csv
import glob
import os
import sys


def stats(run):
    with open(os.path.join(run, "stats.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    births = sum(int(r["particle_births"]) for r in rows)
    deaths = sum(int(r["particle_deaths"]) for r in rows)
    last = rows[-1]
    print(f"stats.csv: {len(rows)} steps, {births} particles born, {deaths} removed, "
          f"final hash {last['hash']} (particles {last['hash_particles']})")


def dumps(run):
    paths = sorted(glob.glob(os.path.join(run, "dumps", "state_*.npz")))
    if not paths:
        print("no dumps (run with --dump-every K)")
        return
    import numpy as np

    for p in paths:
        d = np.load(p)
        flame = d["p_kind"] == 0  # 0 flame, 1 smoke
        line = f"step {int(d['step'][0]):6d}: {flame.sum()} flame, {(~flame).sum()} smoke"
        if flame.any():
            t = d["p_temp"][flame]
            line += f"; flames at mean height {d['p_y'][flame].mean():.3f}, T in [{t.min():.3f}, {t.max():.3f}]"
        if len(d["v_radius"]):
            line += f"; {len(d['v_radius'])} vortices, R in [{d['v_radius'].min():.3f}, {d['v_radius'].max():.3f}]"
        print(line)


def main():
    if len(sys.argv) != 2:
        print(__doc__)
        return 2
    stats(sys.argv[1])
    dumps(sys.argv[1])
    return 0


if __name__ == "__main__":
    sys.exit(main())
