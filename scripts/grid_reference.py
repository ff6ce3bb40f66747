#!/usr/bin/env python3
"""A galaxy scene's gas on a Cartesian grid with Clawpack's PyClaw, the grid-code cross-check
of feather's SPH (as Wada & Koda 2004 compared SPH with the grid codes AUSM and CIP).

The physics is the scene's, written here independently of the Rust code:

  - isothermal gas at the scene's sound speed (SPEC.md section 1: c_s = sqrt(gamma k T /
    (mu m_H)), gamma = 5/3, mu = 1.4), pressure c_s^2 Sigma, no self-gravity;
  - the potential of SPEC.md section 6 in the frame rotating with the pattern, where it is
    static (its strength ramps as eps0 min(1, t / ramp_time) when the scene has a ramp):

        Phi(R, phi) = Phi0(R) [1 + eps a R^2 / (R^2 + a^2)^(3/2) cos(2 phi + 2 cot(i) ln(R / R0))]
        Phi0(R)     = -sqrt(27/4) v_max^2 a / sqrt(R^2 + a^2)

    with the centrifugal and Coriolis forces of that frame (angular speed Omega_p,
    counter-clockwise); its gradient is analytic and checked against central differences;
  - the initial disk: total mass 1 uniformly in R < R_d on circular orbits of Phi0 (the
    scene's disk), the edge smoothed by a tanh of width EDGE_WIDTH, and outside a floor of
    FLOOR times the disk's density on circular orbits too.

The equations q = (Sigma, Sigma u, Sigma v) are solved by PyClaw's classic 2D solver
(Lax-Wendroff-LeVeque wave propagation, minmod limiter, transverse corrections) with the
project's isothermal Roe solver (scripts/grid_isothermal_rp2.f90, HLLE where Roe's
intermediate density is not positive), compiled with f2py into target/grid-rp/. The
sources (potential, centrifugal, Coriolis) are Strang-split: a half kick, the exact
Coriolis rotation, a half kick. After each step, cells below MIN_DENSITY times the density outside the
disk are raised to it with the circular velocity of their place; every fallback and floor is counted and written to the provenance.

Boundaries are extrapolating (outflow); the domain is [-L, L]^2 with L = --half-width
(default 6 kpc, twice the disk's radius). The run stops with an error if the time step
falls, on average over an output interval, below STEP_COLLAPSE of its first value or a
density is not finite.

Output, in --out: `grid_NNNN.npz` at the scene's snapshot times (pattern frame: `sigma`,
`vx`, `vy`, shape (ny, nx), row 0 at y_min; `extent` = [x_min, x_max, y_min, y_max] kpc;
`time_myr`), `series.csv` (t, mass, L_z in the inertial frame, fallbacks, floored cells)
and `provenance.json` (versions, command, scene and script hashes, counts, wall time). After
every snapshot the state goes to `checkpoint.npz`; with --resume a run continues from it (the
scene's end may be later), so a long run is made in chunks.

With --tubes, instead: the isothermal Riemann problems of TUBES along x and along y on
strips of --cells cells, without sources, to TUBE_TIME; `tubes.csv` holds the profiles,
which the Rust test grid_reference_tubes compares with the exact isothermal solver.

    python3 -m venv .venv-grid
    .venv-grid/bin/pip install -r scripts/requirements-grid.txt
    .venv-grid/bin/python scripts/grid_reference.py --tubes --out reference_data/grid/tubes
    .venv-grid/bin/python scripts/grid_reference.py --scene scenes/galaxy_standard.toml \\
        --cells 512 --out out/grid/standard_512

Units: kpc, km/s, kpc/(km/s) (1 Myr = 1.02271e-3).
"""

import argparse
import csv
import hashlib
import importlib
import json
import math
import pathlib
import subprocess
import sys
import time
import tomllib

import numpy as np

from standard_galaxy import STANDARD_POTENTIAL

MYR = 1.02271e-3
BOLTZMANN_OVER_HYDROGEN_MASS = 1.380649e-23 / 1.6735575e-27
# Width of the tanh that smooths the disk's edge, kpc (about two cells of the 512^2 grid).
EDGE_WIDTH = 0.05
# Density outside the disk, as a fraction of the disk's.
FLOOR = 1e-6
# The least density a cell may keep, as a fraction of the density outside the disk.
MIN_DENSITY = 1e-3
# The time step may fall, on average over an output interval, to this fraction of the
# first one before the run stops.
STEP_COLLAPSE = 1e-3
# Riemann problems (rho_l, u_l, rho_r, u_r, c): a shock and rarefaction pair, two shocks,
# two rarefactions, and a strong shock into a dense medium.
TUBES = [(1.0, 0.0, 0.25, 0.0, 1.0), (1.0, 1.5, 1.0, -1.5, 1.0), (1.0, -1.0, 1.0, 1.0, 1.0), (0.1, 2.0, 1.0, 0.0, 1.0)]
TUBE_TIME = 0.2
REQUIRED_CLAWPACK = "5.14.0"


def sound_speed_of_temperature(temperature):
    return math.sqrt(5.0 / 3.0 * BOLTZMANN_OVER_HYDROGEN_MASS * temperature / 1.4) / 1000.0


def build_riemann_module(root):
    """Compiles scripts/grid_isothermal_rp2.f90 with f2py into target/grid-rp/<hash>/ (once)."""
    source = root / "scripts" / "grid_isothermal_rp2.f90"
    digest = hashlib.sha256(source.read_bytes()).hexdigest()[:16]
    folder = root / "target" / "grid-rp" / digest
    if not any(folder.glob("isothermal_rp2*.so")):
        folder.mkdir(parents=True, exist_ok=True)
        command = [sys.executable, "-m", "numpy.f2py", "-c", str(source), "-m", "isothermal_rp2", "--opt=-O2"]
        built = subprocess.run(command, cwd=folder, capture_output=True, text=True)
        if built.returncode != 0:
            sys.exit(f"f2py failed on {source}:\n{built.stdout[-3000:]}\n{built.stderr[-3000:]}")
    sys.path.insert(0, str(folder))
    return importlib.import_module("isothermal_rp2"), digest


class Galaxy:
    """The potential of SPEC.md section 6 in the pattern frame, with its analytic gradient."""

    def __init__(self, p):
        self.a = p["core_radius"]
        self.v = p["v_max"]
        self.cot = 1.0 / math.tan(math.radians(p["pitch_angle_deg"]))
        self.eps0 = p["strength"]
        self.r0 = p["reference_radius"]
        self.omega = p["pattern_speed"]
        self.ramp = p["ramp_time"]
        self.k = math.sqrt(27.0 / 4.0) * self.v**2 * self.a

    def strength(self, t):
        return self.eps0 * (min(1.0, t / self.ramp) if self.ramp > 0.0 else 1.0)

    def phi0(self, r):
        return -self.k / np.sqrt(r * r + self.a**2)

    def potential(self, x, y, eps):
        r = np.hypot(x, y)
        psi = 2.0 * np.arctan2(y, x) + 2.0 * self.cot * np.log(r / self.r0)
        f = self.a * r * r / (r * r + self.a**2) ** 1.5
        return self.phi0(r) * (1.0 + eps * f * np.cos(psi))

    def circular_velocity(self, r):
        return np.sqrt(self.k * r * r / (r * r + self.a**2) ** 1.5)

    def gravity_parts(self, x, y):
        """(-grad Phi0, -grad of the spiral term at unit strength), each as (gx, gy)."""
        r = np.hypot(x, y)
        phi = np.arctan2(y, x)
        s2 = r * r + self.a**2
        phi0 = self.phi0(r)
        dphi0 = self.k * r / s2**1.5
        f = self.a * r * r / s2**1.5
        df = self.a * r * (2.0 * self.a**2 - r * r) / s2**2.5
        psi = 2.0 * phi + 2.0 * self.cot * np.log(r / self.r0)
        dpsi = 2.0 * self.cot / r
        radial = [dphi0, dphi0 * f * np.cos(psi) + phi0 * (df * np.cos(psi) - f * np.sin(psi) * dpsi)]
        azimuthal = [0.0 * r, phi0 * f * (-2.0 * np.sin(psi)) / r]
        c, s = np.cos(phi), np.sin(phi)
        return [(-(dr * c - da * s), -(dr * s + da * c)) for dr, da in zip(radial, azimuthal)]

    def check_gradient(self):
        """The analytic force against central differences of the potential, at a few points."""
        h = 1e-6
        for x, y in [(0.7, 0.2), (-1.9, 1.3), (2.5, -0.4), (-0.3, -3.7), (5.0, 5.0)]:
            (g0x, g0y), (g1x, g1y) = self.gravity_parts(np.array(x), np.array(y))
            gx, gy = g0x + self.eps0 * g1x, g0y + self.eps0 * g1y
            nx = -(self.potential(x + h, y, self.eps0) - self.potential(x - h, y, self.eps0)) / (2 * h)
            ny = -(self.potential(x, y + h, self.eps0) - self.potential(x, y - h, self.eps0)) / (2 * h)
            scale = math.hypot(nx, ny)
            if math.hypot(gx - nx, gy - ny) > 1e-6 * scale:
                sys.exit(f"the analytic force at ({x}, {y}) is ({gx}, {gy}), central differences give ({nx}, {ny})")


def read_scene(path):
    scene = tomllib.loads(pathlib.Path(path).read_text())
    eos = scene.get("eos", {})
    if eos.get("kind") != "isothermal":
        sys.exit(f"{path}: the grid reference needs an isothermal scene")
    if "sound_speed" in eos:
        sound_speed = float(eos["sound_speed"])
    else:
        sound_speed = sound_speed_of_temperature(float(eos["temperature"]))
    # The standard galaxy's parameters for the keys a scene leaves out.
    potential = dict(scene.get("potential", {}))
    if potential.pop("kind", None) != "spiral_galaxy":
        sys.exit(f"{path}: the grid reference needs the spiral galaxy potential")
    unknown = set(potential) - set(STANDARD_POTENTIAL)
    if unknown:
        sys.exit(f"{path}: unknown potential keys {sorted(unknown)}")
    disk = scene.get("initial_conditions", {})
    if disk.get("kind") != "disk":
        sys.exit(f"{path}: the grid reference needs the disk initial conditions")
    end = float(scene["time"]["end"])
    return {
        "name": scene["name"],
        "sound_speed": sound_speed,
        "potential": {**STANDARD_POTENTIAL, **potential},
        "disk_radius": float(disk.get("radius", 3.0)),
        "end": end,
        "snapshot_interval": float(scene.get("output", {}).get("snapshot_interval", end)),
    }


class Counts:
    """How often the safeguards acted."""

    def __init__(self):
        self.floored_cells = 0
        self.floored_mass = 0.0
        self.fallbacks_before = 0


def make_solver(pyclaw, rp, num_cells, half_width, sound_speed, limiter="minmod"):
    solver = pyclaw.ClawSolver2D(rp)
    solver.num_eqn = 3
    solver.num_waves = 3
    solver.limiters = {"mc": pyclaw.limiters.tvd.MC, "minmod": pyclaw.limiters.tvd.minmod}[limiter]
    solver.transverse_waves = 2
    solver.dimensional_split = False
    solver.cfl_desired = 0.8
    solver.cfl_max = 0.95
    solver.max_steps = 10**9
    solver.bc_lower[0] = solver.bc_upper[0] = pyclaw.BC.extrap
    solver.bc_lower[1] = solver.bc_upper[1] = pyclaw.BC.extrap
    x = pyclaw.Dimension(-half_width[0], half_width[0], num_cells[0], name="x")
    y = pyclaw.Dimension(-half_width[1], half_width[1], num_cells[1], name="y")
    domain = pyclaw.Domain([x, y])
    state = pyclaw.State(domain, 3)
    state.problem_data["c"] = sound_speed
    return solver, state, domain


def evolve(solver, solution, t_end, dt_first, rp):
    """Steps to t_end; stops with an error when that takes more steps than the first time step
    shrunk by STEP_COLLAPSE would, or a density is not finite."""
    solver.max_steps = int((t_end - solution.t) / (STEP_COLLAPSE * dt_first)) + 10
    try:
        solver.evolve_to_time(solution, t_end)
    except Exception as error:
        sys.exit(f"the run stopped at t = {solution.t}: {error}")
    q = solution.state.q
    if not np.all(np.isfinite(q[0])):
        sys.exit(f"a density is not finite at t = {solution.t}")
    return int(rp.counters.fallbacks)


def run_galaxy(args, root):
    from clawpack import pyclaw, __version__ as clawpack_version

    rp, rp_hash = build_riemann_module(root)
    scene = read_scene(args.scene)
    if args.strength is not None:
        scene["potential"]["strength"] = args.strength
    galaxy = Galaxy(scene["potential"])
    galaxy.check_gradient()
    c = scene["sound_speed"]
    n, L = args.cells, args.half_width
    solver, state, domain = make_solver(pyclaw, rp, (n, n), (L, L), c, args.limiter)
    xc, yc = state.grid.p_centers
    dx = 2.0 * L / n
    r = np.hypot(xc, yc)
    sigma_disk = 1.0 / (math.pi * scene["disk_radius"] ** 2)
    profile = 0.5 * (1.0 - np.tanh((r - scene["disk_radius"]) / EDGE_WIDTH))
    sigma = sigma_disk * (FLOOR + (1.0 - FLOOR) * profile)
    floor = MIN_DENSITY * FLOOR * sigma_disk
    omega = galaxy.omega
    spin = galaxy.circular_velocity(r) / r - omega
    circular_u, circular_v = -spin * yc, spin * xc
    state.q[0] = sigma
    state.q[1] = sigma * circular_u
    state.q[2] = sigma * circular_v
    (g0x, g0y), (g1x, g1y) = galaxy.gravity_parts(xc, yc)
    counts = Counts()

    def source(solver, state, dt):
        t = state.t
        eps = galaxy.strength(t + 0.5 * dt)
        gx = g0x + eps * g1x + omega**2 * xc
        gy = g0y + eps * g1y + omega**2 * yc
        q = state.q
        u = q[1] / q[0] + 0.5 * dt * gx
        v = q[2] / q[0] + 0.5 * dt * gy
        angle = -2.0 * omega * dt
        u, v = u * math.cos(angle) - v * math.sin(angle), u * math.sin(angle) + v * math.cos(angle)
        u += 0.5 * dt * gx
        v += 0.5 * dt * gy
        low = q[0] < floor
        if np.any(low):
            counts.floored_cells += int(low.sum())
            counts.floored_mass += float((floor - q[0][low]).sum()) * dx * dx
            q[0][low] = floor
            u[low] = circular_u[low]
            v[low] = circular_v[low]
        q[1] = q[0] * u
        q[2] = q[0] * v

    solver.step_source = source
    solver.source_split = 2
    solution = pyclaw.Solution(state, domain)
    solver.setup(solution)
    solver.dt = solver.dt_initial = 0.5 * dx / (float(np.max(np.abs(spin) * r)) + c)
    dt_first = solver.dt

    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    interval, end = scene["snapshot_interval"], scene["end"]
    # The snapshot times of a feather run: every interval before the end, and the end.
    times = [k * interval for k in range(int(math.ceil(end / interval))) if k * interval < end] + [end]
    # What must not change across a resume: everything but the end time.
    settings = {**{key: value for key, value in scene.items() if key != "end"}, "cells": n, "half_width": L,
                "limiter": args.limiter, "riemann_solver": rp_hash}
    checkpoint_path = out / "checkpoint.npz"
    first, steps_offset, wall_before = 0, 0, 0.0
    if args.resume and checkpoint_path.exists():
        saved = np.load(checkpoint_path)
        if json.loads(str(saved["settings"])) != json.loads(json.dumps(settings)):
            sys.exit(f"{checkpoint_path} holds a run with other settings than {settings}; only the end may change")
        state.q[...] = saved["q"]
        solution.t = float(saved["t"])
        # The step controller's state: the next step is dt times cfl_desired over the last CFL number.
        solver.dt = float(saved["dt"])
        solver.dt_old = float(saved["dt_old"])
        solver.cfl.set_global_max(float(saved["cfl"]))
        rp.counters.fallbacks = int(saved["fallbacks"])
        counts.floored_cells, counts.floored_mass = int(saved["floored_cells"]), float(saved["floored_mass"])
        first, steps_offset, wall_before = int(saved["index"]) + 1, int(saved["steps"]), float(saved["wall_seconds"])
        kept = (out / "series.csv").read_text().splitlines()[: first + 1]
        (out / "series.csv").write_text("\n".join(kept) + "\n")
        print(f"resumed at t = {solution.t / MYR:.2f} Myr from {checkpoint_path}", flush=True)
        series = open(out / "series.csv", "a", newline="")
        rows = csv.writer(series, lineterminator="\n")
    else:
        series = open(out / "series.csv", "w", newline="")
        rows = csv.writer(series, lineterminator="\n")
        rows.writerow(["time_myr", "mass", "angular_momentum", "fallbacks", "floored_cells", "floored_mass"])
    started = time.time()
    steps_before = steps_offset
    for k, t_out in enumerate(times):
        if k < first:
            continue
        fallbacks = evolve(solver, solution, t_out, dt_first, rp) if t_out > 0.0 else 0
        q = solution.state.q
        sigma, vx, vy = q[0], q[1] / q[0], q[2] / q[0]
        mass = float(sigma.sum()) * dx * dx
        # L_z in the inertial frame: the pattern-frame velocity plus Omega x r.
        lz = float((sigma * (xc * (vy + omega * xc) - yc * (vx - omega * yc))).sum()) * dx * dx
        np.savez(
            out / f"grid_{k:04d}.npz",
            sigma=sigma.T.copy(),
            vx=vx.T.copy(),
            vy=vy.T.copy(),
            extent=np.array([-L, L, -L, L]),
            time_myr=np.array(t_out / MYR),
        )
        rows.writerow([t_out / MYR, mass, lz, fallbacks, counts.floored_cells, counts.floored_mass])
        series.flush()
        steps = steps_offset + solver.status["numsteps"]
        np.savez(
            out / "checkpoint.tmp.npz",
            q=solution.state.q,
            t=np.array(solution.t),
            dt=np.array(solver.dt),
            dt_old=np.array(solver.dt_old if solver.dt_old is not None else solver.dt),
            cfl=np.array(solver.cfl.get_cached_max()),
            index=np.array(k),
            steps=np.array(steps),
            fallbacks=np.array(fallbacks),
            floored_cells=np.array(counts.floored_cells),
            floored_mass=np.array(counts.floored_mass),
            wall_seconds=np.array(wall_before + time.time() - started),
            settings=np.array(json.dumps(settings)),
        )
        (out / "checkpoint.tmp.npz").replace(checkpoint_path)
        print(f"t = {t_out / MYR:7.2f} Myr: {steps} steps (+{steps - steps_before}), mass {mass:.6f}, "
              f"L {lz:.6f}, fallbacks {fallbacks}, floored cells {counts.floored_cells}", flush=True)
        steps_before = steps
    series.close()
    provenance = {
        "command": " ".join(sys.argv),
        "scene": str(args.scene),
        "scene_sha256": hashlib.sha256(pathlib.Path(args.scene).read_bytes()).hexdigest(),
        "script_sha256": hashlib.sha256(pathlib.Path(__file__).read_bytes()).hexdigest(),
        "riemann_solver_sha256_16": rp_hash,
        "clawpack": clawpack_version,
        "numpy": np.__version__,
        "python": sys.version.split()[0],
        "cells": [n, n],
        "half_width_kpc": L,
        "cell_kpc": dx,
        "sound_speed": c,
        "potential": scene["potential"],
        "disk_radius": scene["disk_radius"],
        "edge_width": EDGE_WIDTH,
        "outside_density_fraction": FLOOR,
        "min_density_fraction_of_outside": MIN_DENSITY,
        "limiter": args.limiter,
        "cfl_desired": solver.cfl_desired,
        "steps": steps_offset + solver.status["numsteps"],
        "riemann_fallbacks": int(rp.counters.fallbacks),
        "floored_cells": counts.floored_cells,
        "floored_mass": counts.floored_mass,
        "wall_seconds": wall_before + time.time() - started,
    }
    (out / "provenance.json").write_text(json.dumps(provenance, indent=2) + "\n")


def run_tubes(args, root):
    """Each tube along x and along y: a strip of --cells cells over [-0.5, 0.5], the jump at 0."""
    from clawpack import pyclaw, __version__ as clawpack_version

    rp, rp_hash = build_riemann_module(root)
    n = args.cells
    columns, names = [], []
    for k, (rho_l, u_l, rho_r, u_r, c) in enumerate(TUBES):
        for axis in (0, 1):
            cells = (n, 4) if axis == 0 else (4, n)
            solver, state, domain = make_solver(pyclaw, rp, cells, (0.5, 0.5) if axis == 0 else (0.5, 0.5), c)
            along = state.grid.p_centers[axis]
            left = along < 0.0
            state.q[0] = np.where(left, rho_l, rho_r)
            state.q[1 + axis] = state.q[0] * np.where(left, u_l, u_r)
            state.q[2 - axis] = 0.0
            solution = pyclaw.Solution(state, domain)
            solver.setup(solution)
            solver.dt = 0.1 / n
            evolve(solver, solution, TUBE_TIME, solver.dt, rp)
            q = solution.state.q
            line = (slice(None), 1) if axis == 0 else (1, slice(None))
            rho = q[0][line]
            u = q[1 + axis][line] / rho
            cross = q[2 - axis][line] / rho
            if axis == 0:
                columns.append(state.grid.p_centers[0][:, 1])
                names.append(f"x_{k}")
            label = "x" if axis == 0 else "y"
            columns += [rho, u, cross]
            names += [f"rho_{k}_{label}", f"u_{k}_{label}", f"transverse_{k}_{label}"]
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    with open(out / "tubes.csv", "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(names)
        for row in zip(*columns):
            w.writerow([f"{v:.10e}" for v in row])
    provenance = {
        "command": " ".join(sys.argv),
        "script_sha256": hashlib.sha256(pathlib.Path(__file__).read_bytes()).hexdigest(),
        "riemann_solver_sha256_16": rp_hash,
        "clawpack": clawpack_version,
        "numpy": np.__version__,
        "tubes": [dict(zip(["rho_l", "u_l", "rho_r", "u_r", "c"], t)) for t in TUBES],
        "time": TUBE_TIME,
        "cells": n,
        "riemann_fallbacks": int(rp.counters.fallbacks),
    }
    (out / "provenance.json").write_text(json.dumps(provenance, indent=2) + "\n")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--scene", default="scenes/galaxy_standard.toml")
    parser.add_argument("--cells", type=int, default=256, help="cells along each axis (along the tube with --tubes)")
    parser.add_argument("--half-width", type=float, default=6.0, help="the domain is [-L, L]^2, kpc")
    parser.add_argument(
        "--limiter",
        choices=["minmod", "mc"],
        default="minmod",
        help="wave limiter; MC's steeper arms leave near-vacuum cells between them at 128^2",
    )
    parser.add_argument("--strength", type=float, help="the spiral's eps0 instead of the scene's (0: the control)")
    parser.add_argument("--resume", action="store_true", help="continue from --out's checkpoint (the end may be later)")
    parser.add_argument("--tubes", action="store_true", help="the Riemann-problem tests instead of a galaxy")
    parser.add_argument("--out", required=True)
    args = parser.parse_args()
    from clawpack import __version__ as clawpack_version

    if clawpack_version != REQUIRED_CLAWPACK:
        sys.exit(f"clawpack {clawpack_version} is installed; this script is pinned to {REQUIRED_CLAWPACK}")
    root = pathlib.Path(__file__).resolve().parent.parent
    if args.tubes:
        run_tubes(args, root)
    else:
        run_galaxy(args, root)


if __name__ == "__main__":
    main()
