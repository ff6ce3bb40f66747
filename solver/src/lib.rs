//! feather: a compact 2D SPH solver for gas in spiral galaxies, with standard SPH
//! (Wada & Koda 2004) and relative-pressure SPH (Abel 2011). See SPEC.md for the
//! equations each module implements.

pub mod active;
pub mod analysis;
pub mod diagnostics;
pub mod domain;
pub mod eos;
pub mod hydro;
pub mod ic;
pub mod integrate;
pub mod io;
pub mod kernel;
pub mod neighbour_tree;
pub mod neighbours;
pub mod pair_block;
pub mod particles;
pub mod potential;
pub mod run;
pub mod scene;
pub mod scheme;
pub mod smoothing;
pub mod timebins;
