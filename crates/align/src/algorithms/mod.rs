//! The alignment algorithms: what a real one sees (the plant's [`Measurement`]s, its own
//! clock, the surveyed [`Site`]) in, [`Command`]s out. The truth (the misalignment φ) never
//! enters here; the Monte Carlo layer measures it.
//!
//! | algorithm | mode | source |
//! |---|---|---|
//! | [`two_stage`] | stabilized | the paper's classical algorithm, eqs. 11–17: leveling, then gyrocompassing |
//! | [`optimization`] | servo | the paper's proposal, eqs. 18–20: gradient / conjugate-gradient search on averaged readings ([`cg`]) |
//! | [`analytic`] | servo | average, solve the attitude in one shot (TRIAD / Wahba), rotate there, refine once |
//! | [`kalman`] | stabilized | zero-velocity Kalman filter with closed-loop torquing, optional two-position or carousel schedule |
//!
//! [`AlgorithmConfig`] names them in configs and builds them — for a [`Site`] and the
//! [`datasheet::Datasheet`] of the sensors of the noise case run; [`AlgorithmSpec`] is a
//! scenario's entry of one, with the label its results go by. Conventions are those of
//! `gyroalign_platform::frames`: n = ENU, misalignment φ with `C_p^n = exp([φ×])`,
//! pitch = φ_E, roll = φ_N, heading = φ_U.

pub mod analytic;
mod caged;
pub mod cg;
mod config;
pub mod datasheet;
pub mod kalman;
pub mod optimization;
pub mod two_stage;

pub(crate) use config::check_file_name;
pub use config::{AlgorithmConfig, AlgorithmSpec, MAX_LABEL_LEN};

use crate::error::{AlignError, Result};
use gyroalign_platform::{Command, Measurement, PlantConfig};
use nalgebra::Vector3;

/// Mean Earth radius used by the leveling loops' `V/R` terms (paper eq. 11) \[m\]
/// (IUGG mean radius `R₁ = (2a + b)/3` of WGS-84).
pub const EARTH_RADIUS: f64 = 6_371_008.8;

/// Gyrocompassing needs the horizontal Earth rate `Ω cos L`; beyond this latitude \[deg\]
/// the algorithms refuse to run. At 80° `Ω cos L` = 2.6 °/h and the heading error from a
/// given east-gyro error is 5.8 times the equator's (3.6 times 52° N's).
pub const MAX_GYROCOMPASS_LATITUDE_DEG: f64 = 80.0;

/// What an algorithm is told before it starts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Site {
    /// Time step \[s\].
    pub dt: f64,
    /// Latitude L \[rad\].
    pub latitude: f64,
    /// Gravity g at the site \[m/s²\].
    pub gravity: f64,
    /// Earth rate Ω \[rad/s\].
    pub earth_rate: f64,
    /// Gimbal lock margin \[rad\] (the algorithm must not command closer to lock).
    pub lock_margin: f64,
}

impl Site {
    /// The site an algorithm is told for a plant built from `cfg` (the same latitude,
    /// gravity model and step: the pad is surveyed).
    pub fn from_plant(cfg: &PlantConfig) -> Self {
        Self {
            dt: cfg.dt_s,
            latitude: cfg.site.latitude(),
            gravity: cfg.site.gravity(),
            earth_rate: gyroalign_platform::earth::EARTH_RATE,
            lock_margin: cfg.gimbal.lock_margin_deg.to_radians(),
        }
    }

    /// `Ω^n = Ω (0, cos L, sin L)` \[rad/s\].
    pub fn earth_rate_n(&self) -> Vector3<f64> {
        self.earth_rate * Vector3::new(0.0, self.latitude.cos(), self.latitude.sin())
    }

    /// `Ω cos L` \[rad/s\].
    pub fn omega_north(&self) -> f64 {
        self.earth_rate * self.latitude.cos()
    }

    /// Errors unless gyrocompassing is possible here (|L| ≤
    /// [`MAX_GYROCOMPASS_LATITUDE_DEG`]); `who` names the algorithm in the message.
    pub fn require_gyrocompass(&self, who: &str) -> Result<()> {
        let deg = self.latitude.to_degrees();
        if deg.abs() <= MAX_GYROCOMPASS_LATITUDE_DEG {
            Ok(())
        } else {
            Err(AlignError::invalid(
                "site.latitude_deg",
                deg,
                format!(
                    "{who} needs gyrocompassing, which is impossible this close to a pole: |latitude| must be <= {MAX_GYROCOMPASS_LATITUDE_DEG}°"
                ),
            ))
        }
    }
}

/// Where an algorithm is in its schedule, for time-series markers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Marker {
    /// Stage index; its meaning is the algorithm's `STAGES[stage]`.
    pub stage: u8,
    /// Iteration (optimization, analytic) or filter update count (kalman); 0 otherwise.
    pub iteration: u32,
}

/// An algorithm behind a box, as [`AlgorithmConfig::build`] makes it; it clones (every
/// algorithm is plain data), so a campaign builds each once and clones it for every run.
pub type BoxedAlgorithm = Box<dyn Algorithm + Send + Sync>;

/// Cloning behind a [`BoxedAlgorithm`]; implemented for every `Algorithm + Clone`.
pub trait CloneAlgorithm {
    /// A boxed copy.
    fn clone_box(&self) -> BoxedAlgorithm;
}

impl<T: Algorithm + Clone + Send + Sync + 'static> CloneAlgorithm for T {
    fn clone_box(&self) -> BoxedAlgorithm {
        Box::new(self.clone())
    }
}

impl Clone for BoxedAlgorithm {
    fn clone(&self) -> Self {
        self.clone_box()
    }
}

/// An alignment algorithm: measurements in, commands out.
pub trait Algorithm: CloneAlgorithm {
    /// Stage names, indexed by [`Marker::stage`].
    fn stages(&self) -> &'static [&'static str];
    /// The first command, before any measurement.
    fn start(&mut self) -> Command;
    /// The next command, given the measurement at the end of the last step.
    fn step(&mut self, m: &Measurement) -> Command;
    /// Where the algorithm is now.
    fn marker(&self) -> Marker;
    /// The time the algorithm declared itself aligned (its own stop rule), if it has.
    fn aligned_at(&self) -> Option<f64> {
        None
    }
    /// The azimuth (about Up, counter-clockwise) of the orientation the algorithm aligns the
    /// platform to \[rad\]: 0 (the platform along E, N, U) unless it turns the platform on
    /// purpose, as the two-position schedule does. The misalignment is measured from
    /// `R_U(reference_azimuth)`, after the plant has taken the step last commanded and
    /// before the algorithm sees its measurement: the azimuth that step reaches.
    fn reference_azimuth(&self) -> f64 {
        0.0
    }
    /// Whether [`Self::reference_azimuth`] is 0 at every step of every run (then the
    /// lockstep engine never asks it). The default, `false`, has it asked at every step.
    fn never_turns_reference(&self) -> bool {
        false
    }
    /// The algorithm's own 1-σ of its misalignment estimate `[pitch, roll, heading]`
    /// \[rad\], if it has one (the Kalman filter's covariance).
    fn reported_sigma(&self) -> Option<Vector3<f64>> {
        None
    }
    /// Whether the algorithm holds: from now on every [`Self::step`] returns the command it
    /// returned last and changes nothing, whatever it measures, and the other methods
    /// answer as now (a caged algorithm done with its search). The runners then skip its
    /// steps while the plant is quiet ([`gyroalign_platform::Plant::step_idle`]). Default
    /// `false`, always right.
    fn holds(&self) -> bool {
        false
    }
    /// The algorithm as the two-stage loops, which the lockstep engine steps four runs at
    /// a time in columns ([`two_stage::TwoStageLanes`]); `None` for the others.
    fn two_stage(&mut self) -> Option<&mut two_stage::TwoStage> {
        None
    }
    /// The algorithm as the Kalman filter, which the lockstep engine steps four runs at a
    /// time in columns ([`kalman::KalmanLanes`]); `None` for the others.
    fn kalman(&mut self) -> Option<&mut kalman::Kalman> {
        None
    }
    /// The algorithm as the analytic one, whose tracking windows the lockstep engine keeps
    /// four runs at a time in columns ([`analytic::TrackingLanes`]); `None` for the others.
    fn analytic(&mut self) -> Option<&mut analytic::Analytic> {
        None
    }
    /// The algorithm as the optimization, whose schedules and windows the lockstep engine
    /// keeps four runs at a time in columns ([`optimization::WindowLanes`]); `None` for
    /// the others.
    fn optimization(&mut self) -> Option<&mut optimization::Optimization> {
        None
    }
}
