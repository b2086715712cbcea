//! The OACA guarantee, checked (`docs/guarantee.md`).
//!
//! - [`spec`]: the statement written independently of the law: the grid limit `D`, the
//!   covered set `S`, the exact held-acceleration plant and the tolerances.
//! - [`strata`]: the states where the guarantee is hardest, sampled on purpose.
//! - [`check`]: one period from a state (the induction step) and full runs.
//! - [`limits`]: full runs with a joint range and a speed limit besides the target.
//! - [`campaign`]: all three at scale on all cores, reproducible from a seed.
//! - [`axis`]: the law on one axis in exact error space, sample by sample.
//! - [`arm`]: the guarantee on a full arm, through computed torque on the exact model.

pub mod arm;
pub mod axis;
pub mod campaign;
pub mod check;
pub mod disturbance;
pub mod limits;
pub mod margin;
pub mod spec;
pub mod strata;
mod track;

pub use spec::{CONVERGED, CROSSING_TOLERANCE, GROWTH_TOLERANCE};
