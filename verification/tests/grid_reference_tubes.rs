//! The grid code's isothermal Riemann solver (scripts/grid_isothermal_rp2.f90 in PyClaw)
//! against the exact isothermal Riemann solver, on the tubes that
//! `scripts/grid_reference.py --tubes` wrote to reference_data/grid/tubes_200 and tubes_400
//! (CI makes them again and compares). The same tube along x and along y must agree to
//! round-off, the transverse velocity must stay zero, and the L1 error must fall with the
//! cell size as a conservative scheme's does at a discontinuity (as h, so halving h halves
//! it; required: at least 1.5 times smaller).

use feather_verify::exact::isothermal::IsothermalRiemann;
use std::path::{Path, PathBuf};

/// Points per cell at which the exact solution is averaged, so that it is compared as the
/// cell average the finite-volume scheme holds.
const SUBSAMPLES: usize = 64;

fn folder(cells: usize) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../reference_data/grid/tubes_{cells}"))
}

/// (rho_l, u_l, rho_r, u_r, c) of each tube and the time, from the provenance.
fn tubes(cells: usize) -> (Vec<[f64; 5]>, f64) {
    let text = std::fs::read_to_string(folder(cells).join("provenance.json")).unwrap();
    let p: serde_json::Value = serde_json::from_str(&text).unwrap();
    let tubes = p["tubes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| ["rho_l", "u_l", "rho_r", "u_r", "c"].map(|k| t[k].as_f64().unwrap()))
        .collect();
    assert_eq!(p["cells"].as_u64(), Some(cells as u64));
    (tubes, p["time"].as_f64().unwrap())
}

/// Per tube: (L1 error of the density along x, of the velocity along x).
fn errors(cells: usize) -> Vec<(f64, f64)> {
    let (tubes, time) = tubes(cells);
    let path = folder(cells).join("tubes.csv");
    tubes
        .iter()
        .enumerate()
        .map(|(k, &[rho_l, u_l, rho_r, u_r, c])| {
            let mut names = vec![format!("x_{k}")];
            for axis in ["x", "y"] {
                names.extend(["rho", "u", "transverse"].map(|q| format!("{q}_{k}_{axis}")));
            }
            let refs: Vec<&str> = names.iter().map(String::as_str).collect();
            let columns = feather_verify::csv::read_columns(&path, &refs).unwrap();
            let [x, rho_x, u_x, cross_x, rho_y, u_y, cross_y] = &columns[..] else { unreachable!() };
            assert_eq!(x.len(), cells);
            for i in 0..cells {
                assert!((rho_x[i] - rho_y[i]).abs() <= 1e-12 * rho_x[i], "tube {k}: x and y differ at {i}");
                assert!((u_x[i] - u_y[i]).abs() <= 1e-12 * (1.0 + u_x[i].abs()), "tube {k}: x and y differ at {i}");
                assert!(cross_x[i].abs() < 1e-12 && cross_y[i].abs() < 1e-12, "tube {k}: transverse flow at {i}");
            }
            let exact = IsothermalRiemann::new(rho_l, u_l, rho_r, u_r, c).unwrap();
            let dx = 1.0 / cells as f64;
            let (mut density, mut velocity) = (0.0, 0.0);
            for i in 0..cells {
                let (mut rho, mut u) = (0.0, 0.0);
                for j in 0..SUBSAMPLES {
                    let state = exact.sample((x[i] + dx * ((j as f64 + 0.5) / SUBSAMPLES as f64 - 0.5)) / time);
                    rho += state.density / SUBSAMPLES as f64;
                    u += state.velocity / SUBSAMPLES as f64;
                }
                density += (rho_x[i] - rho).abs() * dx;
                velocity += (u_x[i] - u).abs() * dx;
            }
            (density, velocity)
        })
        .collect()
}

#[test]
fn grid_riemann_solver_converges_to_the_exact_isothermal_solution_along_both_axes() {
    let (coarse, fine) = (errors(200), errors(400));
    for (k, ((dc, vc), (df, vf))) in coarse.iter().zip(&fine).enumerate() {
        eprintln!("tube {k}: density L1 {dc:.3e} -> {df:.3e}, velocity L1 {vc:.3e} -> {vf:.3e}");
        assert!(dc / df >= 1.5 && vc / vf >= 1.5, "tube {k}: L1 {dc:.3e} -> {df:.3e}, velocity {vc:.3e} -> {vf:.3e}");
    }
}
