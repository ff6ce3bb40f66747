"""Reads a feather run's HDF5 snapshots back as the SPH ecosystem's tools do.

(a) h5py: every snapshot_NNNN.hdf5 of RUN_DIR holds SWIFT's groups and
    attributes, and the same particle state as the run's snapshot_NNNN.npz
    (exactly: the values are copies, shifted or scaled as documented in
    verification/src/hdf5_snapshot.rs);
(b) swiftsimio loads the last one, with a 2D box, its time and its units;
(c) swiftsimio's projection of the gas mass gives the mean surface density of
    the box, total mass over area (the projection conserves mass: the relative
    difference is at most 1e-3, pixel quadrature; the swiftsimio 12.4
    prototype measured 2e-7), and is saved as a PNG to look at.

Usage: python scripts/check_hdf5_snapshot.py RUN_DIR [--png FILE]
"""

import argparse
import pathlib
import sys
import tomllib

import h5py
import matplotlib
import numpy as np
import swiftsimio
import unyt
from swiftsimio.visualisation.projection import project_gas

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

# SWIFT's 2D kernel_gamma (support over smoothing length) of each feather kernel:
# Dehnen & Aly (2012), table 1, H/sigma for nu = 2.
SWIFT_KERNEL_GAMMA_2D = {
    "cubic_spline": 1.778002,
    "wendland_c2": 1.897367,
    "wendland_c4": 2.171239,
    "wendland_c6": 2.415230,
}
UNIT_NAMES = {
    "Unit mass in cgs (U_M)",
    "Unit length in cgs (U_L)",
    "Unit time in cgs (U_t)",
    "Unit current in cgs (U_I)",
    "Unit temperature in cgs (U_T)",
}


def check_against_npz(hdf5_path, npz_path, domain_min, kernel_gamma):
    """The HDF5 snapshot holds the npz snapshot's state, in SWIFT's names and shapes."""
    npz = np.load(npz_path)
    with h5py.File(hdf5_path, "r") as f:
        header = f["Header"].attrs
        assert header["Dimension"].shape == (1,) and header["Dimension"][0] == 2
        assert header["BoxSize"].shape == (3,)
        n = int(header["NumPart_ThisFile"][0])
        assert n == len(npz["id"]) == int(header["NumPart_Total"][0]), hdf5_path
        assert header["Time"][0] == npz["time"], hdf5_path
        assert set(f["Units"].attrs) == UNIT_NAMES
        gas = f["PartType0"]
        for name in gas:
            for unit in ["U_M", "U_L", "U_t", "U_I", "U_T"]:
                assert gas[name].attrs[f"{unit} exponent"].shape == (1,), (name, unit)
        position = gas["Coordinates"][:]
        assert position.shape == (n, 3) and np.all(position[:, 2] == 0)
        assert np.array_equal(position[:, :2], npz["position"] - domain_min)
        assert np.array_equal(gas["Velocities"][:, :2], npz["velocity"])
        assert np.array_equal(gas["Masses"][:], npz["mass"])
        assert np.array_equal(gas["Densities"][:], npz["density"])
        assert np.array_equal(gas["Pressures"][:], npz["pressure"])
        if "internal_energy" in npz:
            assert np.array_equal(gas["InternalEnergies"][:], npz["internal_energy"])
        assert np.array_equal(gas["ParticleIDs"][:], npz["id"].astype(np.uint64) + 1)
        h = gas["SmoothingLengths"][:] * kernel_gamma / 2
        assert np.allclose(h, npz["h"], rtol=1e-15, atol=0), "SmoothingLengths is not 2 h / kernel_gamma"
    return n


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run_dir", type=pathlib.Path)
    parser.add_argument("--png", type=pathlib.Path, default=None)
    args = parser.parse_args()
    scene = tomllib.loads((args.run_dir / "used_scene.toml").read_text())
    domain_min = np.array(scene["domain"]["min"])
    kernel_gamma = SWIFT_KERNEL_GAMMA_2D[scene["hydro"]["kernel"]]
    snapshots = sorted(args.run_dir.glob("snapshot_*.hdf5"))
    if not snapshots:
        sys.exit(f"error: no snapshot_*.hdf5 in {args.run_dir}")
    for path in snapshots:
        n = check_against_npz(path, path.with_suffix(".npz"), domain_min, kernel_gamma)
    print(f"(a) h5py: {len(snapshots)} snapshots of {n} particles equal their npz snapshots")

    last = snapshots[-1]
    data = swiftsimio.load(str(last))
    meta = data.metadata
    assert int(meta.dimension) == 2
    box = meta.boxsize.to_value(meta.units.length)
    extent = np.array(scene["domain"]["max"]) - domain_min
    assert np.allclose(box[:2], extent), (box, extent)
    print(
        f"(b) swiftsimio {swiftsimio.__version__}: {last.name} at time {meta.time}, box {meta.boxsize}, "
        f"densities in {data.gas.densities.units}, {len(data.gas.masses)} gas particles"
    )

    image = project_gas(data, resolution=256, project="masses", backend="renormalised", periodic=True)
    expected = data.gas.masses.sum() / (meta.boxsize[0] * meta.boxsize[1])
    relative = float((image.mean() / expected).to_value(unyt.dimensionless)) - 1
    print(f"(c) projection: mean {float(image.mean().v):.6e} against M/A {float(expected.v):.6e}, {relative:+.2e}")
    assert abs(relative) <= 1e-3, "the projection's mean is not the box's mean surface density"
    if args.png:
        fig, ax = plt.subplots(figsize=(5.5, 4.5))
        shown = ax.imshow(image.T.v, origin="lower", extent=[0, box[0], 0, box[1]], cmap="viridis")
        fig.colorbar(shown, label=f"surface density [{image.units}]")
        ax.set_title(f"swiftsimio project_gas: {last.name}")
        fig.tight_layout()
        fig.savefig(args.png, dpi=110)
        print(f"    saved {args.png}")


if __name__ == "__main__":
    main()
