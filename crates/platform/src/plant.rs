//! The three-axis gimbal platform plant: what the alignment algorithms drive.
//!
//! It holds the full 3-D attitude `C_p^n` (a unit quaternion), the gimbal and servo
//! states, the base attitude with its sway, and one run's sensor triads (conventions:
//! [`crate::frames`]). Each step's [`Command`] chooses the drive mode:
//!
//! * **Stabilized** (`Command::Stabilized { rate }`, ω_cmd in platform axes \[rad/s\]): the
//!   platform's inertial rate solves the gyro model, `ω* = K⁻¹(ω_cmd − Δ − δ_on − δ(t))`
//!   (followed through a first-order lag when τ > 0), so the gyro errors become drift; the
//!   attitude steps exactly, `C_p^n ← exp(−[Ω^n×]dt) · C_p^n · exp([ω_ip^p×]dt)`.
//! * **Servo / caged** (`Command::Servo { gimbal }`, gimbal angles \[rad\], not wrapped):
//!   each gimbal follows through [`crate::servo`], and `C_p^n = C_b^n(t) · C_p^b(α)`.
//! * A Servo command after Stabilized ones **cages** the platform at its current gimbal
//!   angles; a Stabilized one after Servo ones **frees** it. It starts stabilized.
//!
//! Outputs ([`Measurement`], at the step's end): `gyro`, the mean inertial rate over the
//! step \[rad/s\]; `accel`, the mean specific force \[m/s²\]; `gimbal()`, the angle-sensor
//! readings \[rad\]. The truth is only in [`Plant::truth`] and [`Plant::attitude`].
//!
//! Random draws: at construction ([`Plant::new`]) gyro triad, accelerometer triad
//! ([`crate::sensor`]), sway ([`crate::sway`]); each step gyro, accelerometer, sway,
//! angle-sensor noise. A step's [`Draws`] ([`Plant::draw`]) depend only on the config and
//! the RNG, so one plant can draw for all of a run's algorithms ([`Plant::step_with`]).
//!
//! State, modes, outputs and draw order in full: `docs/plant.md`.

use crate::earth::SiteConfig;
use crate::error::{PlatformError, Result, finite, non_negative, positive};
use crate::frames::{
    self, HalfAngles, PitchRollHeading, exp_rotation_vector, increment_xyz, rate_axes_xyz,
    rotation_and_axes_xyz, rotation_vector, rotation_xyz, same_bits, same_vector_bits,
};
use crate::gimbal::{self, AngleSensor, GimbalConfig, Readout, TrueAngles, check_lock};
use crate::lanes::{Left, Q2, Right};
use crate::sensor::{AccelConfig, AccelNoiseConfig, GyroConfig, GyroNoiseConfig, Triad};
use crate::servo::Servo;
use crate::sway::{Sway, SwayConfig};
use crate::units::DEG;
use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};
use rand::Rng;
use serde::{Deserialize, Serialize};
use std::f64::consts::FRAC_PI_2;

mod lockstep;
mod noise_lanes;
mod servo_lanes;
pub use lockstep::{DrawLanes, LANES, LaneStep, PlantLanes};
pub use noise_lanes::NoiseLanes;
pub use servo_lanes::{ServoLanes, ServoStep};

/// The vehicle on the pad: its attitude in n and its sway.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BaseConfig {
    /// Body heading \[deg\] (about Up, counter-clockwise seen from above; [`crate::frames`]).
    pub heading_deg: f64,
    /// Body pitch \[deg\].
    pub pitch_deg: f64,
    /// Body roll \[deg\].
    pub roll_deg: f64,
    /// Wind sway.
    pub sway: SwayConfig,
}

/// Everything a plant is built from (one run's random draws come from the RNG).
///
/// TOML, with every key optional:
/// ```
/// let cfg: gyroalign_platform::PlantConfig = toml::from_str(r#"
///     dt_s = 0.01
///     [site]
///     latitude_deg = 45.0
///     gravity = { fixed_m_per_s2 = 9.81 }
///     [initial_misalignment_deg]
///     pitch = 3.0
///     roll = 2.0
///     heading = 1.0
///     [gyro.noise]
///     arw_deg_per_sqrt_h = 1e-3
/// "#).unwrap();
/// assert!(cfg.validate().is_ok());
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlantConfig {
    /// Time step \[s\], > 0. Default 0.01 (the paper's 100 Hz).
    pub dt_s: f64,
    /// Stabilization-loop time constant τ \[s\], ≥ 0; 0 = ideal. Default 0.
    pub stabilization_lag_s: f64,
    /// Where the pad is, and which gravity.
    pub site: SiteConfig,
    /// The vehicle's attitude and sway.
    pub base: BaseConfig,
    /// Initial platform attitude as the misalignment vector φ \[deg\]
    /// (`C_p^n = exp([φ×])`, pitch = φ_E, roll = φ_N, heading = φ_U). Default the
    /// paper's 3°, 2°, 1°.
    pub initial_misalignment_deg: PitchRollHeading,
    /// Gimbal lock margin, servos, angle sensors.
    pub gimbal: GimbalConfig,
    /// Gyro triad errors.
    pub gyro: GyroConfig,
    /// Accelerometer triad errors.
    pub accel: AccelConfig,
}

impl Default for PlantConfig {
    fn default() -> Self {
        Self {
            dt_s: 0.01,
            stabilization_lag_s: 0.0,
            site: SiteConfig::default(),
            base: BaseConfig::default(),
            initial_misalignment_deg: PitchRollHeading {
                pitch: 3.0,
                roll: 2.0,
                heading: 1.0,
            },
            gimbal: GimbalConfig::default(),
            gyro: GyroConfig::default(),
            accel: AccelConfig::default(),
        }
    }
}

impl PlantConfig {
    /// Checks every field; errors name it by its TOML path.
    pub fn validate(&self) -> Result<()> {
        positive("dt_s", self.dt_s)?;
        non_negative("stabilization_lag_s", self.stabilization_lag_s)?;
        self.site.validate()?;
        finite("base.heading_deg", self.base.heading_deg)?;
        finite("base.pitch_deg", self.base.pitch_deg)?;
        finite("base.roll_deg", self.base.roll_deg)?;
        self.base.sway.validate()?;
        let m = &self.initial_misalignment_deg;
        finite("initial_misalignment_deg.pitch", m.pitch)?;
        finite("initial_misalignment_deg.roll", m.roll)?;
        finite("initial_misalignment_deg.heading", m.heading)?;
        self.gimbal.validate()?;
        // The servo is integrated in ⌈50 ω_n dt⌉ substeps a step: bounded here.
        if self.gimbal.servo.natural_frequency_hz * self.dt_s > 3.0 {
            return Err(PlatformError::invalid(
                "gimbal.servo.natural_frequency_hz",
                crate::error::show(self.gimbal.servo.natural_frequency_hz),
                "must be <= 3/dt_s (at most ~950 servo substeps a plant step; 300 Hz at 100 Hz)",
            ));
        }
        self.gyro.validate()?;
        self.accel.validate()
    }
}

/// A [`PlantConfig`] validated once ([`PlantConfig::checked`]): plants built from it
/// ([`Plant::from_valid`]) check nothing again.
#[derive(Debug, Clone, PartialEq)]
pub struct ValidPlantConfig(PlantConfig);

impl ValidPlantConfig {
    /// The config.
    pub fn config(&self) -> &PlantConfig {
        &self.0
    }

    /// The same config with other sensor noise, which alone is validated (errors under
    /// `gyro` and `accel`, the keys of a scenario's noise case).
    pub fn with_noise(&self, gyro: &GyroNoiseConfig, accel: &AccelNoiseConfig) -> Result<Self> {
        gyro.validate().map_err(|e| e.at("gyro"))?;
        accel.validate().map_err(|e| e.at("accel"))?;
        let mut c = self.0.clone();
        c.gyro.noise = gyro.clone();
        c.accel.noise = accel.clone();
        Ok(Self(c))
    }
}

impl PlantConfig {
    /// The config, validated ([`PlantConfig::validate`]).
    pub fn checked(self) -> Result<ValidPlantConfig> {
        self.validate()?;
        Ok(ValidPlantConfig(self))
    }
}

/// What an algorithm sends to the plant for one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Command {
    /// Stabilized mode: torquing rate command ω_cmd in platform axes [rad/s].
    Stabilized {
        /// ω_cmd [rad/s].
        rate: Vector3<f64>,
    },
    /// Servo (caged) mode: commanded gimbal angles (outer, middle, inner) \[rad\].
    Servo {
        /// α_c \[rad\].
        gimbal: Vector3<f64>,
    },
}

/// The drive mode the plant is in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// Stabilized (torquing) mode.
    Stabilized,
    /// Servo (caged) mode.
    Servo,
}

/// What an algorithm sees after one step: sensor outputs and angle-sensor readings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measurement {
    /// Time at the end of the step \[s\].
    pub t: f64,
    /// Gyro outputs: mean inertial rate over the step, in platform axes [rad/s].
    pub gyro: Vector3<f64>,
    /// Accelerometer outputs: mean specific force over the step, platform axes [m/s²].
    pub accel: Vector3<f64>,
    /// The angle-sensor readings, formed when read ([`Self::gimbal`]).
    readout: Readout,
}

impl Measurement {
    /// Gimbal angle-sensor readings (outer, middle, inner) \[rad\], in (−π, π], at the end
    /// of the step.
    ///
    /// Formed when called: in servo mode from the servo's angles; in stabilized mode from
    /// the platform's attitude relative to the base, by three `atan2` (some 60 ns), which
    /// a step does not spend for the algorithms that never read the gimbals there.
    pub fn gimbal(&self) -> Vector3<f64> {
        self.readout.read()
    }
}

/// The plant's true state, for metrics only.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Truth {
    /// Time \[s\].
    pub t: f64,
    /// Platform attitude `C_p^n`.
    pub attitude: UnitQuaternion<f64>,
    /// Base (body) attitude `C_b^n`, sway included.
    pub base_attitude: UnitQuaternion<f64>,
    /// True gimbal angles (outer, middle, inner) \[rad\].
    pub gimbal: Vector3<f64>,
    /// Gimbal rates of the servo [rad/s]; `None` in stabilized mode.
    pub servo_rate: Option<Vector3<f64>>,
    /// The drive mode.
    pub mode: Mode,
}

impl Truth {
    /// The misalignment vector φ = (φ_E, φ_N, φ_U) \[rad\]: `C_p^n = exp([φ×])`.
    pub fn misalignment(&self) -> Vector3<f64> {
        frames::misalignment(&self.attitude)
    }

    /// The paper's Euler pitch, roll, heading \[rad\] of the platform.
    pub fn euler(&self) -> PitchRollHeading {
        frames::euler(&self.attitude)
    }
}

/// What a step on a moving base keeps of the state at its start.
struct SwayBefore {
    /// Sway angles at t.
    angles: Vector3<f64>,
    /// `J` of the sway angles at t.
    axes: Matrix3<f64>,
    /// `C_n^b(t)`.
    base_inv: UnitQuaternion<f64>,
}

/// A servo step at rest on a static base (the servo angles did not change over it, no
/// sway): its mean rate and the attitude at its end depend only on the attitude at its
/// start and on state that stays fixed while the servo is at rest (`servo_attitude`,
/// `base_left`, the Earth rate, dt), so they are kept and reused while the start attitude
/// is the same bit for bit. Dropped whenever that state can change (a moving servo, a
/// moving base, caging).
#[derive(Debug, Clone, Copy)]
struct RestStep {
    /// `C_p^n` at the step's start.
    start: UnitQuaternion<f64>,
    /// The mean inertial rate over the step [rad/s].
    mean: Vector3<f64>,
    /// `C_p^n` at the step's end.
    attitude: UnitQuaternion<f64>,
}

/// One step's random draws ([module doc](self)): the sensors' noise samples, the base sway
/// at the step's end and the angle-sensor noise.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Draws {
    /// Gyro noise [rad/s].
    gyro: Vector3<f64>,
    /// Accelerometer noise [m/s²].
    accel: Vector3<f64>,
    /// Sway angles at the step's end \[rad\] (zero on a static base).
    sway: Vector3<f64>,
    /// Angle-sensor noise (outer, middle, inner) \[rad\].
    angle: Vector3<f64>,
}

/// The gimbaled platform on its base, with one run's sensors.
///
/// ```
/// use gyroalign_platform::{Command, Plant, PlantConfig};
/// use nalgebra::Vector3;
/// use rand::SeedableRng;
///
/// let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(7);
/// let cfg = PlantConfig::default(); // perfect sensors, paper's initial errors 3°, 2°, 1°
/// let mut plant = Plant::new(&cfg, &mut rng).unwrap();
/// // Hold the platform: torque at the Earth rate it would need if it were aligned.
/// let omega = cfg.site.earth_rate_n();
/// for _ in 0..100 {
///     let m = plant.step(&Command::Stabilized { rate: omega }, &mut rng).unwrap();
///     assert!(m.accel.z > 9.7); // the platform is only a few degrees off level
/// }
/// let phi = plant.truth().misalignment();
/// assert!((phi.x - 3f64.to_radians()).abs() < 1e-5); // pitch error, 1 s later
/// ```
#[derive(Debug, Clone)]
pub struct Plant {
    dt: f64,
    steps: u64,
    /// Steps drawn for ([`Plant::draw`]).
    drawn: u64,
    /// Ω^n [rad/s].
    earth_rate: Vector3<f64>,
    /// g [m/s²].
    gravity: f64,
    /// exp(−[Ω^n×]dt), as the left factor of a product.
    earth_step: Left,
    /// C_b0^n, the base without sway.
    base_nominal: UnitQuaternion<f64>,
    /// C_b^n(t).
    base: UnitQuaternion<f64>,
    /// `base` as the left factor of a product.
    base_left: Left,
    /// C_n^b(t).
    base_inv: UnitQuaternion<f64>,
    /// C_p^n(t).
    attitude: UnitQuaternion<f64>,
    mode: Mode,
    /// ω_ip^p: the lag state in stabilized mode, the last mean rate in servo mode [rad/s].
    rate: Vector3<f64>,
    /// τ > 0.
    lagged: bool,
    /// e^{−dt/τ}.
    lag_keep: f64,
    /// τ(1 − e^{−dt/τ})/dt: weight of the old rate in the step's mean.
    lag_mean: f64,
    servo: Servo,
    /// `C_p^b` and `J` of the servo angles at t (servo mode).
    servo_attitude: UnitQuaternion<f64>,
    servo_axes: Matrix3<f64>,
    /// The half-angle sines and cosines they are made of.
    servo_halves: HalfAngles,
    /// The last servo step at rest, if the servo has been at rest since (servo mode).
    rest: Option<RestStep>,
    /// The sway's generator (advanced by [`Plant::draw`]).
    sway: Sway,
    /// Sway angles at t.
    sway_angles: Vector3<f64>,
    /// `J` of the sway angles at t.
    sway_axes: Matrix3<f64>,
    /// Row 0 of `C_n^b(t)`: with column 2 of `C_p^n` it gives `sin α₁ = (C_p^b)₀₂`, the
    /// middle gimbal angle's sine, for the lock test of a stabilized step.
    base_row0: Vector3<f64>,
    /// True gimbal angles at t \[rad\] in servo mode (the servo's), and at the start; in
    /// stabilized mode they are formed from the attitude when needed ([`Self::gimbal`]).
    gimbal: Vector3<f64>,
    /// The servo angles `gimbal` was wrapped from, while it is their wrap: a servo at rest
    /// keeps its angles bit for bit, and their wrap is not formed again.
    wrapped_from: Option<Vector3<f64>>,
    lock_margin: f64,
    /// `sin(π/2 − lock_margin)`: a stabilized step is tested for lock when |sin α₁|
    /// exceeds it.
    lock_sin: f64,
    /// f^p(t) [m/s²].
    force: Vector3<f64>,
    /// The last step, a servo step on a static base, left the attitude and the force as it
    /// found them, bit for bit, and from its end the rest step ends where it starts: a
    /// servo step that keeps the angles changes nothing else but the time
    /// ([`Plant::step_idle`]).
    still: bool,
    gyro: Triad,
    accel: Triad,
    angle_sensor: AngleSensor,
}

impl Plant {
    /// Builds a plant from `config`, making this run's random draws from `rng` (module doc
    /// for the order). Fails on an invalid config (naming the field) or when the initial
    /// attitude puts the gimbals in lock.
    pub fn new<R: Rng + ?Sized>(config: &PlantConfig, rng: &mut R) -> Result<Self> {
        config.validate()?;
        Self::assemble(config, rng)
    }

    /// [`Plant::new`] of a config validated once already ([`ValidPlantConfig`]): the same
    /// plant, bit for bit, without checking the config again.
    pub fn from_valid<R: Rng + ?Sized>(config: &ValidPlantConfig, rng: &mut R) -> Result<Self> {
        Self::assemble(&config.0, rng)
    }

    fn assemble<R: Rng + ?Sized>(config: &PlantConfig, rng: &mut R) -> Result<Self> {
        let dt = config.dt_s;
        let gyro = config.gyro.triad(1.0 / dt, rng)?;
        let accel = config.accel.triad(1.0 / dt, rng)?;
        let sway = Sway::new(&config.base.sway, dt, rng)?;
        let earth_rate = config.site.earth_rate_n();
        let b = &config.base;
        let base_nominal = frames::attitude_from_euler(&PitchRollHeading {
            pitch: b.pitch_deg * DEG,
            roll: b.roll_deg * DEG,
            heading: b.heading_deg * DEG,
        });
        let base = base_nominal * rotation_xyz(&sway.angles());
        let phi = config.initial_misalignment_deg.scaled(DEG).to_vector();
        let attitude = frames::attitude_from_misalignment(&phi);
        let lock_margin = config.gimbal.lock_margin_deg * DEG;
        let attitude_pb = base.inverse() * attitude;
        let gimbal = gimbal::angles(&attitude_pb, lock_margin)?;
        let gravity = config.site.gravity();
        let tau = config.stabilization_lag_s;
        let (lag_keep, lag_mean) = if tau > 0.0 {
            let keep = (-dt / tau).exp();
            (keep, -tau * (-dt / tau).exp_m1() / dt)
        } else {
            (0.0, 0.0)
        };
        Ok(Self {
            dt,
            steps: 0,
            drawn: 0,
            earth_rate,
            gravity,
            earth_step: Left::of_unit(&exp_rotation_vector(&(-earth_rate * dt))),
            base_nominal,
            base,
            base_left: Left::of_unit(&base),
            base_inv: base.inverse(),
            attitude,
            mode: Mode::Stabilized,
            rate: attitude.inverse_transform_vector(&earth_rate),
            lagged: tau > 0.0,
            lag_keep,
            lag_mean,
            servo: Servo::new(&config.gimbal.servo, dt, gimbal),
            servo_attitude: attitude_pb,
            servo_axes: gimbal::rate_axes(&gimbal),
            servo_halves: HalfAngles::new(&gimbal),
            rest: None,
            sway_axes: rate_axes_xyz(&sway.angles()),
            sway_angles: sway.angles(),
            sway,
            base_row0: row0(&base.inverse()),
            gimbal,
            wrapped_from: None,
            lock_margin,
            lock_sin: (FRAC_PI_2 - lock_margin).sin(),
            force: attitude.inverse_transform_vector(&Vector3::new(0.0, 0.0, gravity)),
            still: false,
            gyro,
            accel,
            angle_sensor: AngleSensor::new(&config.gimbal.angle_sensor),
        })
    }

    /// Advances one step of `dt` under `cmd` and returns what the sensors read at its end:
    /// [`Self::draw`] then [`Self::step_with`].
    ///
    /// Errors: a non-finite command (naming it), or gimbal lock at the end of the step
    /// (the step is still taken; the run should be treated as failed).
    #[inline(always)]
    pub fn step<R: Rng + ?Sized>(&mut self, cmd: &Command, rng: &mut R) -> Result<Measurement> {
        let draws = self.draw(rng);
        self.step_with(cmd, &draws)
    }

    /// The random draws of the next step, in the order of the [module doc](self); they
    /// advance this plant's noise generators (and sway) only, not the platform.
    #[inline(always)]
    pub fn draw<R: Rng + ?Sized>(&mut self, rng: &mut R) -> Draws {
        self.drawn += 1;
        let gyro = self.gyro.draw_noise(rng);
        let accel = self.accel.draw_noise(rng);
        let sway = if self.sway.is_static() {
            Vector3::zeros()
        } else {
            self.sway.advance(self.drawn as i64 as f64 * self.dt, rng)
        };
        Draws {
            gyro,
            accel,
            sway,
            angle: self.angle_sensor.draw_noise(rng),
        }
    }

    /// Advances one step under `cmd` with the draws `draws`, which must come from
    /// [`Self::draw`] of this plant or of one built from the same config and RNG state
    /// (and drawn as many times), as [`Self::step`] does.
    ///
    /// Errors: as [`Self::step`].
    #[inline(always)]
    pub fn step_with(&mut self, cmd: &Command, draws: &Draws) -> Result<Measurement> {
        self.still = false;
        check_command(cmd)?;
        // The state at t that a moving base needs after the sway has advanced (none for a
        // static base, which is the usual case: nothing to copy).
        let before = if self.sway.is_static() {
            None
        } else {
            Some(self.advance_sway(&draws.sway))
        };
        let gyro = match cmd {
            Command::Stabilized { rate } => {
                // Servo → stabilized (freeing): the loops take over at the current attitude.
                self.mode = Mode::Stabilized;
                self.step_stabilized(rate, &draws.gyro)
            }
            Command::Servo { gimbal } => {
                if self.mode == Mode::Stabilized {
                    self.cage(before.as_ref().map_or(self.base_inv, |b| b.base_inv));
                }
                let rate = self.step_servo(gimbal, before.as_ref());
                self.gyro.output(&rate, &draws.gyro)
            }
        };
        self.steps += 1;
        let angles = match self.mode {
            Mode::Servo => {
                check_lock(self.gimbal.y, self.lock_margin)?;
                TrueAngles::Known(self.gimbal)
            }
            Mode::Stabilized => {
                if self.middle_sine().abs() > self.lock_sin {
                    self.check_lock_stabilized()?;
                }
                TrueAngles::Of {
                    attitude: self.attitude,
                    base_inv: self.base_inv,
                }
            }
        };
        let force = self.specific_force();
        // Still: on a static base, the rest step's start the attitude it ends at, and the
        // force as it was. The sensors and the angle readout keep no state, so a next step
        // whose servo keeps its angles changes only the servo's rates and the time.
        self.still = self.mode == Mode::Servo
            && before.is_none()
            && self
                .rest
                .is_some_and(|r| same_bits(&r.start, &self.attitude))
            && same_vector_bits(&force, &self.force);
        let mean_force = (self.force + force) * 0.5;
        self.force = force;
        Ok(Measurement {
            t: self.time(),
            gyro,
            accel: self.accel.output(&mean_force, &draws.accel),
            readout: Readout {
                angles,
                error: self.angle_sensor.error(&draws.angle),
            },
        })
    }

    /// Takes the step under `cmd` when it would change nothing but the servo's rates and
    /// the time — the last step left the attitude and the force as it found them, and the
    /// servo keeps its angles under the servo command `cmd`, bit for bit — and returns the
    /// time, leaving the plant as [`Self::step_with`] would; does nothing and returns
    /// `None` otherwise. The measurement is not formed: its sensors' noise was drawn by
    /// [`Self::draw`] as for any step. For a runner whose algorithm holds its command
    /// whatever it measures (`docs/lockstep.md`, "Quiet runs").
    #[inline(always)]
    pub fn step_idle(&mut self, cmd: &Command) -> Option<f64> {
        match cmd {
            Command::Servo { gimbal } if self.still && self.servo.step_if_still(gimbal) => {
                self.steps += 1;
                Some(self.time())
            }
            _ => None,
        }
    }

    /// `sin α₁ = (C_p^b)₀₂ = (row 0 of C_n^b) · (column 2 of C_p^n)`, from the quaternion.
    #[inline(always)]
    fn middle_sine(&self) -> f64 {
        let q = self.attitude.quaternion();
        let (w, x, y, z) = (q.w, q.i, q.j, q.k);
        let column2 = Vector3::new(
            2.0 * (x * z + w * y),
            2.0 * (y * z - w * x),
            1.0 - 2.0 * (x * x + y * y),
        );
        self.base_row0.dot(&column2)
    }

    /// The lock test of a stabilized step on the middle angle itself, once its sine has
    /// come near the limit.
    #[cold]
    #[inline(never)]
    fn check_lock_stabilized(&self) -> Result<()> {
        check_lock(self.gimbal_angles().y, self.lock_margin)
    }

    /// The true gimbal angles at t \[rad\].
    fn gimbal_angles(&self) -> Vector3<f64> {
        match self.mode {
            Mode::Servo => self.gimbal,
            Mode::Stabilized => TrueAngles::Of {
                attitude: self.attitude,
                base_inv: self.base_inv,
            }
            .angles(),
        }
    }

    /// Moves the base to the sway angles `s` at the end of the step; returns the state at
    /// its start. Out of line: inlined, the optimiser hoisted its `sin_cos` out of the
    /// moving-base branch, and a static base paid for three of them every step.
    #[inline(never)]
    fn advance_sway(&mut self, s: &Vector3<f64>) -> SwayBefore {
        let before = SwayBefore {
            angles: self.sway_angles,
            axes: self.sway_axes,
            base_inv: self.base_inv,
        };
        self.sway_angles = *s;
        let (q, j) = rotation_and_axes_xyz(s);
        self.base = self.base_nominal * q;
        self.base_left = Left::of_unit(&self.base);
        self.base_inv = self.base.inverse();
        self.base_row0 = row0(&self.base_inv);
        self.sway_axes = j;
        before
    }

    /// Stabilized → servo: the servo engages at the current gimbal angles, at rest
    /// (`base_inv`: `C_n^b` at the start of the step).
    #[cold]
    #[inline(never)]
    fn cage(&mut self, base_inv: UnitQuaternion<f64>) {
        self.wrapped_from = None;
        self.gimbal = TrueAngles::Of {
            attitude: self.attitude,
            base_inv,
        }
        .angles();
        self.mode = Mode::Servo;
        self.servo.cage(self.gimbal);
        self.servo_halves = HalfAngles::new(&self.gimbal);
        (self.servo_attitude, self.servo_axes) = self.servo_halves.rotation_and_axes();
        self.rest = None;
    }

    /// `f^p = C_n^p (0, 0, g)`: g times the third row of `C_p^n`, from the quaternion.
    #[inline]
    fn specific_force(&self) -> Vector3<f64> {
        let q = self.attitude.quaternion();
        let (w, x, y, z) = (q.w, q.i, q.j, q.k);
        let g2 = 2.0 * self.gravity;
        Vector3::new(
            g2 * (x * z - w * y),
            g2 * (y * z + w * x),
            self.gravity - g2 * (x * x + y * y),
        )
    }

    /// Stabilized step; returns the gyro output.
    #[inline(always)]
    fn step_stabilized(&mut self, cmd: &Vector3<f64>, noise: &Vector3<f64>) -> Vector3<f64> {
        let target = self.gyro.input(cmd, noise);
        let (mean, gyro) = if self.lagged {
            let mean = target + (self.rate - target) * self.lag_mean;
            self.rate = target + (self.rate - target) * self.lag_keep;
            (mean, self.gyro.output(&mean, noise))
        } else {
            // The ideal loop nulls the gyro output against the command exactly.
            self.rate = target;
            (target, self.gyro.quantize(cmd))
        };
        // What does not depend on this step's rate is formed from the attitude at t while
        // the rate is still being computed, so that only one product follows it:
        // `C_p^n(t+dt) = [k · exp(−[Ω^n×]dt) C_p^n(t)] · exp([ω×]dt)`, where
        // `k = (3 − |q|²)/2` is the first-order renormalisation with the norm at t: it
        // removes the norm error carried in, to second order, and the products add only
        // their own round-off, so |q| stays within a few ε of 1.
        let q = Q2::from_unit(&self.attitude);
        let renorm = 0.5 * (3.0 - q.norm_squared());
        let earth_turned = self.earth_step.mul(q).scale(renorm);
        let turn = Right::of(Q2::from_unit(&exp_rotation_vector(&(mean * self.dt))));
        self.attitude = turn.mul_left(earth_turned).to_unit();
        gyro
    }

    /// Servo step; returns the platform's mean inertial rate over it.
    fn step_servo(&mut self, cmd: &Vector3<f64>, sway: Option<&SwayBefore>) -> Vector3<f64> {
        let before = self.servo.angle();
        self.servo.step(cmd);
        let after = self.servo.angle();
        // The platform's rotation over the step relative to n, in platform axes at t:
        // C_n^p(t) C_p^n(t+dt) = [C_b^p (sway increment) C_p^b] · (gimbal increment).
        let moved = after != before;
        // At rest on a static base, the step from the same start attitude as the last
        // one at rest gives the same rate and end attitude ([`RestStep`]); the gimbal
        // angles are formed anew (`after` can differ from `before` in the sign of a zero).
        let at_rest = !moved && sway.is_none();
        let start = self.attitude;
        if at_rest
            && let Some(r) = self.rest
            && same_bits(&r.start, &start)
        {
            self.attitude = r.attitude;
            self.rate = r.mean;
            self.set_gimbal(after);
            return r.mean;
        }
        let change = after - before;
        let mut relative = if moved {
            increment_xyz(&self.servo_axes, &change)
        } else {
            UnitQuaternion::identity()
        };
        if let Some(b) = sway {
            let d = increment_xyz(&b.axes, &(self.sway_angles - b.angles));
            let in_p = self.servo_attitude.inverse_transform_vector(&d.imag());
            relative = UnitQuaternion::new_unchecked(Quaternion::from_parts(d.w, in_p)) * relative;
        }
        // Inertial increment: C_n^p(t) exp([Ω^n×]dt) C_p^n(t+dt) = exp([C_n^p Ω^n dt ×]) · relative.
        let earth = exp_rotation_vector(
            &(self.attitude.inverse_transform_vector(&self.earth_rate) * self.dt),
        );
        let inertial = Q2::from_unit(&earth).mul(Q2::from_unit(&relative));
        let mean = rotation_vector(&inertial.to_unit()) / self.dt;
        if moved {
            self.servo_halves.advance(&after, &change);
            (self.servo_attitude, self.servo_axes) = self.servo_halves.rotation_and_axes();
        }
        self.attitude = self
            .base_left
            .mul(Q2::from_unit(&self.servo_attitude))
            .to_unit();
        self.rate = mean;
        self.set_gimbal(after);
        self.rest = at_rest.then_some(RestStep {
            start,
            mean,
            attitude: self.attitude,
        });
        mean
    }

    /// The gimbal angles of the servo angles `after` \[rad\], wrapped into (−π, π].
    #[inline(always)]
    fn set_gimbal(&mut self, after: Vector3<f64>) {
        if self
            .wrapped_from
            .is_some_and(|a| same_vector_bits(&a, &after))
        {
            return;
        }
        self.gimbal = after.map(gimbal::wrap);
        self.wrapped_from = Some(after);
    }

    /// The true state, for metrics only (the gimbal angles are formed from the attitude in
    /// stabilized mode: [`Self::attitude`] is the cheap accessor for a per-step metric).
    pub fn truth(&self) -> Truth {
        Truth {
            t: self.time(),
            attitude: self.attitude,
            base_attitude: self.base,
            gimbal: self.gimbal_angles(),
            servo_rate: (self.mode == Mode::Servo).then(|| self.servo.rate()),
            mode: self.mode,
        }
    }

    /// The true platform attitude `C_p^n`, for metrics only.
    #[inline]
    pub fn attitude(&self) -> UnitQuaternion<f64> {
        self.attitude
    }

    /// Whether the plant depends on its RNG: a per-run sigma, a noise term, a random sway
    /// or angle-sensor noise is not zero. When it does not, plants of the same config
    /// built from any RNG state behave the same bit for bit, whatever they draw — every
    /// run of a Monte Carlo case is the same run.
    pub fn is_random(&self) -> bool {
        self.gyro.is_random()
            || self.accel.is_random()
            || self.sway.is_random()
            || self.angle_sensor.is_random()
    }

    /// This run's gyro triad (its per-run draws), for metrics only.
    pub fn gyro_triad(&self) -> &Triad {
        &self.gyro
    }

    /// This run's accelerometer triad (its per-run draws), for metrics only.
    pub fn accel_triad(&self) -> &Triad {
        &self.accel
    }

    /// Time step \[s\].
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Time \[s\]: steps taken × dt.
    pub fn time(&self) -> f64 {
        // Through i64: one conversion instruction instead of u64's several, and the same
        // value for any count below 2⁶³.
        self.steps as i64 as f64 * self.dt
    }

    /// The current drive mode.
    pub fn mode(&self) -> Mode {
        self.mode
    }
}

/// A command must be finite.
#[inline]
/// Row 0 of the rotation matrix of `q`.
fn row0(q: &UnitQuaternion<f64>) -> Vector3<f64> {
    q.to_rotation_matrix().matrix().row(0).transpose()
}

#[inline(always)]
fn check_command(cmd: &Command) -> Result<()> {
    let v = match cmd {
        Command::Stabilized { rate } => rate,
        Command::Servo { gimbal } => gimbal,
    };
    // One test on the sum in the usual case: it is finite if every element is (it can
    // also overflow for huge finite elements, which the search in `command_error` then
    // clears).
    if (v.x + v.y + v.z).is_finite() {
        Ok(())
    } else {
        command_error(cmd)
    }
}

/// [`check_command`] when the sum of the elements is not finite: names the first
/// non-finite element, if any.
#[cold]
#[inline(never)]
pub(crate) fn command_error(cmd: &Command) -> Result<()> {
    let (name, v) = match cmd {
        Command::Stabilized { rate } => ("command.rate", rate),
        Command::Servo { gimbal } => ("command.gimbal", gimbal),
    };
    match v.iter().position(|x| !x.is_finite()) {
        None => Ok(()),
        Some(i) => Err(PlatformError::invalid(
            format!("{name}[{i}]"),
            v[i],
            "must be finite",
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_xoshiro::Xoshiro256PlusPlus;

    #[test]
    fn lag_weights_are_the_exact_first_order_solution() {
        let cfg = PlantConfig {
            stabilization_lag_s: 0.05,
            initial_misalignment_deg: PitchRollHeading::default(),
            ..PlantConfig::default()
        };
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
        let mut p = Plant::new(&cfg, &mut rng).unwrap();
        let start = p.rate;
        let cmd = Vector3::new(1e-3, 0.0, 0.0);
        for _ in 0..10 {
            p.step(&Command::Stabilized { rate: cmd }, &mut rng)
                .unwrap();
        }
        // ω(t) = ω* + (ω₀ − ω*) e^{−t/τ}, here t = 0.1 s = 2τ.
        let want = cmd + (start - cmd) * (-2.0f64).exp();
        assert!((p.rate - want).norm() < 1e-16, "{}", (p.rate - want).norm());
    }

    #[test]
    fn a_servo_step_at_rest_is_reused_bit_for_bit() {
        // `a` keeps its rest step, `b` forgets it before every step: both must agree
        // exactly, through caging, rest, a turn and rest again.
        let mut rng_a = Xoshiro256PlusPlus::seed_from_u64(3);
        let mut a = Plant::new(&PlantConfig::default(), &mut rng_a).unwrap();
        let mut b = a.clone();
        let mut rng_b = rng_a.clone();
        let hold = a.truth().gimbal;
        let turned = hold + Vector3::new(0.0, 0.0, 1e-3);
        for k in 0..2000 {
            let gimbal = if k < 700 { hold } else { turned };
            let cmd = Command::Servo { gimbal };
            let ma = a.step(&cmd, &mut rng_a).unwrap();
            // `b` forgets every shortcut of a servo at rest: the rest step, the servo's
            // fixed point and the wrapped gimbal angles.
            b.rest = None;
            b.servo.forget_rest();
            b.wrapped_from = None;
            let mb = b.step(&cmd, &mut rng_b).unwrap();
            let bits = |v: &Vector3<f64>| v.map(f64::to_bits);
            assert_eq!(bits(&ma.gyro), bits(&mb.gyro), "step {k}");
            assert_eq!(bits(&ma.accel), bits(&mb.accel), "step {k}");
            assert_eq!(bits(&ma.gimbal()), bits(&mb.gimbal()), "step {k}");
            assert!(same_bits(&a.attitude, &b.attitude), "step {k}");
        }
        // The shortcuts were in use at the end (the servo settled on the turned angles).
        assert!(a.rest.is_some() && a.wrapped_from.is_some() && a.servo.at_rest());
    }

    #[test]
    fn non_finite_commands_are_rejected_by_name() {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
        let mut p = Plant::new(&PlantConfig::default(), &mut rng).unwrap();
        let e = p
            .step(
                &Command::Servo {
                    gimbal: Vector3::new(0.0, 0.0, f64::NAN),
                },
                &mut rng,
            )
            .unwrap_err();
        assert_eq!(e.to_string(), "command.gimbal[2] = NaN: must be finite");
    }
}
