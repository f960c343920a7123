//! # dmocc — discrete mechanics and optimal control for constrained multibody systems
//!
//! Layers, each knowing only those below it:
//! - [`ipopt`]: the safe binding to the system's Ipopt (the only module with `unsafe`);
//! - [`mechanics`]: director rigid bodies, joints, null space, midpoint variational integrator;
//! - [`ocp`]: the DMOCC transcription of an optimal control problem into an Ipopt NLP;
//! - [`scenario`]: TOML scenario files, validated and converted into mechanics and OCP types;
//! - [`report`]: solution files, tables and figures.
#![warn(missing_docs)]

pub mod ipopt;
pub mod mechanics;
pub mod ocp;
pub mod report;
pub mod scenario;

/// The nalgebra version of the public types (`Vector3`, `Matrix3`, `DVector`, ...), so
/// that a user need not pin it by hand: `use dmocc::nalgebra::Vector3;`.
pub use nalgebra;

/// README's Rust examples, compiled and run as doc-tests.
#[doc = include_str!("../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;
