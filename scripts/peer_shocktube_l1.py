"""Time per particle-step and L1 density error of PySPH and feather on the 2D
shock tube of scripts/peer_pysph.sh (run by it, in PySPH's venv).

L1 is the mean over particles with |x - 0.5| < 0.3 of |rho - rho_exact(x)|, with
the exact solution of the Riemann problem (rho = 1, p = 1000 | 0.01, gamma 1.4,
t = 0.005) from PySPH's exact solver, on a fine grid for both codes. The window
keeps out the waves of the periodic image interface at x = 0 = 1.
"""
import glob
import os
import re
import sys

import numpy as np
from pysph.examples.gas_dynamics import riemann_solver
from pysph.solver.utils import load

WINDOW = 0.3
T_END = 0.005


def exact_density(x):
    riemann_solver.set_gamma(1.4)
    rho, _, _, _, xe = riemann_solver.solve(
        x_min=0.0, x_max=1.0, x_0=0.5, t=T_END, p_l=1000.0, p_r=0.01,
        rho_l=1.0, rho_r=1.0, u_l=0.0, u_r=0.0, N=40001)
    return np.interp(x, xe, rho)


def l1(x, rho):
    inside = np.abs(x - 0.5) < WINDOW
    return np.mean(np.abs(rho[inside] - exact_density(x[inside]))), int(inside.sum())


def pysph_numbers(out):
    files = sorted(glob.glob(os.path.join(out, "pysph", "shocktube_*.npz")),
                   key=lambda f: int(re.findall(r"_(\d+)\.npz$", f)[0]))
    data = load(files[-1])
    fluid = data["arrays"]["fluid"]
    steps = int(data["solver_data"]["count"])
    log = open(os.path.join(out, "pysph.log")).read()
    seconds = float(re.findall(r"Run took: ([0-9.eE+-]+) secs", log)[-1])
    # Copies: the arrays are views into the particle array, freed with `data`.
    return np.array(fluid.x), np.array(fluid.rho), steps, seconds, float(data["solver_data"]["t"])


def feather_numbers(out):
    snaps = sorted(glob.glob(os.path.join(out, "feather", "snapshot_*.npz")))
    snap = np.load(snaps[-1])
    log = open(os.path.join(out, "feather.log")).read()
    n, steps, seconds = re.findall(r"Ran (\d+) particles for (\d+) steps .* in ([0-9.]+) s wall", log)[-1]
    return snap["position"][:, 0], snap["density"], int(steps), float(seconds), float(snap["time"])


def main(out):
    rows = []
    for name, (x, rho, steps, seconds, t) in [("PySPH (ADKE, default)", pysph_numbers(out)),
                                             ("feather (SPH, Monaghan)", feather_numbers(out))]:
        error, counted = l1(x, rho)
        us = 1e6 * seconds / (len(x) * steps)
        rows.append((name, len(x), steps, t, seconds, us, error, counted))
    print("| code | particles | steps | t end | run s | us per particle-step | L1(rho), |x-0.5|<0.3 | particles in window |")
    print("|---|---|---|---|---|---|---|---|")
    for r in rows:
        print("| %s | %d | %d | %.5f | %.2f | %.3f | %.4e | %d |" % r)
    print()
    print("time per particle-step, PySPH / feather: %.1f" % (rows[0][5] / rows[1][5]))
    print("L1, feather / PySPH: %.3f" % (rows[1][6] / rows[0][6]))


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "out/peer_pysph")
