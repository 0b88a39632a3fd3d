//! The arithmetic the laws, the plant and the summary are written in, once: [`Real`], which one
//! run's `f64` and W runs' [`Lanes`] (W = 4 with AVX2, 8 with AVX-512, chosen at run time by
//! `pulp`) both are. A formula reads as its equation (`kappa * sigma.abs().sqrt()`), and the
//! one-run case is the same code at `V = f64`, so that a run's numbers are a lane's.
//!
//! A run's numbers must not depend on its lane or on W. The basic IEEE operations (+, −, ×, ÷,
//! √) round the same at every width, and nothing here fuses them; sin and cos are computed from
//! them ([`sin_cos`]). Moving a struct between runs and lanes is [`Gather`], written once per
//! struct by [`lanewise!`](crate::lanewise).
//!
//! Lane code must be inlined into the function `pulp` compiles for the CPU's instructions: every
//! operation here is `#[inline(always)]`, and a closure around one may not be (outside that
//! function each operation is a call). `core/benches/runs.rs` fails if the lanes fall below
//! twice the plain loop's speed.

mod gather;
mod real;
mod trig;

pub use gather::{Each, Gather, MAX, each_lane};
pub use real::{Lanes, Mask, Real};
pub use trig::{atan, sin_cos, sin_cos1};
