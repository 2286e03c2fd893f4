//! # vfc: virtual fixtures for robot control
//!
//! Objectives and constraints on a robot ("follow this goal", "stay above this
//! plane") are combined every control cycle into one constrained least-squares
//! problem over the joint increments `dq`:
//!
//! ```text
//! min_{x,s}  ||Cx x - d||^2 + ||Cs s||^2
//! s.t.       Ax x + As s <= b,   Ex x + Es s = f,   Ls <= s <= Us
//! ```
//!
//! [`optimizer`] holds that problem (the tableau), the seed's index protocol and
//! two solver backends: an exact dense dual active-set method and Clarabel.
#![deny(unsafe_code)]
#![warn(missing_docs)]

pub mod alloc_counter;
pub mod dsl;
pub mod fixture;
pub mod geometry;
pub mod model;
pub mod optimizer;
pub mod runtime;
pub mod sim;
pub mod state;

/// The README's Rust examples, compiled and run as doc tests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
