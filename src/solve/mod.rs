//! **Solving and statistics**: the optimisers and what a fit reports, for any model that gives
//! one scalar per sample.
//!
//! The model interface and the method names ([`solver`]), the one-pass Levenberg–Marquardt
//! ([`lm`]), the paper's conjugate gradient as a faithful reference mode ([`paper_cg`]),
//! running a method with its conditioning, covariance and report ([`fit`]), the same held off
//! the combinations the samples do not determine ([`projected`]), the trimmed refit
//! that leaves glitches out ([`robust`]) and the spread statistics of a residual series
//! ([`stats`]).
//!
//! May use: the base (`crate::error`, `crate::parallel`). Nothing here knows the sensor: a new
//! solver or a new fit setting goes here, a new model term goes in [`crate::model`].

pub mod fit;
pub mod lm;
pub mod paper_cg;
pub mod projected;
pub mod robust;
pub mod solver;
pub mod stats;
