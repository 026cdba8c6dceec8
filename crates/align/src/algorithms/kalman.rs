//! The industry's fine alignment (not in the paper): a zero-velocity Kalman filter with
//! closed-loop torquing, in stabilized mode, with an optional two-position schedule.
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
//! Model, propagation and closed loop in full: `docs/kalman.md`.
use crate::error::{AlignError, Result};
use crate::{Algorithm, Command, Marker, Measurement, Site};
use gyroalign_platform::check::positive;
use gyroalign_platform::frames::{exp_rotation_vector, rotation_vector};
use gyroalign_platform::units;
use nalgebra::{Matrix3, SMatrix, SVector, UnitQuaternion, Vector2, Vector3};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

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
    /// Propagation pieces per interval during the turn.
    pub turn_substeps: u32,
    /// The sensors, as the filter is told them.
    pub sensors: KalmanSensors,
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
            sensors: KalmanSensors::default(),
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
        if self.turn_substeps == 0 {
            return Err(AlignError::invalid(
                "kalman.turn_substeps",
                0,
                "must be >= 1",
            ));
        }
        let s = &self.sensors;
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

/// Stage names of [`Kalman`].
pub const STAGES: &[&str] = &["first position", "turning", "second position"];

/// The discrete model of one interval for a fixed `R`.
#[derive(Debug, Clone)]
struct Discrete {
    phi: Mat,
    q: Mat,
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
    /// Computed velocity V (E, N) \[m/s\].
    v: Vector2<f64>,
    /// Nominal platform attitude Ĉ_p^n.
    nominal: UnitQuaternion<f64>,
    /// exp(−[Ω^n×]dt).
    earth_step: UnitQuaternion<f64>,
    /// Commanded azimuth ψ_c \[rad\] and its value at the start of the interval.
    psi: f64,
    psi_start: f64,
    /// The rate commanded for the next step \[rad/s, platform axes\].
    cmd: Vector3<f64>,
    k: usize,
    updates: u32,
    /// Cached interval model at ψ_c = 0 and π.
    still: [Discrete; 2],
}

fn r_u(psi: f64) -> Matrix3<f64> {
    let (s, c) = psi.sin_cos();
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

impl Kalman {
    /// The filter at `site` with `cfg`. Errors: invalid `cfg`; a site too close to a pole.
    pub fn new(site: &Site, cfg: &KalmanConfig) -> Result<Self> {
        cfg.validate(site.dt)?;
        site.require_gyrocompass("kalman")?;
        let s = &cfg.sensors;
        let deg = PI / 180.0;
        let arw = s.arw_deg_per_sqrt_h * units::DEG_PER_SQRT_H;
        let vrw = s.vrw_m_per_s_per_sqrt_h * units::M_PER_S_PER_SQRT_H;
        let gyro_rw = s.gyro_bias_rw_deg_per_h_per_sqrt_h * units::DEG_PER_H_PER_SQRT_H;
        let accel_rw = s.accel_bias_rw_ug_per_sqrt_h * units::UG_PER_SQRT_H;
        let mut q_diag = Vec10::zeros();
        for i in 0..3 {
            q_diag[i] = arw * arw;
            q_diag[5 + i] = gyro_rw * gyro_rw;
        }
        for i in 0..2 {
            q_diag[3 + i] = vrw * vrw;
            q_diag[8 + i] = accel_rw * accel_rw;
        }
        let mut p0 = Vec10::zeros();
        let tilt = cfg.initial_tilt_sigma_deg * deg;
        let (gb, ab) = (
            s.gyro_bias_sigma_deg_per_h * units::DEG_PER_H,
            s.accel_bias_sigma_ug * units::UG,
        );
        p0[0] = tilt * tilt;
        p0[1] = tilt * tilt;
        p0[2] = (cfg.initial_heading_sigma_deg * deg).powi(2);
        p0[3] = cfg.velocity_sigma_m_per_s.powi(2);
        p0[4] = p0[3];
        for i in 0..3 {
            p0[5 + i] = gb * gb;
        }
        p0[8] = ab * ab;
        p0[9] = ab * ab;
        let steps_per_update = (cfg.update_s / site.dt).round() as usize;
        let mut me = Self {
            cfg: *cfg,
            site: *site,
            steps_per_update,
            q_diag,
            x: Vec10::zeros(),
            p: Mat::from_diagonal(&p0),
            v: Vector2::zeros(),
            nominal: UnitQuaternion::identity(),
            earth_step: exp_rotation_vector(&(-site.earth_rate_n() * site.dt)),
            psi: 0.0,
            psi_start: 0.0,
            cmd: site.earth_rate_n(),
            k: 0,
            updates: 0,
            still: [
                Discrete {
                    phi: Mat::identity(),
                    q: Mat::zeros(),
                },
                Discrete {
                    phi: Mat::identity(),
                    q: Mat::zeros(),
                },
            ],
        };
        me.still = [
            me.discretise(0.0, cfg.update_s),
            me.discretise(PI, cfg.update_s),
        ];
        me.cmd = me.control(0.0);
        Ok(me)
    }

    /// The continuous `F` at azimuth `psi`.
    fn continuous(&self, psi: f64) -> Mat {
        let r = r_u(psi);
        let g = self.site.gravity;
        let mut f = Mat::zeros();
        // δφ̇ = −[Ω×]δφ − R ε
        f.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&(-self.site.earth_rate_n().cross_matrix()));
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

    fn propagate(&mut self, d: &Discrete) {
        self.x = d.phi * self.x;
        self.p = d.phi * self.p * d.phi.transpose() + d.q;
    }

    /// The azimuth turned in a step starting at `t` \[rad\]: the turn rate times dt, the
    /// last step cut so that the turn ends exactly at π.
    fn turn_step(&self, t: f64) -> f64 {
        if self.cfg.two_position && t >= self.cfg.turn_at_s - 1e-9 {
            (self.cfg.turn_rate_deg_per_s.to_radians() * self.site.dt).min(PI - self.psi)
        } else {
            0.0
        }
    }

    /// The estimated misalignment from the reference orientation, `Φ̂ = log(Ĉ R_Uᵀ)`
    /// \[rad\] (the filter's `δφ̂` is folded into `Ĉ` at every update).
    pub fn estimate(&self) -> Vector3<f64> {
        let reference = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), self.psi);
        rotation_vector(&(self.nominal * reference.inverse()))
    }

    /// The filter's gyro-bias estimate ε̂ in platform axes \[rad/s\].
    pub fn gyro_bias_estimate(&self) -> Vector3<f64> {
        self.x.fixed_rows::<3>(5).into()
    }

    fn end_of_interval(&mut self) {
        // Propagate over the interval just ended with the u that was applied.
        if (self.psi - self.psi_start).abs() < 1e-12 {
            let d = self.still[usize::from(self.psi > 0.5 * PI)].clone();
            self.propagate(&d);
        } else {
            let n = self.cfg.turn_substeps;
            let h = self.cfg.update_s / f64::from(n);
            for j in 0..n {
                let psi = self.psi_start
                    + (self.psi - self.psi_start) * (f64::from(j) + 0.5) / f64::from(n);
                let d = self.discretise(psi, h);
                self.propagate(&d);
            }
        }
        // Zero-velocity update: z = V, H picks δV.
        let s_v = self.cfg.velocity_sigma_m_per_s.powi(2);
        let p_vv = self.p.fixed_view::<2, 2>(3, 3) + Matrix2x2::identity() * s_v;
        if let Some(s_inv) = p_vv.try_inverse() {
            let pht: SMatrix<f64, NX, 2> = self.p.fixed_view::<NX, 2>(0, 3).into();
            let gain = pht * s_inv;
            let innov = self.v - self.x.fixed_rows::<2>(3);
            self.x += gain * innov;
            // Joseph form keeps P symmetric and positive.
            let mut ikh = Mat::identity();
            let mut cols = ikh.fixed_view_mut::<NX, 2>(0, 3);
            cols -= gain;
            let kr = gain * s_v;
            self.p = ikh * self.p * ikh.transpose() + kr * gain.transpose();
        }
        // Fold the estimated errors into the nominal and V, and reset them.
        let dphi: Vector3<f64> = self.x.fixed_rows::<3>(0).into();
        self.nominal = exp_rotation_vector(&dphi) * self.nominal;
        self.v -= Vector2::new(self.x[3], self.x[4]);
        for i in 0..5 {
            self.x[i] = 0.0;
        }
        self.updates += 1;
        self.psi_start = self.psi;
    }

    /// The torquing rate \[rad/s, platform axes\] for a step starting at `t`.
    fn control(&self, t: f64) -> Vector3<f64> {
        let w_n = self.site.earth_rate_n() - self.estimate() / self.cfg.correction_time_s;
        let mut rate = self.nominal.inverse_transform_vector(&w_n) + self.gyro_bias_estimate();
        rate.z += self.turn_step(t) / self.site.dt;
        rate
    }
}

type Matrix2x2 = nalgebra::Matrix2<f64>;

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
        let t0 = m.t - dt;
        self.psi += self.turn_step(t0);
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
        self.cmd = self.control(m.t);
        Command::Stabilized { rate: self.cmd }
    }

    fn marker(&self) -> Marker {
        let stage = if self.psi >= PI {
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

    fn reference_azimuth(&self) -> f64 {
        self.psi
    }

    fn reported_sigma(&self) -> Option<Vector3<f64>> {
        Some(Vector3::new(
            self.p[(0, 0)].sqrt(),
            self.p[(1, 1)].sqrt(),
            self.p[(2, 2)].sqrt(),
        ))
    }
}
