//! The industry's fine alignment (not in the paper): a zero-velocity Kalman filter with
//! closed-loop torquing, in stabilized mode, standing, two-position or turning (carousel).
//!
//! The algorithm propagates its own **nominal** attitude `Ĉ_p^n` with the rates it
//! commands, and the filter estimates the error `δφ`, `C_p^n = exp([δφ×]) Ĉ_p^n` (n = ENU;
//! Titterton & Weston 2nd ed. §10.2.3, §12.2). Ten states, biases in platform axes:
//!
//! `x = [δφ_E, δφ_N, δφ_U, δV_E, δV_N, ε_x, ε_y, ε_z, ∇_x, ∇_y]`
//!
//! ```text
//! δφ̇ = −Ω^n × δφ − R ε + w_g             (psi-angle equation)
//! δV̇ = (−g δφ_N, g δφ_E) + (R ∇)_EN + w_a
//! ε̇  = w_ε,   ∇̇ = w_∇                    (random walks; zero for constant biases)
//! z   = V = δV + v
//! ```
//!
//! with `R = R_U(ψ_c)` the commanded azimuth (0, then π after the turn). Every `update_s`
//! it propagates exactly (Φ = exp(F T), `Q_d` by Van Loan, IEEE TAC 1978), updates on zero
//! velocity, and folds the estimate into the nominal (multiplicative reset). The platform
//! is torqued by `ω_cmd = Ĉᵀ(Ω^n − Φ̂/τ_c) + ε̂`, `Φ̂ = log(Ĉ R_Uᵀ)`, with
//! `τ_c = correction_time_s`.
//!
//! Model, sensors, restart and closed loop in full: `docs/kalman.md`; the carousel:
//! `docs/carousel.md`.
use super::datasheet::Datasheet;
use crate::error::{AlignError, Result};
use crate::{Algorithm, Command, Marker, Measurement, Site};
use gyroalign_platform::LANES;
use gyroalign_platform::check::positive;
use gyroalign_platform::frames::{
    exp_rotation_vector, exp_rotation_vector_lanes, rotation_vector, rotation_vector_lanes,
};
use gyroalign_platform::lanes::{F4, M4, Q4, columns3, lane3, scale3};
use gyroalign_platform::units;
use nalgebra::{Matrix3, SMatrix, SVector, UnitQuaternion, Vector2, Vector3};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use std::sync::{Arc, Mutex};

const NX: usize = 10;
type Mat = SMatrix<f64, NX, NX>;
type Vec10 = SVector<f64, NX>;

/// What the filter is told about its sensors (their datasheet), in human units.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct KalmanSensors {
    /// Gyro angle random walk \[°/√h\].
    pub arw_deg_per_sqrt_h: f64,
    /// Accelerometer velocity random walk \[m/s/√h\].
    pub vrw_m_per_s_per_sqrt_h: f64,
    /// Initial 1-σ of each gyro bias \[°/h\].
    pub gyro_bias_sigma_deg_per_h: f64,
    /// Initial 1-σ of each accelerometer bias \[µg\].
    pub accel_bias_sigma_ug: f64,
    /// Gyro bias random walk \[°/h/√h\] (0 = constant biases).
    pub gyro_bias_rw_deg_per_h_per_sqrt_h: f64,
    /// Accelerometer bias random walk \[µg/√h\].
    pub accel_bias_rw_ug_per_sqrt_h: f64,
}

impl Default for KalmanSensors {
    /// A navigation-grade datasheet: ARW 0.001 °/√h, VRW 0.001 m/s/√h, biases 0.01 °/h
    /// and 50 µg, constant.
    fn default() -> Self {
        Self {
            arw_deg_per_sqrt_h: 1e-3,
            vrw_m_per_s_per_sqrt_h: 1e-3,
            gyro_bias_sigma_deg_per_h: 0.01,
            accel_bias_sigma_ug: 50.0,
            gyro_bias_rw_deg_per_h_per_sqrt_h: 0.0,
            accel_bias_rw_ug_per_sqrt_h: 0.0,
        }
    }
}

impl KalmanSensors {
    /// The model of the sensors `sheet` describes: its white noise and random walks as
    /// they are, its constant errors and slow noise as the bias 1-σ, and the slow noise's
    /// drift over the run as bias random walks (see [`Datasheet`]).
    pub fn told(sheet: &Datasheet) -> Self {
        Self {
            arw_deg_per_sqrt_h: sheet.gyro.random_walk / units::DEG_PER_SQRT_H,
            vrw_m_per_s_per_sqrt_h: sheet.accel.random_walk / units::M_PER_S_PER_SQRT_H,
            gyro_bias_sigma_deg_per_h: sheet.gyro_bias_sigma / units::DEG_PER_H,
            accel_bias_sigma_ug: sheet.accel_bias_sigma / units::UG,
            gyro_bias_rw_deg_per_h_per_sqrt_h: sheet.gyro_bias_rw() / units::DEG_PER_H_PER_SQRT_H,
            accel_bias_rw_ug_per_sqrt_h: sheet.accel_bias_rw() / units::UG_PER_SQRT_H,
        }
    }
}

/// Where the filter's sensor model comes from. In TOML `sensors = "scenario"` (the
/// default) or a `[kalman.sensors]` table of [`KalmanSensors`] (every key optional, the
/// defaults those of [`KalmanSensors::default`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum SensorSource {
    /// The truth of the noise case run, as [`KalmanSensors::told`] models it.
    #[default]
    Scenario,
    /// A datasheet given in the config, whatever the sensors are.
    Given(KalmanSensors),
}

impl Serialize for SensorSource {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        match self {
            SensorSource::Scenario => s.serialize_str("scenario"),
            SensorSource::Given(k) => k.serialize(s),
        }
    }
}

impl<'de> Deserialize<'de> for SensorSource {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = SensorSource;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("\"scenario\" or a table of sensor levels")
            }
            fn visit_str<E: serde::de::Error>(
                self,
                v: &str,
            ) -> std::result::Result<Self::Value, E> {
                if v == "scenario" {
                    Ok(SensorSource::Scenario)
                } else {
                    Err(E::invalid_value(serde::de::Unexpected::Str(v), &self))
                }
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(
                self,
                a: A,
            ) -> std::result::Result<Self::Value, A::Error> {
                KalmanSensors::deserialize(serde::de::value::MapAccessDeserializer::new(a))
                    .map(SensorSource::Given)
            }
        }
        d.deserialize_any(V)
    }
}

/// Parameters of the Kalman alignment.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct KalmanConfig {
    /// Filter interval: one propagation and one zero-velocity update \[s\].
    pub update_s: f64,
    /// Zero-velocity measurement noise 1-σ \[m/s\].
    pub velocity_sigma_m_per_s: f64,
    /// Initial 1-σ of the tilts \[deg\].
    pub initial_tilt_sigma_deg: f64,
    /// Initial 1-σ of the heading \[deg\].
    pub initial_heading_sigma_deg: f64,
    /// Time constant of the closed-loop correction `τ_c` \[s\].
    pub correction_time_s: f64,
    /// Do the two-position schedule (a 180° azimuth turn).
    pub two_position: bool,
    /// When the turn starts \[s\].
    pub turn_at_s: f64,
    /// Azimuth rate of the turn \[deg/s\].
    pub turn_rate_deg_per_s: f64,
    /// Propagation pieces per interval during the turn (and of the carousel's interval).
    pub turn_substeps: u32,
    /// Restart the filter once, at this time \[s\] (0 = never): its estimate kept in the
    /// nominal, its state and covariance back to the prior. The first updates linearise
    /// about the initial degrees of error; restarting in the linear regime forgets what
    /// that left (a heading mean of ~0.2 of the RMS; `docs/kalman.md`).
    pub restart_at_s: f64,
    /// Carousel: turn the platform continuously about its vertical at this rate from the
    /// start \[deg/s\], so that the horizontal sensors' biases are modulated away from
    /// the heading (`docs/carousel.md`); 0 = off.
    pub carousel_rate_deg_per_s: f64,
    /// Where the filter's sensor model comes from: the scenario's noise case (default) or
    /// a datasheet given here.
    pub sensors: SensorSource,
}

impl Default for KalmanConfig {
    fn default() -> Self {
        Self {
            update_s: 1.0,
            velocity_sigma_m_per_s: 1e-4,
            initial_tilt_sigma_deg: 3.0,
            initial_heading_sigma_deg: 2.0,
            correction_time_s: 10.0,
            two_position: false,
            turn_at_s: 300.0,
            turn_rate_deg_per_s: 10.0,
            turn_substeps: 10,
            carousel_rate_deg_per_s: 0.0,
            restart_at_s: 30.0,
            sensors: SensorSource::Scenario,
        }
    }
}

impl KalmanConfig {
    /// Checks every field; errors name it as `kalman.<field>`. The filter interval must be
    /// a whole number of plant steps of `dt`.
    pub fn validate(&self, dt: f64) -> Result<()> {
        positive("kalman.update_s", self.update_s)?;
        let k = self.update_s / dt;
        if (k - k.round()).abs() > 1e-6 || k.round() < 1.0 {
            return Err(AlignError::invalid(
                "kalman.update_s",
                self.update_s,
                format!("must be a whole number of plant steps (dt = {dt} s)"),
            ));
        }
        positive("kalman.velocity_sigma_m_per_s", self.velocity_sigma_m_per_s)?;
        positive("kalman.initial_tilt_sigma_deg", self.initial_tilt_sigma_deg)?;
        positive(
            "kalman.initial_heading_sigma_deg",
            self.initial_heading_sigma_deg,
        )?;
        positive("kalman.correction_time_s", self.correction_time_s)?;
        gyroalign_platform::check::non_negative("kalman.turn_at_s", self.turn_at_s)?;
        positive("kalman.turn_rate_deg_per_s", self.turn_rate_deg_per_s)?;
        gyroalign_platform::check::non_negative("kalman.restart_at_s", self.restart_at_s)?;
        gyroalign_platform::check::within(
            "kalman.carousel_rate_deg_per_s",
            self.carousel_rate_deg_per_s,
            0.0,
            MAX_CAROUSEL_RATE_DEG_PER_S,
            "must be within [0, 90] deg/s",
        )?;
        if self.two_position && self.carousel_rate_deg_per_s > 0.0 {
            return Err(AlignError::invalid(
                "kalman.carousel_rate_deg_per_s",
                self.carousel_rate_deg_per_s,
                "must be 0 with two_position = true (one schedule at a time)",
            ));
        }
        if !(1..=MAX_TURN_SUBSTEPS).contains(&self.turn_substeps) {
            return Err(AlignError::invalid(
                "kalman.turn_substeps",
                self.turn_substeps,
                "must be within 1..=1000 (each piece is a 20×20 matrix exponential)",
            ));
        }
        let SensorSource::Given(s) = &self.sensors else {
            return Ok(());
        };
        for (name, v) in [
            ("kalman.sensors.arw_deg_per_sqrt_h", s.arw_deg_per_sqrt_h),
            (
                "kalman.sensors.vrw_m_per_s_per_sqrt_h",
                s.vrw_m_per_s_per_sqrt_h,
            ),
            (
                "kalman.sensors.gyro_bias_sigma_deg_per_h",
                s.gyro_bias_sigma_deg_per_h,
            ),
            ("kalman.sensors.accel_bias_sigma_ug", s.accel_bias_sigma_ug),
            (
                "kalman.sensors.gyro_bias_rw_deg_per_h_per_sqrt_h",
                s.gyro_bias_rw_deg_per_h_per_sqrt_h,
            ),
            (
                "kalman.sensors.accel_bias_rw_ug_per_sqrt_h",
                s.accel_bias_rw_ug_per_sqrt_h,
            ),
        ] {
            gyroalign_platform::check::non_negative(name, v)?;
        }
        Ok(())
    }
}

/// The carousel rate of the default job's `carousel` row \[deg/s\]: a turn a minute.
/// The random walks' heading error falls as 1/rate (red case at 600 s: 1.58′, 0.92′,
/// 0.48′ at 1.5, 3, 6 deg/s), while a scale-factor error turns the rate into a z-gyro bias
/// the filter must estimate (10 ppm: 0.2 °/h; `docs/carousel.md`).
pub const CAROUSEL_RATE_DEG_PER_S: f64 = 6.0;

/// The most propagation pieces per turning interval (`turn_substeps`): each costs a 20×20
/// matrix exponential, and a carousel computes its interval when it is built.
pub const MAX_TURN_SUBSTEPS: u32 = 1000;

/// The fastest carousel accepted \[deg/s\] (a quarter turn per second).
pub const MAX_CAROUSEL_RATE_DEG_PER_S: f64 = 90.0;

/// Stage names of [`Kalman`].
pub const STAGES: &[&str] = &["first position", "turning", "second position"];

/// The discrete model of one interval.
#[derive(Debug, Clone)]
struct Discrete {
    phi: Mat,
    q: Mat,
}

impl Discrete {
    /// No time passing.
    fn identity() -> Self {
        Self {
            phi: Mat::identity(),
            q: Mat::zeros(),
        }
    }
}

/// The continuous process-noise PSDs and the prior variances of the ten states for
/// `cfg`, its sensors from `sheet` unless `cfg` gives them.
fn noise_and_prior(cfg: &KalmanConfig, sheet: &Datasheet) -> (Vec10, Vec10) {
    let w_c = cfg.carousel_rate_deg_per_s.to_radians();
    let s = &match cfg.sensors {
        // Turning, the slow noise at the turn's frequency is white to the heading.
        SensorSource::Scenario if w_c > 0.0 => {
            let (n_g, n_a) = sheet.modulated_white(w_c / (2.0 * PI));
            KalmanSensors {
                arw_deg_per_sqrt_h: n_g / units::DEG_PER_SQRT_H,
                vrw_m_per_s_per_sqrt_h: n_a / units::M_PER_S_PER_SQRT_H,
                ..KalmanSensors::told(sheet)
            }
        }
        SensorSource::Scenario => KalmanSensors::told(sheet),
        SensorSource::Given(k) => k,
    };
    // A carousel's turn makes biases of the scale factor (about z) and the axis
    // misalignment (x, y): the turn rate times each.
    let (sf_bias, mis_bias) = match cfg.sensors {
        SensorSource::Scenario => (
            sheet.gyro_scale_factor_sigma * w_c,
            sheet.gyro_misalignment_sigma * w_c,
        ),
        SensorSource::Given(_) => (0.0, 0.0),
    };
    let arw = s.arw_deg_per_sqrt_h * units::DEG_PER_SQRT_H;
    let vrw = s.vrw_m_per_s_per_sqrt_h * units::M_PER_S_PER_SQRT_H;
    let gyro_rw = s.gyro_bias_rw_deg_per_h_per_sqrt_h * units::DEG_PER_H_PER_SQRT_H;
    let accel_rw = s.accel_bias_rw_ug_per_sqrt_h * units::UG_PER_SQRT_H;
    let gb = s.gyro_bias_sigma_deg_per_h * units::DEG_PER_H;
    let ab = s.accel_bias_sigma_ug * units::UG;
    let tilt = cfg.initial_tilt_sigma_deg.to_radians().powi(2);
    let v = cfg.velocity_sigma_m_per_s.powi(2);
    let q = Vec10::from_column_slice(&[
        arw * arw,
        arw * arw,
        arw * arw,
        vrw * vrw,
        vrw * vrw,
        gyro_rw * gyro_rw,
        gyro_rw * gyro_rw,
        gyro_rw * gyro_rw,
        accel_rw * accel_rw,
        accel_rw * accel_rw,
    ]);
    let p0 = Vec10::from_column_slice(&[
        tilt,
        tilt,
        cfg.initial_heading_sigma_deg.to_radians().powi(2),
        v,
        v,
        gb * gb + mis_bias * mis_bias,
        gb * gb + mis_bias * mis_bias,
        gb * gb + sf_bias * sf_bias,
        ab * ab,
        ab * ab,
    ]);
    (q, p0)
}

/// The Kalman alignment, running.
#[derive(Debug, Clone)]
pub struct Kalman {
    cfg: KalmanConfig,
    site: Site,
    /// Plant steps per filter interval.
    steps_per_update: usize,
    /// Continuous process-noise PSDs per state.
    q_diag: Vec10,
    x: Vec10,
    p: Mat,
    /// The prior covariance (and that of the restart).
    p0: Mat,
    /// Whether the restart is still to come.
    restart_due: bool,
    /// Computed velocity V (E, N) \[m/s\].
    v: Vector2<f64>,
    /// Nominal platform attitude Ĉ_p^n.
    nominal: UnitQuaternion<f64>,
    /// exp(−[Ω^n×]dt).
    earth_step: UnitQuaternion<f64>,
    /// Ω^n (`Site::earth_rate_n`, formed once: two trigonometric calls).
    earth_rate_n: Vector3<f64>,
    /// Commanded azimuth ψ_c \[rad\] and its value at the start of the interval.
    psi: f64,
    psi_start: f64,
    /// `R_U(ψ_c)⁻¹` and the ψ_c it is of (the bits): [`Self::estimate`] reads it every
    /// step, and ψ_c changes only while the platform turns.
    reference_inv: (u64, UnitQuaternion<f64>),
    /// The rate commanded for the next step \[rad/s, platform axes\].
    cmd: Vector3<f64>,
    /// The azimuth that command turns \[rad\].
    in_flight: f64,
    k: usize,
    updates: u32,
    /// Cached interval model at ψ_c = 0 and π.
    still: [Discrete; 2],
    /// The carousel's interval model from ψ_c = 0 (turned to each interval's start).
    carousel: Option<Discrete>,
    /// The covariance's interval ends so far, shared by the filter's clones.
    ends: Arc<Mutex<CovarianceEnds>>,
}

/// Most interval ends [`CovarianceEnds`] keeps (~1.8 kB each): 4096 s of a 1 s interval.
const MAX_KEPT_ENDS: usize = 4096;

/// The covariance's part of a filter's interval ends ([`Kalman::covariance_end`]), in
/// order, for the filter's clones: P reads no measurement, so every run of one job of a
/// campaign (the clones of one filter) goes through the same ends, bit for bit, and only
/// the first to reach an end computes it (`docs/lockstep.md`). An end is taken from here
/// only when the filter's inputs are, to the bit, those it was computed from.
struct CovarianceEnds {
    /// P before the first end.
    first: Mat,
    ends: Vec<CovarianceEnd>,
}

/// One kept interval end: its inputs beside P (whose input is the end before's output)
/// and what it gave.
struct CovarianceEnd {
    input: EndInput,
    phi: Mat,
    gain: Option<Gain>,
    restart: bool,
    p: Mat,
}

/// What an interval end reads beside P and the filter's fixed model: the step count,
/// ψ_c now and at the interval's start (their bits), whether the restart is still due.
#[derive(Debug, Clone, Copy, PartialEq)]
struct EndInput(usize, u64, u64, bool);

/// A filter's debug form shows how many ends are kept, not the ~1.8 kB of each.
impl std::fmt::Debug for CovarianceEnds {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CovarianceEnds")
            .field("kept", &self.ends.len())
            .finish_non_exhaustive()
    }
}

impl CovarianceEnds {
    /// P before end `i` if that end is the next to keep or is kept.
    fn p_before(&self, i: usize) -> Option<&Mat> {
        match i {
            0 => Some(&self.first),
            _ => self.ends.get(i - 1).map(|e| &e.p),
        }
    }

    /// End `i` if it is kept and was computed from `input` and `p`.
    fn get(&self, i: usize, input: EndInput, p: &Mat) -> Option<&CovarianceEnd> {
        let end = self.ends.get(i).filter(|e| e.input == input)?;
        self.p_before(i)
            .filter(|q| same_mat_bits(q, p))
            .map(|_| end)
    }

    /// Keeps `end`, computed from `p`, as end `i` if it is the next and `p` is the P the
    /// ends kept lead to.
    fn keep(&mut self, i: usize, p: &Mat, end: CovarianceEnd) {
        let next = i == self.ends.len() && i < MAX_KEPT_ENDS;
        if next && self.p_before(i).is_some_and(|q| same_mat_bits(q, p)) {
            self.ends.push(end);
        }
    }
}

/// Whether `a` and `b` hold the same bits.
fn same_mat_bits(a: &Mat, b: &Mat) -> bool {
    let (a, b) = (a.as_slice(), b.as_slice());
    a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
}

/// `R_U(ψ)⁻¹ = R_U(−ψ)` as a quaternion, with the bits of `ψ` it is of: formed as the
/// runner forms the reference of its error metric (`run::reference`), so that the
/// lockstep engine can hand the filter that rotation.
fn reference_inv(psi: f64) -> (u64, UnitQuaternion<f64>) {
    let r = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), -psi);
    (psi.to_bits(), r)
}

fn r_u(psi: f64) -> Matrix3<f64> {
    let (s, c) = psi.sin_cos();
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

impl Kalman {
    /// The filter at `site` with `cfg`, its sensor model from `sheet` unless `cfg` gives
    /// one. Errors: invalid `cfg`; a site too close to a pole.
    pub fn new(site: &Site, cfg: &KalmanConfig, sheet: &Datasheet) -> Result<Self> {
        cfg.validate(site.dt)?;
        site.require_gyrocompass("kalman")?;
        let (q_diag, p0) = noise_and_prior(cfg, sheet);
        // nalgebra's exp(F T) counts its squarings from the norm of (F T)^27: past 1e11 that
        // overflows and the count never ends. Refuse what no sensor or site comes near.
        let size = (site.gravity + q_diag.max()) * cfg.update_s;
        if size.is_nan() || size >= 1e10 {
            return Err(AlignError::invalid(
                "kalman.update_s",
                cfg.update_s,
                "times the site's gravity and the sensors' noise PSDs must stay below 1e10 (the filter's interval model overflows)",
            ));
        }
        let w_c = cfg.carousel_rate_deg_per_s.to_radians();
        let steps_per_update = (cfg.update_s / site.dt).round() as usize;
        let earth_rate_n = site.earth_rate_n();
        let mut me = Self {
            cfg: *cfg,
            site: *site,
            steps_per_update,
            q_diag,
            x: Vec10::zeros(),
            p: Mat::from_diagonal(&p0),
            p0: Mat::from_diagonal(&p0),
            restart_due: cfg.restart_at_s > 0.0,
            v: Vector2::zeros(),
            nominal: UnitQuaternion::identity(),
            earth_step: exp_rotation_vector(&(-earth_rate_n * site.dt)),
            earth_rate_n,
            psi: 0.0,
            psi_start: 0.0,
            reference_inv: reference_inv(0.0),
            cmd: earth_rate_n,
            in_flight: 0.0,
            k: 0,
            updates: 0,
            still: [Discrete::identity(), Discrete::identity()],
            carousel: None,
            ends: Arc::new(Mutex::new(CovarianceEnds {
                first: Mat::from_diagonal(&p0),
                ends: Vec::new(),
            })),
        };
        me.still = [
            me.discretise(0.0, cfg.update_s),
            me.discretise(PI, cfg.update_s),
        ];
        if w_c > 0.0 {
            me.carousel = Some(me.turning(0.0, w_c * cfg.update_s));
        }
        me.in_flight = me.turn_step(0.0);
        me.cmd = me.control();
        Ok(me)
    }

    /// The continuous `F` at azimuth `psi`.
    fn continuous(&self, psi: f64) -> Mat {
        let r = r_u(psi);
        let g = self.site.gravity;
        let mut f = Mat::zeros();
        // δφ̇ = −[Ω×]δφ − R ε
        f.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&(-self.earth_rate_n.cross_matrix()));
        f.fixed_view_mut::<3, 3>(0, 5).copy_from(&(-r));
        // δV̇ = (−g δφ_N, g δφ_E) + (R∇)_EN
        f[(3, 1)] = -g;
        f[(4, 0)] = g;
        f.fixed_view_mut::<2, 2>(3, 8)
            .copy_from(&r.fixed_view::<2, 2>(0, 0));
        f
    }

    /// Exact discretisation over `t` at azimuth `psi`: Φ = exp(F t), `Q_d` by Van Loan.
    fn discretise(&self, psi: f64, t: f64) -> Discrete {
        let f = self.continuous(psi);
        let mut vl = SMatrix::<f64, 20, 20>::zeros();
        vl.fixed_view_mut::<NX, NX>(0, 0).copy_from(&(-f));
        vl.fixed_view_mut::<NX, NX>(0, NX)
            .copy_from(&Mat::from_diagonal(&self.q_diag));
        vl.fixed_view_mut::<NX, NX>(NX, NX)
            .copy_from(&f.transpose());
        let ev = (vl * t).exp();
        let phi_t: Mat = ev.fixed_view::<NX, NX>(NX, NX).into();
        let upper: Mat = ev.fixed_view::<NX, NX>(0, NX).into();
        let q = phi_t.transpose() * upper;
        Discrete {
            phi: phi_t.transpose(),
            q: (q + q.transpose()) * 0.5,
        }
    }

    /// The model of an interval that turns from `psi0` by `dpsi`: `turn_substeps`
    /// pieces, each at its middle's azimuth.
    fn turning(&self, psi0: f64, dpsi: f64) -> Discrete {
        let n = self.cfg.turn_substeps;
        let h = self.cfg.update_s / f64::from(n);
        let mut out = Discrete::identity();
        for j in 0..n {
            let d = self.discretise(psi0 + dpsi * (f64::from(j) + 0.5) / f64::from(n), h);
            out.q = d.phi * out.q * d.phi.transpose() + d.q;
            out.phi = d.phi * out.phi;
        }
        out
    }

    /// `d`, a model from ψ_c = 0, for an interval from `psi0`. All R_U commute, so
    /// `R(ψ₀ + s) = R(s) R(ψ₀)`: in the biases `x̃ = S x`, `S = diag(I₅, R(ψ₀), R(ψ₀)₂)`,
    /// the interval is `d` (the bias noises are the same on x and y), and in `x` it is
    /// `Φ = Sᵀ Φ₀ S`, `Q = Sᵀ Q₀ S`.
    fn turned(d: &Discrete, psi0: f64) -> Discrete {
        let r = r_u(psi0);
        let mut s = Mat::identity();
        s.fixed_view_mut::<3, 3>(5, 5).copy_from(&r);
        s.fixed_view_mut::<2, 2>(8, 8)
            .copy_from(&r.fixed_view::<2, 2>(0, 0));
        let st = s.transpose();
        Discrete {
            phi: st * d.phi * s,
            q: st * d.q * s,
        }
    }

    /// The azimuth turned in a step starting at `t` \[rad\]: the turn rate times dt, the
    /// last step cut so that the turn ends exactly at π.
    fn turn_step(&self, t: f64) -> f64 {
        if self.cfg.carousel_rate_deg_per_s > 0.0 {
            self.cfg.carousel_rate_deg_per_s.to_radians() * self.site.dt
        } else if self.cfg.two_position && t >= self.cfg.turn_at_s - 1e-9 {
            (self.cfg.turn_rate_deg_per_s.to_radians() * self.site.dt).min(PI - self.psi)
        } else {
            0.0
        }
    }

    /// The estimated misalignment from the reference orientation, `Φ̂ = log(Ĉ R_Uᵀ)`
    /// \[rad\] (the filter's `δφ̂` is folded into `Ĉ` at every update).
    pub fn estimate(&self) -> Vector3<f64> {
        rotation_vector(&(self.nominal * self.reference_inv.1))
    }

    /// The filter's 1-σ of its estimate's error `δφ` (`√P_ii`), pitch, roll, heading
    /// \[rad\].
    pub fn estimation_sigma(&self) -> Vector3<f64> {
        Vector3::new(self.p[(0, 0)], self.p[(1, 1)], self.p[(2, 2)]).map(f64::sqrt)
    }

    /// The filter's gyro-bias estimate ε̂ in platform axes \[rad/s\].
    pub fn gyro_bias_estimate(&self) -> Vector3<f64> {
        self.x.fixed_rows::<3>(5).into()
    }

    /// Out of line (once an interval): inlined, its 10×10 temporaries made
    /// [`Algorithm::step`]'s stack frame 5.6 kB, probed at every step.
    #[inline(never)]
    fn end_of_interval(&mut self) {
        let (phi, gain, restart) = self.covariance_end();
        let (x, nominal, v) = (&mut self.x, &mut self.nominal, &mut self.v);
        state_end(x, nominal, v, &phi, gain.as_ref(), restart);
        self.schedule_end(restart);
    }

    /// The covariance's part of an interval's end, which reads no measurement (the same
    /// in every run of a job): P propagated over the interval just ended, the
    /// zero-velocity update's gain, P updated, and the restart's P if it is due. The
    /// interval's Φ, the gain (`None`: no update) and whether the filter restarts, for
    /// [`state_end`]; taken from the kept ends when one of the filter's clones has
    /// computed it (from the same inputs) already.
    fn covariance_end(&mut self) -> (Mat, Option<Gain>, bool) {
        let i = self.updates as usize;
        let input = EndInput(
            self.k,
            self.psi.to_bits(),
            self.psi_start.to_bits(),
            self.restart_due,
        );
        // A poisoned lock (a panic elsewhere) only means the ends are computed here.
        let kept = self.ends.lock().ok().and_then(|ends| {
            let e = ends.get(i, input, &self.p)?;
            Some((e.phi, e.gain, e.restart, e.p))
        });
        if let Some((phi, gain, restart, p)) = kept {
            self.p = p;
            return (phi, gain, restart);
        }
        let p_before = self.p;
        let (phi, gain, restart) = self.compute_covariance_end();
        let end = CovarianceEnd {
            input,
            phi,
            gain,
            restart,
            p: self.p,
        };
        if let Ok(mut ends) = self.ends.lock() {
            ends.keep(i, &p_before, end);
        }
        (phi, gain, restart)
    }

    /// [`Self::covariance_end`] computed.
    fn compute_covariance_end(&mut self) -> (Mat, Option<Gain>, bool) {
        // The interval just ended, with the u that was applied.
        let d = if (self.psi - self.psi_start).abs() < 1e-12 {
            self.still[usize::from(self.psi > 0.5 * PI)].clone()
        } else if let Some(c) = &self.carousel {
            Self::turned(c, self.psi_start)
        } else {
            self.turning(self.psi_start, self.psi - self.psi_start)
        };
        self.p = d.phi * self.p * d.phi.transpose() + d.q;
        // Zero-velocity update: z = V, H picks δV.
        let s_v = self.cfg.velocity_sigma_m_per_s.powi(2);
        let p_vv = self.p.fixed_view::<2, 2>(3, 3) + Matrix2x2::identity() * s_v;
        let gain = p_vv.try_inverse().map(|s_inv| {
            let pht: Gain = self.p.fixed_view::<NX, 2>(0, 3).into();
            let gain = pht * s_inv;
            // Joseph form keeps P symmetric and positive.
            let mut ikh = Mat::identity();
            let mut cols = ikh.fixed_view_mut::<NX, 2>(0, 3);
            cols -= gain;
            let kr = gain * s_v;
            self.p = ikh * self.p * ikh.transpose() + kr * gain.transpose();
            gain
        });
        let restart =
            self.restart_due && self.k as f64 * self.site.dt >= self.cfg.restart_at_s - 1e-9;
        if restart {
            // The prior then: the biases' random walks have run since the start.
            let t = self.k as f64 * self.site.dt;
            self.p = self.p0;
            for i in 5..NX {
                self.p[(i, i)] += self.q_diag[i] * t;
            }
        }
        (d.phi, gain, restart)
    }

    /// The schedule's part of an interval's end (after [`state_end`]).
    fn schedule_end(&mut self, restart: bool) {
        self.updates += 1;
        self.psi_start = self.psi;
        if restart {
            self.restart_due = false;
        }
    }

    /// The torquing rate \[rad/s, platform axes\] for the next step, which turns by
    /// `in_flight`.
    fn control(&self) -> Vector3<f64> {
        let w_n = self.earth_rate_n - self.estimate() / self.cfg.correction_time_s;
        let mut rate = self.nominal.inverse_transform_vector(&w_n) + self.gyro_bias_estimate();
        rate.z += self.in_flight / self.site.dt;
        rate
    }
}

type Matrix2x2 = nalgebra::Matrix2<f64>;
/// The zero-velocity update's gain.
type Gain = SMatrix<f64, NX, 2>;

/// The state's part of an interval's end, after [`Kalman::covariance_end`] gave `phi`,
/// `gain` and `restart`: the state `x` propagated and updated on the velocity `v`, the
/// estimated errors folded into the `nominal` and `v` and reset, all of `x` reset on a
/// restart.
fn state_end(
    x: &mut Vec10,
    nominal: &mut UnitQuaternion<f64>,
    v: &mut Vector2<f64>,
    phi: &Mat,
    gain: Option<&Gain>,
    restart: bool,
) {
    *x = phi * *x;
    if let Some(gain) = gain {
        let innov = *v - x.fixed_rows::<2>(3);
        *x += gain * innov;
    }
    let dphi: Vector3<f64> = x.fixed_rows::<3>(0).into();
    *nominal = exp_rotation_vector(&dphi) * *nominal;
    *v -= Vector2::new(x[3], x[4]);
    for i in 0..5 {
        x[i] = 0.0;
    }
    if restart {
        *x = Vec10::zeros();
    }
}

impl Algorithm for Kalman {
    fn stages(&self) -> &'static [&'static str] {
        STAGES
    }

    fn start(&mut self) -> Command {
        Command::Stabilized { rate: self.cmd }
    }

    fn step(&mut self, m: &Measurement) -> Command {
        let dt = self.site.dt;
        // The step just taken: the nominal follows the command, ψ_c the turn.
        self.psi += self.in_flight;
        if self.psi.to_bits() != self.reference_inv.0 {
            self.reference_inv = reference_inv(self.psi);
        }
        let before = self.nominal;
        self.nominal = self.earth_step * self.nominal * exp_rotation_vector(&(self.cmd * dt));
        // Specific force resolved by the nominal at the step's middle (the mean of the
        // two ends' resolutions: the accelerometer output is the step's mean).
        let f = (before.transform_vector(&m.accel) + self.nominal.transform_vector(&m.accel)) * 0.5;
        self.v += Vector2::new(f.x, f.y) * dt;
        self.k += 1;
        if self.k.is_multiple_of(self.steps_per_update) {
            self.end_of_interval();
        }
        self.in_flight = self.turn_step(m.t);
        self.cmd = self.control();
        Command::Stabilized { rate: self.cmd }
    }

    fn marker(&self) -> Marker {
        let stage = if self.cfg.carousel_rate_deg_per_s > 0.0 {
            u8::from(self.psi > 0.0)
        } else if self.psi >= PI {
            2
        } else if self.psi > 0.0 {
            1
        } else {
            0
        };
        Marker {
            stage,
            iteration: self.updates,
        }
    }

    /// ψ_c once the step commanded last is taken: the runner measures the platform after
    /// the plant's step, before this algorithm sees its measurement.
    fn reference_azimuth(&self) -> f64 {
        self.psi + self.in_flight
    }

    fn never_turns_reference(&self) -> bool {
        !self.cfg.two_position && self.cfg.carousel_rate_deg_per_s == 0.0
    }

    /// The predicted RMS of the platform's misalignment, `√(P_ii + Φ̂_i²)`: the filter's
    /// uncertainty ([`Kalman::estimation_sigma`]) and the correction the closed loop has
    /// not made yet (it takes `correction_time_s`).
    fn reported_sigma(&self) -> Option<Vector3<f64>> {
        let (sigma, fix) = (self.estimation_sigma(), self.estimate());
        Some(sigma.zip_map(&fix, f64::hypot))
    }

    fn kalman(&mut self) -> Option<&mut Kalman> {
        Some(self)
    }
}

/// Four filters of one job group (same config, site and schedule) stepped in columns,
/// each lane bit for bit its [`Kalman`] alone: the per-step work (the nominal, the
/// velocity, the command) by axis, four lanes at a time; at each interval's end the
/// covariance once for the four (it reads no measurement, so it is the same in every
/// lane) and each lane's state on its own.
#[derive(Debug, Clone)]
pub struct KalmanLanes {
    /// What the lanes share: config, schedule, covariance (its own state, nominal,
    /// velocity and command are not used).
    one: Kalman,
    /// Each lane's state.
    x: [Vec10; LANES],
    nominal: Q4,
    v: [F4; 2],
    cmd: [F4; 3],
    /// `ε̂` by axis.
    bias: [F4; 3],
}

impl KalmanLanes {
    /// The four filters in columns; `None` unless they share config, site, schedule and
    /// covariance (four runs of one job group, none stepped yet or all stepped alike).
    pub fn new(lanes: [&Kalman; LANES]) -> Option<Self> {
        let a = lanes[0];
        // Config, site, noise model, prior, covariance and schedule; the rest is made of
        // these.
        let shared = |k: &Kalman| {
            let values = [k.psi, k.psi_start, k.in_flight].into_iter();
            let values = values.chain(
                k.q_diag
                    .iter()
                    .chain(k.p0.iter())
                    .chain(k.p.iter())
                    .copied(),
            );
            let bits: Vec<u64> = values.map(f64::to_bits).collect();
            (bits, k.k, k.updates, k.restart_due)
        };
        let same = lanes
            .iter()
            .all(|b| b.cfg == a.cfg && b.site == a.site && shared(b) == shared(a));
        if !same {
            return None;
        }
        Some(Self {
            one: a.clone(),
            x: lanes.map(|k| k.x),
            nominal: Q4::gather(lanes.map(|k| &k.nominal)),
            v: [0, 1].map(|i| F4::from_fn(|l| lanes[l].v[i])),
            cmd: columns3(|l| lanes[l].cmd),
            bias: columns3(|l| lanes[l].gyro_bias_estimate()),
        })
    }

    /// Lane `l` as a [`Kalman`].
    pub fn lane(&self, l: usize) -> Kalman {
        Kalman {
            x: self.x[l],
            nominal: self.nominal.lane(l),
            v: Vector2::new(self.v[0].0[l], self.v[1].0[l]),
            cmd: lane3(&self.cmd, l),
            ..self.one.clone()
        }
    }

    /// ψ_c once the step commanded last is taken ([`Algorithm::reference_azimuth`]),
    /// the same in every lane.
    pub fn reference_azimuth(&self) -> f64 {
        self.one.reference_azimuth()
    }

    /// [`Algorithm::step`] of every `live` lane, its measurement at time `t` with the
    /// accelerometer outputs `accel` by axis; the next rates commanded, by axis (the other
    /// lanes' are computed too, and not to be read). `reference`: `(a, R_U(−a))` if the
    /// caller has formed it for some azimuth `a` (the runner, for its error metric at
    /// [`Self::reference_azimuth`], which is this step's ψ_c): the filter takes it rather
    /// than forming its own `sin_cos`.
    #[inline(always)]
    pub fn step(
        &mut self,
        t: f64,
        accel: &[F4; 3],
        live: [bool; LANES],
        reference: Option<(f64, UnitQuaternion<f64>)>,
    ) -> [F4; 3] {
        let skip = !M4::of(live);
        let s = &mut self.one;
        let dt = F4::splat(s.site.dt);
        s.psi += s.in_flight;
        let psi = s.psi.to_bits();
        if psi != s.reference_inv.0 {
            s.reference_inv = match reference {
                Some((a, r)) if a.to_bits() == psi => (psi, r),
                _ => reference_inv(s.psi),
            };
        }
        let before = self.nominal;
        let turn = exp_rotation_vector_lanes(&scale3(&self.cmd, dt), skip);
        self.nominal = Q4::splat(&s.earth_step) * before * turn;
        let (a, b) = (
            before.transform_vector(accel),
            self.nominal.transform_vector(accel),
        );
        let half = F4::splat(0.5);
        for i in 0..2 {
            self.v[i] = self.v[i] + (a[i] + b[i]) * half * dt;
        }
        s.k += 1;
        if s.k.is_multiple_of(s.steps_per_update) {
            self.end_of_interval(live);
        }
        let s = &mut self.one;
        s.in_flight = s.turn_step(t);
        self.cmd = self.control();
        self.cmd
    }

    /// [`Kalman::end_of_interval`] of every `live` lane: the covariance's part once, the
    /// state's lane by lane; out of line (once an interval), as that is.
    #[inline(never)]
    fn end_of_interval(&mut self, live: [bool; LANES]) {
        let (phi, gain, restart) = self.one.covariance_end();
        for l in (0..LANES).filter(|&l| live[l]) {
            let mut nominal = self.nominal.lane(l);
            let mut v = Vector2::new(self.v[0].0[l], self.v[1].0[l]);
            let x = &mut self.x[l];
            state_end(x, &mut nominal, &mut v, &phi, gain.as_ref(), restart);
            self.nominal.set_lane(l, &nominal);
            (self.v[0].0[l], self.v[1].0[l]) = (v.x, v.y);
            for (c, b) in self.bias.iter_mut().zip(&x.as_slice()[5..8]) {
                c.0[l] = *b;
            }
        }
        self.one.schedule_end(restart);
    }

    /// [`Kalman::control`] of every lane, by axis.
    #[inline(always)]
    fn control(&self) -> [F4; 3] {
        let s = &self.one;
        let estimate = rotation_vector_lanes(&(self.nominal * Q4::splat(&s.reference_inv.1)));
        let tau = F4::splat(s.cfg.correction_time_s);
        let e = s.earth_rate_n;
        let w_n = [
            F4::splat(e.x) - estimate[0] / tau,
            F4::splat(e.y) - estimate[1] / tau,
            F4::splat(e.z) - estimate[2] / tau,
        ];
        let r = self.nominal.inverse_transform_vector(&w_n);
        let turn = F4::splat(s.in_flight / s.site.dt);
        [
            r[0] + self.bias[0],
            r[1] + self.bias[1],
            r[2] + self.bias[2] + turn,
        ]
    }
}

#[cfg(test)]
mod tests {
    //! The kept interval ends ([`CovarianceEnds`]): what a clone takes from them is what it
    //! would have computed, and it takes an end only from the inputs it was computed from.
    use super::*;
    use gyroalign_platform::{Plant, PlantConfig};
    use rand::SeedableRng;
    use rand_xoshiro::Xoshiro256PlusPlus;

    /// A two-position filter (its turn at 20 s, 10 intervals of it in substeps; the
    /// restart at 30 s) on a noisy plant, and the plant.
    fn setup() -> (Kalman, PlantConfig) {
        let mut pc = PlantConfig::default();
        pc.gyro.noise.arw_deg_per_sqrt_h = 0.01;
        pc.accel.noise.vrw_m_per_s_per_sqrt_h = 0.01;
        let cfg = KalmanConfig {
            two_position: true,
            turn_at_s: 20.0,
            turn_rate_deg_per_s: 18.0,
            ..KalmanConfig::default()
        };
        let (site, sheet) = (Site::from_plant(&pc), Datasheet::of(&pc, 600.0));
        (Kalman::new(&site, &cfg, &sheet).unwrap(), pc)
    }

    /// `f` driving a plant of `pc` (noise seed `seed`) for `steps` steps; P, the estimate
    /// and the bias estimate after each interval end, as bits.
    fn drive(f: &mut Kalman, pc: &PlantConfig, seed: u64, steps: usize) -> Vec<Vec<u64>> {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        let mut plant = Plant::new(pc, &mut rng).unwrap();
        let mut cmd = f.start();
        let mut out = Vec::new();
        for _ in 0..steps {
            let m = plant.step(&cmd, &mut rng).unwrap();
            let updates = f.updates;
            cmd = f.step(&m);
            if f.updates != updates {
                let (e, b) = (f.estimate(), f.gyro_bias_estimate());
                let values = f.p.iter().chain(e.iter()).chain(b.iter());
                out.push(values.map(|v| v.to_bits()).collect());
            }
        }
        out
    }

    const STEPS: usize = 4500;

    /// The first interval end at which `a` and `b` differ (`None`: they are the same).
    fn first_difference(a: &[Vec<u64>], b: &[Vec<u64>]) -> Option<usize> {
        assert_eq!(a.len(), b.len());
        a.iter().zip(b).position(|(x, y)| x != y)
    }

    #[test]
    fn a_clone_takes_the_ends_it_would_have_computed() {
        let (proto, pc) = setup();
        // The first clone computes and keeps every end: 45 of them.
        let first = drive(&mut proto.clone(), &pc, 1, STEPS);
        assert_eq!(first.len(), 45);
        assert_eq!(proto.ends.lock().unwrap().ends.len(), 45);
        // Its debug form counts them: the filter's own fields take ~6.7 k characters, the
        // ends written out would add ~250 k.
        let shown = format!("{proto:?}");
        assert!(
            shown.contains("kept: 45") && shown.len() < 8000,
            "{}",
            shown.len()
        );
        // A second clone on other noise takes them: what a filter of its own computes.
        let taken = drive(&mut proto.clone(), &pc, 2, STEPS);
        let (own, _) = setup();
        assert_eq!(
            first_difference(&taken, &drive(&mut own.clone(), &pc, 2, STEPS)),
            None
        );
        assert_eq!(
            first_difference(&taken, &first),
            Some(0),
            "the estimate differs"
        );
        // And it did take them: a kept end altered shows in the clone that takes it.
        proto.ends.lock().unwrap().ends[10].p[(0, 0)] = 12345.0;
        let altered = drive(&mut proto.clone(), &pc, 2, 1100);
        assert_eq!(f64::from_bits(altered[10][0]), 12345.0);
    }

    #[test]
    fn an_end_is_taken_only_from_the_inputs_it_was_computed_from() {
        let (proto, pc) = setup();
        drive(&mut proto.clone(), &pc, 1, STEPS);
        // A clone whose P differs in its last bit computes its own ends, as a filter of its
        // own with that P does, and keeps none of them.
        let nudge = |f: &mut Kalman| f.p[(0, 0)] = f64::from_bits(f.p[(0, 0)].to_bits() + 1);
        let mut odd = proto.clone();
        nudge(&mut odd);
        let (mut own, _) = setup();
        nudge(&mut own);
        let got = drive(&mut odd, &pc, 2, STEPS);
        assert_eq!(
            first_difference(&got, &drive(&mut own, &pc, 2, STEPS)),
            None
        );
        let usual = drive(&mut proto.clone(), &pc, 2, STEPS);
        assert_eq!(first_difference(&got, &usual), Some(0), "P differs");
        assert_eq!(proto.ends.lock().unwrap().ends.len(), 45);
        // Nor is an end taken at another step count, or before the restart is due.
        let ends = proto.ends.lock().unwrap();
        let e = &ends.ends[3];
        let p = ends.p_before(3).unwrap();
        assert!(ends.get(3, e.input, p).is_some());
        let EndInput(k, psi, psi_start, due) = e.input;
        assert!(
            ends.get(3, EndInput(k + 1, psi, psi_start, due), p)
                .is_none()
        );
        assert!(ends.get(3, EndInput(k, psi, psi_start, !due), p).is_none());
        assert!(ends.get(4, e.input, p).is_none());
    }
}
