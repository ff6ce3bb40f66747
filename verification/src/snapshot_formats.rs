//! The snapshot formats the `feather` command writes besides the solver's npz
//! files (`[output] format`): HDF5 in SWIFT's layout, with the `hdf5` feature.

use feather::run::Observation;
use feather::scene::{Scene, SnapshotFormat};
use std::path::Path;

/// What to build to write HDF5 snapshots, for the error of a build without them.
pub const HDF5_BUILD: &str = "install the HDF5 library and pkg-config (Debian: apt-get install libhdf5-dev \
                              pkg-config) and build with `cargo build --release --features feather-verify/hdf5`";

/// Writes a run's snapshots in its scene's extra format as the run shows them.
pub struct ExtraSnapshots {
    #[cfg(feature = "hdf5")]
    hdf5: Option<crate::hdf5_snapshot::Hdf5Snapshots>,
}

impl ExtraSnapshots {
    /// The writer for `scene`'s format into `dir` (the folder of its npz
    /// snapshots); an error when this build cannot write that format.
    pub fn for_scene(scene: &Scene, dir: &Path) -> Result<Self, String> {
        match scene.output.format {
            SnapshotFormat::Npz => Ok(Self {
                #[cfg(feature = "hdf5")]
                hdf5: None,
            }),
            #[cfg(feature = "hdf5")]
            SnapshotFormat::Hdf5 => {
                use crate::hdf5_snapshot::{Hdf5Snapshots, SnapshotFrame};
                Ok(Self { hdf5: Some(Hdf5Snapshots::new(dir, SnapshotFrame::of(scene))) })
            }
            #[cfg(not(feature = "hdf5"))]
            SnapshotFormat::Hdf5 => {
                let _ = dir;
                Err(format!("[output] format = \"hdf5\": this feather was built without HDF5; {HDF5_BUILD}"))
            }
        }
    }

    pub fn observe(&mut self, observation: &Observation<'_>) {
        #[cfg(feature = "hdf5")]
        if let Some(writer) = &mut self.hdf5 {
            writer.observe(observation);
        }
        #[cfg(not(feature = "hdf5"))]
        let _ = observation;
    }

    /// The first write error, if any.
    pub fn finish(self) -> Result<(), String> {
        #[cfg(feature = "hdf5")]
        if let Some(error) = self.hdf5.and_then(|w| w.error) {
            return Err(error);
        }
        Ok(())
    }
}
