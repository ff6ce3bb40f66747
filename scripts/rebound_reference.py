#!/usr/bin/env python3
"""Reference test-particle orbits in the galaxy potential, integrated with REBOUND's IAS15.

The potential is SPEC.md section 6 (thesis sec. 2.3, corrected forms), in the inertial frame
with the spiral rotating at the pattern speed:

    Phi0(R)      = -sqrt(27/4) v_max^2 a / sqrt(R^2 + a^2)
    Phi(x, y, t) = Phi0(R) [1 + eps0 a R^2 / (R^2 + a^2)^(3/2) cos(2 (phi - Omega_p t) + 2 cot(i) ln(R / R0))]

It is written here independently of the Rust code, in Cartesian form: with u = x^2 - y^2,
w = 2 x y and beta = 2 cot(i) ln(R / R0) - 2 Omega_p t, the spiral factor is
eps0 a / (R^2 + a^2)^(3/2) (u cos beta - w sin beta), whose gradient needs no azimuth; the
acceleration is checked against central differences of the potential before anything runs.

Each orbit is one massless particle (`sim.gravity = "none"`) moved by an `additional_forces`
callback, integrated with IAS15 to sample times every T/10 over 10 periods, where T = 2 pi R_s /
v_c(R_s) is the circular period at the starting radius R_s = 4 kpc (the same T for every orbit).
Every particle starts at (R_s, 0) moving in +y (counter-clockwise, as the gas rotates):

    A  circular orbit at 4 kpc, axisymmetric potential (eps0 = 0)
    B  the same initial conditions with the standard spiral (eps0 = 0.1)
    C  eccentric: v = 1.2 v_c at 4 kpc (pericentre 4, apocentre ~12 kpc), standard spiral
    D  the same initial conditions as C, axisymmetric potential

Per orbit the script also records:
  - the Jacobi integral E_J = v^2/2 + Phi - Omega_p L_z (constant for a rigidly rotating
    potential), the energy and L_z at every sample, and the accelerations (for the Rust
    problem's cross-check of the two force implementations);
  - an IAS15 accuracy check: the same orbit at epsilon 1e-11, its largest position difference;
  - a regularity check: the orbit started 1e-9 kpc further out, its separation from the orbit
    at every period over the 10-period run (regular orbits separate slowly; chaotic ones, e.g.
    near the inner Lindblad resonance at R ~ 3.1 kpc, corotation at R ~ 5.6 kpc or R = 2 kpc
    with v = 0.9 v_c, reach ~1 kpc within the run), and over 30 periods for information;
  - REBOUND's own second-order leapfrog (drift-kick-drift, force at the mid-step time) at
    dt = T/400, T/800, T/1600, T/3200: position error at 10 T against IAS15 and the maximum
    relative Jacobi error over every step of the 10 periods;
  - the solver's own kick-drift-kick (SPEC.md section 5: half kick with a(x_n, t_n), drift, half
    kick with a(x_n+1, t_n+1)) written here in plain Python with these forces, at the same steps:
    its end position and errors, which feather must reproduce to round-off (the leapfrogs differ:
    KDK and DKD are both second order with different error constants).

Units: kpc, km/s, kpc/(km/s). Output: one JSON file per orbit in --out (default
reference_data/orbits). Run with the pinned REBOUND in a virtual environment:

    python3 -m venv .venv-rebound
    .venv-rebound/bin/pip install -r scripts/requirements-rebound.txt
    .venv-rebound/bin/python scripts/rebound_reference.py
"""

import argparse
import json
import math
import os
import platform
import random
import sys

import rebound

from standard_galaxy import STANDARD_POTENTIAL

# Must match scripts/requirements-rebound.txt.
REBOUND_VERSION = "5.2.2"

SCHEMA = "feather-orbit-reference/1"


START_RADIUS = 4.0
ORBITS = 10
SAMPLES_PER_PERIOD = 10
IAS15_EPSILON = 1e-9
IAS15_CHECK_EPSILON = 1e-11
REGULARITY_OFFSET = 1e-9
LONG_ORBITS = 30
LEAPFROG_STEPS_PER_PERIOD = [400, 800, 1600, 3200]
# A 1e-9 kpc offset that grows past this within the run marks the orbit as chaotic.
REGULARITY_LIMIT = 1e-4

CASES = [
    ("A", "A_circular_axisymmetric", 1.0, 0.0, "circular orbit at R = 4 kpc in the axisymmetric potential"),
    ("B", "B_circular_spiral", 1.0, 0.1, "circular initial conditions at R = 4 kpc with the standard spiral"),
    ("C", "C_eccentric_spiral", 1.2, 0.1, "eccentric orbit, v = 1.2 v_c at R = 4 kpc, standard spiral"),
    ("D", "D_eccentric_axisymmetric", 1.2, 0.0, "eccentric orbit, v = 1.2 v_c at R = 4 kpc, axisymmetric"),
]


class Galaxy:
    """The SPEC.md section 6 potential, Cartesian form (see the module docstring)."""

    def __init__(self, p):
        self.a = p["core_radius"]
        self.core = math.sqrt(27.0 / 4.0) * p["v_max"] ** 2 * p["core_radius"]
        self.cot = 1.0 / math.tan(math.radians(p["pitch_angle_deg"]))
        self.eps = p["strength"]
        self.r0 = p["reference_radius"]
        self.omega_p = p["pattern_speed"]
        assert p["ramp_time"] == 0.0, "the reference orbits use a spiral on at t = 0"

    def circular_velocity(self, r):
        s = r * r + self.a * self.a
        return math.sqrt(self.core * r * r / s**1.5)

    def _spiral(self, x, y, r, t):
        """(g, q): the spiral factor is g q with g = eps a / s^(3/2), q = u cos(beta) - w sin(beta)."""
        s = r * r + self.a * self.a
        beta = 2.0 * self.cot * math.log(r / self.r0) - 2.0 * self.omega_p * t
        return self.eps * self.a / s**1.5, (x * x - y * y) * math.cos(beta) - 2.0 * x * y * math.sin(beta), beta

    def potential(self, x, y, t):
        r = math.hypot(x, y)
        phi0 = -self.core / math.sqrt(r * r + self.a * self.a)
        if self.eps == 0.0 or r == 0.0:
            return phi0
        g, q, _ = self._spiral(x, y, r, t)
        return phi0 * (1.0 + g * q)

    def acceleration(self, x, y, t):
        r = math.hypot(x, y)
        if r == 0.0:
            return 0.0, 0.0
        s = r * r + self.a * self.a
        phi0 = -self.core / math.sqrt(s)
        dphi0 = self.core * r / s**1.5  # dPhi0/dR
        rx, ry = x / r, y / r
        f, fx, fy = 0.0, 0.0, 0.0  # spiral factor F and its gradient
        if self.eps != 0.0:
            g, q, beta = self._spiral(x, y, r, t)
            dg = -3.0 * self.eps * self.a * r / s**2.5  # dg/dR
            cb, sb = math.cos(beta), math.sin(beta)
            u, w = x * x - y * y, 2.0 * x * y
            dq_dr = -(u * sb + w * cb) * (2.0 * self.cot / r)  # through beta(R) only
            f = g * q
            fx = dg * rx * q + g * (2.0 * x * cb - 2.0 * y * sb) + g * dq_dr * rx
            fy = dg * ry * q + g * (-2.0 * y * cb - 2.0 * x * sb) + g * dq_dr * ry
        # Phi = Phi0 (1 + F): grad Phi = Phi0' (1 + F) r_hat + Phi0 grad F.
        return -(dphi0 * (1.0 + f) * rx + phi0 * fx), -(dphi0 * (1.0 + f) * ry + phi0 * fy)

    def integrals(self, x, y, vx, vy, t):
        """(E, L_z, E_J) per unit mass."""
        energy = 0.5 * (vx * vx + vy * vy) + self.potential(x, y, t)
        lz = x * vy - y * vx
        return energy, lz, energy - self.omega_p * lz


def check_gradient(galaxy):
    """The acceleration is -grad Phi by central differences (step 1e-5 kpc) to 1e-7 relative."""
    rng = random.Random(6)
    for _ in range(500):
        x, y, t, e = rng.uniform(-12, 12), rng.uniform(-12, 12), rng.uniform(0, 2), 1e-5
        gx = (galaxy.potential(x + e, y, t) - galaxy.potential(x - e, y, t)) / (2 * e)
        gy = (galaxy.potential(x, y + e, t) - galaxy.potential(x, y - e, t)) / (2 * e)
        ax, ay = galaxy.acceleration(x, y, t)
        if math.hypot(ax + gx, ay + gy) > 1e-7 * math.hypot(ax, ay):
            sys.exit(f"acceleration is not -grad Phi at ({x}, {y}), t = {t}")


def simulation(galaxy, state, integrator, epsilon=None, dt=None):
    """A REBOUND simulation of one massless particle in the galaxy potential."""
    sim = rebound.Simulation()
    sim.gravity = "none"
    sim.integrator = integrator
    if epsilon is not None:
        sim.integrator.epsilon = epsilon
    if dt is not None:
        sim.dt = dt
    x, y, vx, vy = state
    sim.add(m=0.0, x=x, y=y, vx=vx, vy=vy)

    def force(sim_pointer):
        s = sim_pointer.contents
        p = s.particles[0]
        p.ax, p.ay = galaxy.acceleration(p.x, p.y, s.t)
        p.az = 0.0

    sim.additional_forces = force
    sim.force_is_velocity_dependent = 0
    return sim


def state_of(sim):
    p = sim.particles[0]
    return p.x, p.y, p.vx, p.vy


def ias15_samples(galaxy, state, times, epsilon):
    """States at the given times (IAS15 lands on each exactly)."""
    sim = simulation(galaxy, state, "ias15", epsilon=epsilon)
    out = []
    for t in times:
        sim.integrate(t, exact_finish_time=1)
        out.append(state_of(sim))
    return out


def leapfrog_run(galaxy, state, period, steps_per_period, reference_end):
    """REBOUND leapfrog over ORBITS periods: position error at the end, max relative E_J error."""
    sim = simulation(galaxy, state, "leapfrog", dt=period / steps_per_period)
    jacobi0 = galaxy.integrals(*state, 0.0)[2]
    worst = 0.0
    for _ in range(ORBITS * steps_per_period):
        sim.steps(1)
        worst = max(worst, abs(galaxy.integrals(*state_of(sim), sim.t)[2] / jacobi0 - 1.0))
    x, y, _, _ = state_of(sim)
    return {
        "steps_per_period": steps_per_period,
        "dt": period / steps_per_period,
        "position_error_kpc": math.hypot(x - reference_end[0], y - reference_end[1]),
        "max_relative_jacobi_error": worst,
        "end_time": sim.t,
    }


def kdk_run(galaxy, state, period, steps_per_period, reference_end):
    """The solver's kick-drift-kick at dt = T / steps_per_period over ORBITS periods."""
    dt = period / steps_per_period
    x, y, vx, vy = state
    jacobi0 = galaxy.integrals(x, y, vx, vy, 0.0)[2]
    ax, ay = galaxy.acceleration(x, y, 0.0)
    worst = 0.0
    t = 0.0
    for k in range(ORBITS * steps_per_period):
        vx, vy = vx + 0.5 * dt * ax, vy + 0.5 * dt * ay
        x, y = x + dt * vx, y + dt * vy
        t = (k + 1) * dt
        ax, ay = galaxy.acceleration(x, y, t)
        vx, vy = vx + 0.5 * dt * ax, vy + 0.5 * dt * ay
        worst = max(worst, abs(galaxy.integrals(x, y, vx, vy, t)[2] / jacobi0 - 1.0))
    return {
        "steps_per_period": steps_per_period,
        "dt": dt,
        "final_position": [x, y],
        "position_error_kpc": math.hypot(x - reference_end[0], y - reference_end[1]),
        "max_relative_jacobi_error": worst,
    }


def max_separation(a, b):
    return max(math.hypot(p[0] - q[0], p[1] - q[1]) for p, q in zip(a, b))


def orbit_reference(label, name, velocity_factor, strength, description, command):
    params = dict(STANDARD_POTENTIAL, strength=strength)
    galaxy = Galaxy(params)
    vc = galaxy.circular_velocity(START_RADIUS)
    period = 2.0 * math.pi * START_RADIUS / vc
    state = (START_RADIUS, 0.0, 0.0, velocity_factor * vc)
    n = ORBITS * SAMPLES_PER_PERIOD
    times = [k * period / SAMPLES_PER_PERIOD for k in range(n + 1)]
    states = ias15_samples(galaxy, state, times, IAS15_EPSILON)
    fine = ias15_samples(galaxy, state, times, IAS15_CHECK_EPSILON)
    integrals = [galaxy.integrals(*s, t) for s, t in zip(states, times)]
    jacobi0 = integrals[0][2]

    per_period = [k * period for k in range(LONG_ORBITS + 1)]
    base = ias15_samples(galaxy, state, per_period, IAS15_EPSILON)
    shifted = ias15_samples(galaxy, (state[0] + REGULARITY_OFFSET,) + state[1:], per_period, IAS15_EPSILON)
    separation = [math.hypot(p[0] - q[0], p[1] - q[1]) for p, q in zip(base, shifted)]
    in_run = separation[: ORBITS + 1]
    if max(in_run) > REGULARITY_LIMIT:
        sys.exit(f"orbit {label}: a {REGULARITY_OFFSET} kpc offset grew to {max(in_run)} kpc within the run (chaotic)")

    leapfrog = [leapfrog_run(galaxy, state, period, n_steps, states[-1]) for n_steps in LEAPFROG_STEPS_PER_PERIOD]
    kdk = [kdk_run(galaxy, state, period, n_steps, states[-1]) for n_steps in LEAPFROG_STEPS_PER_PERIOD]
    radii = [math.hypot(s[0], s[1]) for s in states]
    return {
        "schema": SCHEMA,
        "label": label,
        "name": name,
        "description": description,
        "units": {"length": "kpc", "velocity": "km/s", "time": "kpc/(km/s)"},
        "potential": params,
        "initial_conditions": {
            "position": [state[0], state[1]],
            "velocity": [state[2], state[3]],
            "radius": START_RADIUS,
            "velocity_factor": velocity_factor,
            "circular_velocity": vc,
        },
        "period": period,
        "period_definition": "2 pi R_s / v_c(R_s), the circular period at the starting radius R_s = 4 kpc",
        "orbits": ORBITS,
        "samples_per_period": SAMPLES_PER_PERIOD,
        "radius_range": [min(radii), max(radii)],
        "samples": {
            "time": times,
            "position": [[s[0], s[1]] for s in states],
            "velocity": [[s[2], s[3]] for s in states],
            "acceleration": [list(galaxy.acceleration(s[0], s[1], t)) for s, t in zip(states, times)],
            "energy": [i[0] for i in integrals],
            "angular_momentum": [i[1] for i in integrals],
            "jacobi": [i[2] for i in integrals],
        },
        "checks": {
            "jacobi_max_relative_change": max(abs(i[2] / jacobi0 - 1.0) for i in integrals),
            "ias15_epsilon_check": {
                "epsilon": IAS15_CHECK_EPSILON,
                "max_position_difference_kpc": max_separation(states, fine),
            },
            "regularity": {
                "offset_kpc": REGULARITY_OFFSET,
                "offset_direction": "radial (x), at t = 0",
                "separation_kpc": in_run,
                "max_separation_kpc": max(in_run),
                "limit_kpc": REGULARITY_LIMIT,
                "long_orbits": LONG_ORBITS,
                "long_separation_kpc": separation,
            },
        },
        "rebound_leapfrog": leapfrog,
        "python_kdk": kdk,
        "provenance": {
            "generator": "scripts/rebound_reference.py",
            "command": command,
            "rebound_version": rebound.__version__,
            "integrator": "IAS15",
            "ias15_epsilon": IAS15_EPSILON,
            "ias15_adaptive_mode": "PRS23 (REBOUND default)",
            "gravity": "none (massless test particle, additional_forces callback)",
            "frame": "inertial, spiral rotating at the pattern speed",
            "python": platform.python_version(),
        },
    }


def dumps(value, indent=0):
    """JSON with one line per list of numbers (and per row of a list of such lists)."""
    pad = "  " * indent
    if isinstance(value, dict):
        items = [f'{pad}  {json.dumps(k)}: {dumps(v, indent + 1)}' for k, v in value.items()]
        return "{\n" + ",\n".join(items) + "\n" + pad + "}"
    if isinstance(value, list) and value and all(isinstance(v, list) for v in value):
        rows = [pad + "  " + json.dumps(v) for v in value]
        return "[\n" + ",\n".join(rows) + "\n" + pad + "]"
    if isinstance(value, list) and value and isinstance(value[0], dict):
        return "[\n" + ",\n".join(pad + "  " + dumps(v, indent + 1) for v in value) + "\n" + pad + "]"
    return json.dumps(value)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="reference_data/orbits", help="output folder")
    parser.add_argument("--only", default="", help="comma-separated orbit labels (default: all)")
    args = parser.parse_args()
    if rebound.__version__ != REBOUND_VERSION:
        sys.exit(f"rebound {rebound.__version__} is installed; the references are made with {REBOUND_VERSION}")
    check_gradient(Galaxy(STANDARD_POTENTIAL))
    command = ".venv-rebound/bin/python scripts/rebound_reference.py"
    os.makedirs(args.out, exist_ok=True)
    wanted = [s for s in args.only.split(",") if s]
    for label, name, factor, strength, description in CASES:
        if wanted and label not in wanted:
            continue
        ref = orbit_reference(label, name, factor, strength, description, command)
        path = os.path.join(args.out, name + ".json")
        with open(path, "w") as f:
            f.write(dumps(ref) + "\n")
        reg = ref["checks"]["regularity"]
        lf = ", ".join(f"T/{r['steps_per_period']}: {r['position_error_kpc']:.3g} kpc" for r in ref["rebound_leapfrog"])
        print(
            f"{label}: R in [{ref['radius_range'][0]:.3f}, {ref['radius_range'][1]:.3f}] kpc, "
            f"E_J drift {ref['checks']['jacobi_max_relative_change']:.1e}, "
            f"IAS15 eps check {ref['checks']['ias15_epsilon_check']['max_position_difference_kpc']:.1e} kpc, "
            f"1e-9 offset -> {reg['max_separation_kpc']:.2e} kpc in {ORBITS} T "
            f"({reg['long_separation_kpc'][-1]:.2e} at {LONG_ORBITS} T); leapfrog at 10 T: {lf}; wrote {path}"
        )


if __name__ == "__main__":
    main()
