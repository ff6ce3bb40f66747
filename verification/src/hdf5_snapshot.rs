//! Snapshots as HDF5 in SWIFT's snapshot layout, so that swiftsimio, yt and
//! sarracen read a 2D run as they read SWIFT's: `Header` (BoxSize, Dimension = 2,
//! NumPart_*, Time), `Units`, and `PartType0` with SWIFT's dataset names, each
//! carrying its unit exponents.
//!
//! The layout follows SWIFT's `src/single_io.c` and `src/common_io.c` as
//! swiftsimio 12 reads them: every numeric attribute is a length-1 array, BoxSize
//! has three entries (the third min(Lx, Ly), as SWIFT writes it in 2D), vectors
//! are N x 3 with z = 0, and positions lie in [0, BoxSize), so they are shifted
//! by the domain's lower corner. SWIFT's smoothing length is the kernel support
//! over its 2D `kernel_gamma` (Dehnen & Aly 2012, table 1, H/sigma for nu = 2:
//! 1.778002 for the cubic spline), which for feather's support 2h is
//! 2h / kernel_gamma. Written only with the `hdf5` feature.

use crate::hdf5_file::{create_file, Location, Native};
use feather::kernel::SceneKernel;
use feather::particles::Particles;
use feather::run::Observation;
use feather::scene::{EosChoice, PotentialChoice, Scene};
use std::path::{Path, PathBuf};

/// SWIFT's particle types (gas, dark matter, background dark matter, sinks, stars, black holes, neutrinos).
const PARTICLE_TYPES: usize = 7;

/// SWIFT's 2D `kernel_gamma` of `kernel`, its support over its smoothing length
/// (Dehnen & Aly 2012, table 1, H/sigma for nu = 2, as in SWIFT's `kernel_hydro.h`).
pub fn swift_kernel_gamma_2d(kernel: SceneKernel) -> f64 {
    match kernel {
        SceneKernel::CubicSpline => 1.778002,
        SceneKernel::WendlandC2 => 1.897367,
        SceneKernel::WendlandC4 => 2.171239,
        SceneKernel::WendlandC6 => 2.415230,
    }
}

/// Centimetres in a kiloparsec (IAU 2015), the galaxy scenes' length unit.
const KPC_CM: f64 = 3.085_677_581_491_367e21;

/// Grams in a solar mass (IAU 2015 nominal), the unit named for the galaxy
/// scenes' gas mass, which is arbitrary without self-gravity.
const MSUN_G: f64 = 1.988_409_870_698_051e33;

/// The unit system of a scene, in cgs: mass, length, time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Units {
    pub mass_g: f64,
    pub length_cm: f64,
    pub time_s: f64,
}

impl Units {
    /// Galaxy scenes are in kpc and km/s (time unit kpc/(km/s), SPEC.md section 1);
    /// the other scenes are dimensionless, written as cgs units of 1.
    pub fn of(scene: &Scene) -> Self {
        match scene.potential {
            PotentialChoice::SpiralGalaxy(_) => Self { mass_g: MSUN_G, length_cm: KPC_CM, time_s: KPC_CM / 1e5 },
            PotentialChoice::None => Self { mass_g: 1.0, length_cm: 1.0, time_s: 1.0 },
        }
    }
}

/// What a snapshot needs besides the particles.
#[derive(Debug, Clone)]
pub struct SnapshotFrame {
    pub min: [f64; 2],
    pub max: [f64; 2],
    pub units: Units,
    /// The ideal gas's adiabatic index, if the gas is ideal.
    pub gamma: Option<f64>,
    /// SWIFT's kernel_gamma of the scene's kernel.
    pub kernel_gamma: f64,
    pub run_name: String,
}

impl SnapshotFrame {
    pub fn of(scene: &Scene) -> Self {
        let gamma = match scene.eos {
            EosChoice::IdealGas(p) => Some(p.gamma),
            _ => None,
        };
        Self {
            min: scene.domain.min,
            max: scene.domain.max,
            units: Units::of(scene),
            gamma,
            kernel_gamma: swift_kernel_gamma_2d(scene.hydro.kernel),
            run_name: scene.name.clone(),
        }
    }
}

/// Writes `snapshot_NNNN.hdf5` beside each npz snapshot of a run, as the run
/// shows them to its observer (a resume shows the earlier ones again, which
/// rewrites them with the same content).
pub struct Hdf5Snapshots {
    dir: PathBuf,
    frame: SnapshotFrame,
    next: usize,
    /// The first write error; the run goes on, and the command reports it at the end.
    pub error: Option<String>,
}

impl Hdf5Snapshots {
    pub fn new(dir: &Path, frame: SnapshotFrame) -> Self {
        Self { dir: dir.to_path_buf(), frame, next: 0, error: None }
    }

    /// Writes the observed state if it is a snapshot.
    pub fn observe(&mut self, observation: &Observation<'_>) {
        if !observation.snapshot {
            return;
        }
        let path = self.dir.join(format!("snapshot_{:04}.hdf5", self.next));
        self.next += 1;
        if self.error.is_none() {
            if let Err(e) = write_snapshot(&path, observation.particles, observation.time, &self.frame) {
                self.error = Some(e);
            }
        }
    }
}

/// Writes one snapshot to `path`, under a temporary name renamed when complete.
pub fn write_snapshot(path: &Path, particles: &Particles, time: f64, frame: &SnapshotFrame) -> Result<(), String> {
    let partial = path.with_extension("hdf5.partial");
    let written = create_file(&partial).and_then(|file| {
        write_contents(&file, particles, time, frame)?;
        file.close()
    });
    written
        .and_then(|_| std::fs::rename(&partial, path).map_err(|e| e.to_string()))
        .map_err(|e| format!("cannot write {}: {e}", path.display()))
}

fn write_contents(file: &Location, p: &Particles, time: f64, frame: &SnapshotFrame) -> Result<(), String> {
    let n = p.id.len();
    let (lx, ly) = (frame.max[0] - frame.min[0], frame.max[1] - frame.min[1]);

    let header = file.group("Header")?;
    header.attribute("BoxSize", &[lx, ly, lx.min(ly)])?;
    header.attribute("Dimension", &[2i32])?;
    header.attribute("Time", &[time])?;
    header.attribute("Redshift", &[0.0f64])?;
    header.attribute("Scale-factor", &[1.0f64])?;
    let mut count = [0i64; PARTICLE_TYPES];
    count[0] = n as i64;
    header.attribute("NumPart_ThisFile", &count)?;
    header.attribute("NumPart_Total", &count.map(|c| c as u32))?;
    header.attribute("NumPart_Total_HighWord", &[0u32; PARTICLE_TYPES])?;
    header.attribute("MassTable", &[0.0f64; PARTICLE_TYPES])?;
    header.attribute("Flag_Entropy_ICs", &[0u32; PARTICLE_TYPES])?;
    header.attribute("NumFilesPerSnapshot", &[1i32])?;
    header.attribute("ThisFile", &[0i32])?;
    header.text("Code", "feather")?;
    header.text("RunName", &frame.run_name)?;
    header.text("OutputType", "FullVolume")?;

    let u = frame.units;
    for name in ["Units", "InternalCodeUnits"] {
        let group = file.group(name)?;
        group.attribute("Unit mass in cgs (U_M)", &[u.mass_g])?;
        group.attribute("Unit length in cgs (U_L)", &[u.length_cm])?;
        group.attribute("Unit time in cgs (U_t)", &[u.time_s])?;
        group.attribute("Unit current in cgs (U_I)", &[1.0f64])?;
        group.attribute("Unit temperature in cgs (U_T)", &[1.0f64])?;
    }
    file.group("Cosmology")?.attribute("Cosmological run", &[0i32])?;
    let hydro = file.group("HydroScheme")?;
    hydro.attribute("Dimension", &[2i32])?;
    if let Some(gamma) = frame.gamma {
        hydro.attribute("Adiabatic index", &[gamma])?;
    }

    let gas = file.group("PartType0")?;
    let vector = |v: &dyn Fn(usize) -> [f64; 3]| (0..n).flat_map(v).collect::<Vec<f64>>();
    let positions = vector(&|i| [p.position[i].x - frame.min[0], p.position[i].y - frame.min[1], 0.0]);
    let velocities = vector(&|i| [p.velocity[i].x, p.velocity[i].y, 0.0]);
    let h: Vec<f64> = p.h.iter().map(|h| 2.0 * h / frame.kernel_gamma).collect();
    let field = |name, values, columns, exponents, description| Field { name, values, columns, exponents, description };
    for f in [
        field("Coordinates", &positions, 3, [0.0, 1.0, 0.0], "Positions of the particles (z = 0)"),
        field("Velocities", &velocities, 3, [0.0, 1.0, -1.0], "Velocities of the particles (z = 0)"),
        field("Masses", &p.mass, 1, [1.0, 0.0, 0.0], "Masses of the particles"),
        field("SmoothingLengths", &h, 1, [0.0, 1.0, 0.0], "Kernel support over SWIFT's 2D kernel_gamma of the kernel"),
        field("Densities", &p.density, 1, [1.0, -2.0, 0.0], "Surface densities of the particles (2D: mass per area)"),
        field("Pressures", &p.pressure, 1, [1.0, 0.0, -2.0], "Pressures of the particles (2D: force per length)"),
        field(
            "InternalEnergies",
            &p.internal_energy,
            1,
            [0.0, 2.0, -2.0],
            "Specific internal energies of the particles",
        ),
    ] {
        dataset(&gas, f.name, f.values, f.columns, f.exponents, u, f.description)?;
    }
    let ids: Vec<u64> = p.id.iter().map(|id| id + 1).collect();
    dataset(&gas, "ParticleIDs", &ids, 1, [0.0; 3], u, "Identities of the particles (feather's id + 1)")
}

/// A `PartType0` dataset of floats: its name, values, values per particle,
/// mass, length and time exponents, and description.
struct Field<'a> {
    name: &'a str,
    values: &'a [f64],
    columns: usize,
    exponents: [f64; 3],
    description: &'a str,
}

/// One `PartType0` dataset of `columns` (1 or 3) per particle, with SWIFT's
/// unit attributes for the mass, length and time `exponents`.
fn dataset<T: Native>(
    group: &Location,
    name: &str,
    values: &[T],
    columns: usize,
    exponents: [f64; 3],
    units: Units,
    description: &str,
) -> Result<(), String> {
    let data = group.dataset(name, values, columns)?;
    let data = data.location();
    let [m, l, t] = exponents;
    for (attribute, exponent) in
        [("U_M exponent", m), ("U_L exponent", l), ("U_t exponent", t), ("U_I exponent", 0.0), ("U_T exponent", 0.0)]
    {
        data.attribute(attribute, &[exponent as f32])?;
    }
    data.attribute("h-scale exponent", &[0.0f32])?;
    data.attribute("a-scale exponent", &[0.0f32])?;
    let cgs = units.mass_g.powf(m) * units.length_cm.powf(l) * units.time_s.powf(t);
    data.attribute("Conversion factor to CGS (not including cosmological corrections)", &[cgs])?;
    data.attribute("Conversion factor to physical CGS (including cosmological corrections)", &[cgs])?;
    data.text("Expression for physical CGS units", &format!("U_M^{m} U_L^{l} U_t^{t} [ g^{m} cm^{l} s^{t} ]"))?;
    data.text("Description", description)?;
    data.text("Lossy compression filter", "None")?;
    data.attribute("Value stored as physical", &[0i32])?;
    data.attribute("Property can be converted to comoving", &[1i32])
}
