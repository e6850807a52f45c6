//! `iqv-models`: the bundled mechanisms of `models/`, compiled by `iqv-compiler`.
//!
//! Every module below is `@generated`; regenerate with `cargo run -p iqv-compiler -- regenerate`
//! (a test fails when they are stale). This file is written by hand: declare new models here.
//! Generated code is formatted by the generator, not rustfmt, and straight-line code trips
//! style lints by design, so both are switched off per module.
//!
//! `examples/` closes the loop on these models: `cargo run -p iqv-models --example
//! joint_space_puma` (also `operational_pose_ur5`, `slider_crank_fung`, `observer_yasukawa`).
#![no_std]

/// The serial models and the slider-crank in single precision (`--scalar f32`), feature
/// `f32`: `iqv_models::f32::puma560::Puma560` implements `Dynamics<6, f32>`, ...
#[cfg(feature = "f32")]
pub mod f32;

/// Herman's DDArm, 3-DOF direct-drive arm (reconstructed parameters).
#[rustfmt::skip]
#[allow(clippy::all, clippy::pedantic)]
pub mod ddarm;

/// A planar four-bar linkage closed by a loop-closure declaration (textbook values).
#[rustfmt::skip]
#[allow(clippy::all, clippy::pedantic)]
pub mod four_bar;

/// The four-bar linkage as a joint tree closed by a loop declaration.
#[rustfmt::skip]
#[allow(clippy::all, clippy::pedantic)]
pub mod four_bar_joints;

/// Franka Emika Panda, 7 DOF (modified DH; Gaz et al. 2019 identified parameters).
#[rustfmt::skip]
#[allow(clippy::all, clippy::pedantic)]
pub mod panda;

/// Planar 2-link arm (textbook values).
#[rustfmt::skip]
#[allow(clippy::all, clippy::pedantic)]
pub mod planar2;

/// Planar 2-link arm with tip point masses: the observer-based contact test case (reconstructed values).
#[rustfmt::skip]
#[allow(clippy::all, clippy::pedantic)]
pub mod planar2_contact;

/// PUMA 560, 6 DOF (Armstrong, Khatib & Burdick 1986, as in Corke's toolbox).
#[rustfmt::skip]
#[allow(clippy::all, clippy::pedantic)]
pub mod puma560;

/// A spatial slider-crank (RSSP) with spatial pose-expression bodies (textbook-style values).
#[rustfmt::skip]
#[allow(clippy::all, clippy::pedantic)]
pub mod rssp;

/// Fung & Chang's quick-return mechanism (closed chain; reconstructed dimensions and masses).
#[rustfmt::skip]
#[allow(clippy::all, clippy::pedantic)]
pub mod quick_return;

/// Solo-12 quadruped on a floating base (example-robot-data URDF, BSD-3-Clause): `Dynamics<18,
/// f64, 19>`, `FloatingBase<18, 19>`.
#[rustfmt::skip]
#[allow(clippy::all, clippy::pedantic)]
pub mod solo12;

/// Fung & Chang's slider-crank mechanism (closed chain, Q = [phi, theta]).
#[rustfmt::skip]
#[allow(clippy::all, clippy::pedantic)]
pub mod slider_crank;

/// Fung & Chang's toggle mechanism (closed chain; reconstructed dimensions and masses).
#[rustfmt::skip]
#[allow(clippy::all, clippy::pedantic)]
pub mod toggle;

/// Universal Robots UR5, 6 DOF.
#[rustfmt::skip]
#[allow(clippy::all, clippy::pedantic)]
pub mod ur5;

/// Herman's Yasukawa-like 3-DOF arm (reconstructed parameters).
#[rustfmt::skip]
#[allow(clippy::all, clippy::pedantic)]
pub mod yasukawa;

/// Yasukawa-like arm, heavy operational-space variant (reconstructed parameters).
#[rustfmt::skip]
#[allow(clippy::all, clippy::pedantic)]
pub mod yasukawa_heavy;
