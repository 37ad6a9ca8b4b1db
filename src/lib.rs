//! Paneling: cost-optimised paneling of architectural freeform surfaces.
//!
//! Data flows one way: [`io`] loads → [`geom`] builds seams and samples → [`molds`] fits →
//! [`solve`] chooses the mold depot and optimises → [`quality`] verifies → [`io`] exports, and
//! on the web `web` hands the result to the renderer.

pub mod analytic;
pub mod bench;
pub mod clock;
pub mod cost;
pub mod datasets;
pub mod geom;
pub mod io;
pub mod math;
pub mod molds;
pub mod par;
pub mod problem;
pub mod quality;
pub mod rational;
pub mod solution;
pub mod solve;

pub use io::error::{Error, ErrorKind, InputError, Result};

#[cfg(all(target_arch = "wasm32", feature = "viewer"))]
pub mod render;
#[cfg(target_arch = "wasm32")]
pub mod web;
