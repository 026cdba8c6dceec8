//! The plant of gyroalign: frames and rotations, the Earth, the inertial-sensor error model
//! of the paper (Naumchenko et al., Vestnik MEPhI 11(6), 2022, eqs. 1–4) and the
//! three-axis gimbaled platform that the alignment algorithms drive.
//!
//! This crate knows nothing of alignment algorithms. An algorithm talks to a [`Plant`]
//! only through [`Plant::step`]: a [`Command`] in (a torquing rate in stabilized mode, or
//! gimbal angles in servo mode), a [`Measurement`] out (gyro and accelerometer outputs,
//! gimbal angle-sensor readings). The true attitude and misalignment are in
//! [`Plant::truth`], for metrics.
//!
//! # Map of the crate
//!
//! * [`frames`]: **every frame and sign convention** (ENU, platform axes and the paper's,
//!   misalignment φ, Euler angles), rotation exp/log, the kinematics and psi-angle equations;
//! * [`earth`]: Earth rate and WGS-84 normal gravity, the site;
//! * [`sensor`]: the gyro and accelerometer triads of paper eqs. 1–4;
//! * [`gimbal`]: gimbal geometry (outer x, middle y, inner z = platform vertical), angles ↔
//!   attitude, gimbal lock, angle sensors;
//! * [`servo`], [`sway`], [`plant`]: the gimbal servo, base sway, the plant and its step;
//! * [`units`]: human units → SI, each factor once;
//! * [`lanes`]: two- and four-lane arithmetic, for [`PlantLanes`] and [`ServoLanes`].
//!
//! Configs are plain structs in human units with the unit in the key name, serde with
//! `deny_unknown_fields` and defaults, validated with errors that name the field, its value
//! and the allowed range ([`PlatformError`]).

#![warn(missing_docs)]

pub mod earth;
mod error;
pub mod frames;
pub mod gimbal;
pub mod lanes;
pub mod plant;
pub mod sensor;
pub mod servo;
pub mod sway;
pub mod units;

pub use error::{PlatformError, Result};

/// The range checks every config of the workspace uses: each returns the value, or an
/// [`PlatformError::InvalidParameter`] naming the field, its value and what is allowed.
pub mod check {
    pub use crate::error::{
        finite, finite3, limit, non_negative, non_negative3, positive, under, within,
    };
}
pub use plant::{
    BaseConfig, Command, DrawLanes, Draws, LANES, LaneStep, Measurement, Mode, NoiseLanes, Plant,
    PlantConfig, PlantLanes, ServoLanes, ServoStep, Truth, ValidPlantConfig,
};
