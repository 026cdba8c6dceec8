//! The paper's classical algorithm (eqs. 11–17): coarse leveling, fine leveling, then
//! gyrocompassing, in stabilized mode.
//!
//! The platform is torqued at the Earth rate of an aligned platform,
//! `Ω̂^p = Ω (0, cos L, sin L)`, plus the loop corrections `ω_c` (axes x_p = E, y_p = N):
//!
//! ```text
//! V̇_E = f_x − k1 V_E     ω_c,N = +k2 V_E / R     (roll channel, φ_N; paper eq. 11)
//! V̇_N = f_y − k1 V_N     ω_c,E = −k2 V_N / R     (pitch channel, φ_E; paper eq. 11)
//! ψ̂ = −(k2/R) V_N / (Ω cos L)   ω_c,U = −k_ψ ψ̂   (gyrocompassing; paper eqs. 16–17)
//! ```
//!
//! Each leveling channel is `s² + k1 s + k2 g/R` (no Schuler term: the base does not
//! move, SPEC §4); gyrocompassing makes the pitch channel the third-order loop
//! `s³ + k1 s² + (k2 g/R) s + (k2 g/R) k_ψ`, stable for `k_ψ < k1` (Britting, 1971,
//! ch. 10; Titterton & Weston §10.2.2), with the floors `φ_U = −ε_E/(Ω cos L)`,
//! `φ_E = −∇_N/g`. Stages: **coarse leveling** until the low-passed tilt `|f̄_h|/g`
//! (`tilt_filter_s`) is below `coarse_exit_tilt_arcmin`; **fine leveling** until the
//! low-passed `|ψ̄|` (`heading_filter_s`) is below `gyrocompass_start_heading_deg`, or
//! `gyrocompass_latest_s` after the fine stage began; then **gyrocompassing** (`k_ψ` on).
//! The defaults put roll and heading on the paper's Table 2 (163 s, 257 s; pitch faster).
//!
//! Derivation, stage-switching rule and calibration: `docs/two_stage.md`.

use crate::error::{AlignError, Result};
use crate::{Algorithm, Command, EARTH_RADIUS, Marker, Measurement, Site};
use gyroalign_platform::LANES;
use gyroalign_platform::check::positive;
use gyroalign_platform::lanes::F4;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Gains of one leveling channel (paper eq. 11).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LevelingGains {
    /// Velocity damping `k1` \[1/s\].
    pub k1_per_s: f64,
    /// Torquing gain `k2` (dimensionless: `ω = k2 V/R`).
    pub k2: f64,
}

/// Gains of the third-order gyrocompass loop of the pitch channel.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GyrocompassGains {
    /// Velocity damping `k1` \[1/s\].
    pub k1_per_s: f64,
    /// Torquing gain `k2`.
    pub k2: f64,
    /// Azimuth gain `k_ψ` \[1/s\]: `ω_c,U = −k_ψ ψ̂`; must be < `k1_per_s` (stability).
    pub k_heading_per_s: f64,
}

/// Parameters of the two-stage algorithm (module docs for their meaning and defaults).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TwoStageConfig {
    /// Coarse leveling, both channels.
    pub coarse: LevelingGains,
    /// Fine leveling of the roll channel after the coarse stage.
    pub fine: LevelingGains,
    /// Gyrocompass loop of the pitch channel after the coarse stage.
    pub gyrocompass: GyrocompassGains,
    /// Coarse stage ends when the filtered tilt falls below this \[arcmin\].
    pub coarse_exit_tilt_arcmin: f64,
    /// Gyrocompassing starts when the heading read from the leveling signal is below
    /// this \[deg\].
    pub gyrocompass_start_heading_deg: f64,
    /// Gyrocompassing starts at the latest this long after the fine stage began \[s\].
    pub gyrocompass_latest_s: f64,
    /// Time constant of the tilt low-pass used for switching \[s\].
    pub tilt_filter_s: f64,
    /// Time constant of the heading-estimate low-pass used for switching \[s\].
    pub heading_filter_s: f64,
}

impl Default for TwoStageConfig {
    fn default() -> Self {
        Self {
            coarse: LevelingGains {
                k1_per_s: 0.15,
                k2: 4500.0,
            },
            fine: LevelingGains {
                k1_per_s: 0.04,
                k2: 280.0,
            },
            gyrocompass: GyrocompassGains {
                k1_per_s: 0.15,
                k2: 4500.0,
                k_heading_per_s: 0.02,
            },
            coarse_exit_tilt_arcmin: 6.0,
            gyrocompass_start_heading_deg: 3.0,
            gyrocompass_latest_s: 120.0,
            tilt_filter_s: 1.0,
            heading_filter_s: 10.0,
        }
    }
}

impl TwoStageConfig {
    /// Checks every field; errors name it as `two_stage.<field>`.
    pub fn validate(&self) -> Result<()> {
        for (name, g) in [("coarse", &self.coarse), ("fine", &self.fine)] {
            positive(format!("two_stage.{name}.k1_per_s"), g.k1_per_s)?;
            positive(format!("two_stage.{name}.k2"), g.k2)?;
        }
        let gc = &self.gyrocompass;
        positive("two_stage.gyrocompass.k1_per_s", gc.k1_per_s)?;
        positive("two_stage.gyrocompass.k2", gc.k2)?;
        positive("two_stage.gyrocompass.k_heading_per_s", gc.k_heading_per_s)?;
        if gc.k_heading_per_s >= gc.k1_per_s {
            return Err(AlignError::invalid(
                "two_stage.gyrocompass.k_heading_per_s",
                gc.k_heading_per_s,
                format!(
                    "must be < gyrocompass.k1_per_s = {} (Routh: the third-order loop is unstable otherwise)",
                    gc.k1_per_s
                ),
            ));
        }
        positive(
            "two_stage.coarse_exit_tilt_arcmin",
            self.coarse_exit_tilt_arcmin,
        )?;
        positive(
            "two_stage.gyrocompass_start_heading_deg",
            self.gyrocompass_start_heading_deg,
        )?;
        positive("two_stage.gyrocompass_latest_s", self.gyrocompass_latest_s)?;
        positive("two_stage.tilt_filter_s", self.tilt_filter_s)?;
        positive("two_stage.heading_filter_s", self.heading_filter_s)?;
        Ok(())
    }
}

/// The stage rule ([module doc](self)): coarse leveling ends when the low-passed tilt
/// `tilt` \[rad\] is below `coarse_exit_tilt_arcmin`, fine leveling when the low-passed
/// heading estimate `psi_low` \[rad\] is below `gyrocompass_start_heading_deg` or
/// `gyrocompass_latest_s` after it began (at time `t` \[s\], with the stages' start times).
#[inline(always)]
fn stage_ends(
    cfg: &TwoStageConfig,
    stage: u8,
    tilt: f64,
    psi_low: f64,
    t: f64,
    stage_start: &[Option<f64>; 3],
) -> bool {
    match stage {
        0 => tilt < cfg.coarse_exit_tilt_arcmin.to_radians() / 60.0,
        1 => {
            psi_low.abs() < cfg.gyrocompass_start_heading_deg.to_radians()
                || t - stage_start[1].unwrap_or(0.0) >= cfg.gyrocompass_latest_s
        }
        _ => false,
    }
}

/// Stage names of [`TwoStage`].
pub const STAGES: &[&str] = &["coarse leveling", "fine leveling", "gyrocompassing"];

/// The two-stage algorithm, running.
#[derive(Debug, Clone)]
pub struct TwoStage {
    cfg: TwoStageConfig,
    dt: f64,
    g: f64,
    omega_n: f64,
    earth_rate: Vector3<f64>,
    /// Loop velocities `V_E`, `V_N` \[m/s\].
    v: [f64; 2],
    /// Current gains (k1, k2) of the roll (E) and pitch (N) channels.
    k_e: (f64, f64),
    k_n: (f64, f64),
    k_heading: f64,
    /// Low-passed horizontal specific force \[m/s²\] (`None` before the first sample) and
    /// its filter weight per step.
    f_low: Option<[f64; 2]>,
    tilt_alpha: f64,
    /// Low-passed heading estimate \[rad\] and its filter weight per step.
    psi_low: f64,
    psi_alpha: f64,
    stage: u8,
    t: f64,
    stage_start: [Option<f64>; 3],
}

impl TwoStage {
    /// The algorithm at `site` with `cfg`. Errors: an invalid `cfg`, or a site too close to
    /// a pole for gyrocompassing.
    pub fn new(site: &Site, cfg: &TwoStageConfig) -> Result<Self> {
        cfg.validate()?;
        site.require_gyrocompass("two_stage")?;
        let c = &cfg.coarse;
        Ok(Self {
            cfg: *cfg,
            dt: site.dt,
            g: site.gravity,
            omega_n: site.omega_north(),
            earth_rate: site.earth_rate_n(),
            v: [0.0; 2],
            k_e: (c.k1_per_s, c.k2),
            k_n: (c.k1_per_s, c.k2),
            k_heading: 0.0,
            f_low: None,
            tilt_alpha: 1.0 - (-site.dt / cfg.tilt_filter_s).exp(),
            psi_low: 0.0,
            psi_alpha: 1.0 - (-site.dt / cfg.heading_filter_s).exp(),
            stage: 0,
            t: 0.0,
            stage_start: [Some(0.0), None, None],
        })
    }

    /// When each stage began \[s\] (`None`: not reached).
    pub fn stage_starts(&self) -> [Option<f64>; 3] {
        self.stage_start
    }

    fn enter(&mut self, stage: u8) {
        self.stage = stage;
        self.stage_start[usize::from(stage)] = Some(self.t);
    }

    /// The heading error read from the pitch channel, `ψ̂ = −(k2/R) V_N / (Ω cos L)` \[rad\].
    pub fn heading_estimate(&self) -> f64 {
        -self.k_n.1 * self.v[1] / (EARTH_RADIUS * self.omega_n)
    }

    /// Whether the stage ends at this step, with the low-passed tilt `tilt` \[rad\].
    #[inline(always)]
    fn may_switch(&self, tilt: f64) -> bool {
        stage_ends(
            &self.cfg,
            self.stage,
            tilt,
            self.psi_low,
            self.t,
            &self.stage_start,
        )
    }

    /// The next stage: fine leveling (the velocities rescaled to the new gains, so that
    /// the commanded rates are continuous) or gyrocompassing.
    #[cold]
    fn switch(&mut self) {
        if self.stage == 0 {
            let (f, gc) = (&self.cfg.fine, &self.cfg.gyrocompass);
            self.v[0] *= self.k_e.1 / f.k2;
            self.v[1] *= self.k_n.1 / gc.k2;
            self.k_e = (f.k1_per_s, f.k2);
            self.k_n = (gc.k1_per_s, gc.k2);
            self.psi_low = self.heading_estimate();
            self.enter(1);
        } else {
            self.k_heading = self.cfg.gyrocompass.k_heading_per_s;
            self.enter(2);
        }
    }

    fn command(&self) -> Command {
        let r = EARTH_RADIUS;
        let w_n = self.k_e.1 * self.v[0] / r;
        let w_e = -self.k_n.1 * self.v[1] / r;
        let w_u = -self.k_heading * self.heading_estimate();
        Command::Stabilized {
            rate: self.earth_rate + Vector3::new(w_e, w_n, w_u),
        }
    }
}

impl Algorithm for TwoStage {
    fn stages(&self) -> &'static [&'static str] {
        STAGES
    }

    fn start(&mut self) -> Command {
        self.command()
    }

    fn step(&mut self, m: &Measurement) -> Command {
        self.t = m.t;
        let (fx, fy) = (m.accel.x, m.accel.y);
        let a = self.tilt_alpha;
        let f = self
            .f_low
            .map_or([fx, fy], |[x, y]| [x + a * (fx - x), y + a * (fy - y)]);
        self.f_low = Some(f);
        // No overflow is possible at specific forces of a few g: a plain root, not hypot.
        let tilt = (f[0] * f[0] + f[1] * f[1]).sqrt() / self.g;
        // Euler step of V̇ = f − k1 V (the accelerometer output is the mean over the step).
        self.v[0] += (fx - self.k_e.0 * self.v[0]) * self.dt;
        self.v[1] += (fy - self.k_n.0 * self.v[1]) * self.dt;
        if self.stage == 1 {
            self.psi_low += self.psi_alpha * (self.heading_estimate() - self.psi_low);
        }
        if self.may_switch(tilt) {
            self.switch();
        }
        self.command()
    }

    fn two_stage(&mut self) -> Option<&mut TwoStage> {
        Some(self)
    }

    fn never_turns_reference(&self) -> bool {
        true
    }

    fn marker(&self) -> Marker {
        Marker {
            stage: self.stage,
            iteration: 0,
        }
    }
}

/// Four [`TwoStage`] runs of one config in columns, for runs in lockstep: [`Self::step`] is
/// each lane's [`Algorithm::step`], bit for bit (the loops' arithmetic in four lanes, in
/// the scalar order; a stage switch, rare, is the scalar code on that lane).
#[derive(Debug, Clone)]
pub struct TwoStageLanes {
    /// Lane 0's algorithm: the config and constants all lanes share, and a lane's scalar
    /// form while it switches stage.
    one: TwoStage,
    v: [F4; 2],
    k_e: [F4; 2],
    k_n: [F4; 2],
    k_heading: F4,
    /// The low-passed specific force, once `f_started` (`TwoStage::f_low`; not an
    /// `Option`, which kept the columns' store and reload in the hot path).
    f_low: [F4; 2],
    f_started: bool,
    psi_low: F4,
    stage: [u8; LANES],
    stage_start: [[Option<f64>; 3]; LANES],
    t: f64,
}

impl TwoStageLanes {
    /// The four algorithms in columns; `None` unless they share config, site and time
    /// (four runs of one job group, none stepped yet or all stepped alike).
    pub fn new(lanes: [&TwoStage; LANES]) -> Option<Self> {
        let a = lanes[0];
        let same = lanes.iter().all(|b| {
            b.cfg == a.cfg
                && [b.dt, b.g, b.omega_n, b.tilt_alpha, b.psi_alpha, b.t].map(f64::to_bits)
                    == [a.dt, a.g, a.omega_n, a.tilt_alpha, a.psi_alpha, a.t].map(f64::to_bits)
                && b.earth_rate.map(f64::to_bits) == a.earth_rate.map(f64::to_bits)
                && b.f_low.is_some() == a.f_low.is_some()
        });
        if !same {
            return None;
        }
        let of = |f: &dyn Fn(&TwoStage) -> f64| F4::from_fn(|l| f(lanes[l]));
        Some(Self {
            one: a.clone(),
            v: [of(&|s| s.v[0]), of(&|s| s.v[1])],
            k_e: [of(&|s| s.k_e.0), of(&|s| s.k_e.1)],
            k_n: [of(&|s| s.k_n.0), of(&|s| s.k_n.1)],
            k_heading: of(&|s| s.k_heading),
            f_low: [0, 1].map(|i| of(&|s| s.f_low.map_or(0.0, |f| f[i]))),
            f_started: a.f_low.is_some(),
            psi_low: of(&|s| s.psi_low),
            stage: lanes.map(|s| s.stage),
            stage_start: lanes.map(|s| s.stage_start),
            t: a.t,
        })
    }

    /// Lane `l` as a [`TwoStage`].
    pub fn lane(&self, l: usize) -> TwoStage {
        TwoStage {
            v: [self.v[0].0[l], self.v[1].0[l]],
            k_e: (self.k_e[0].0[l], self.k_e[1].0[l]),
            k_n: (self.k_n[0].0[l], self.k_n[1].0[l]),
            k_heading: self.k_heading.0[l],
            f_low: self
                .f_started
                .then(|| [self.f_low[0].0[l], self.f_low[1].0[l]]),
            psi_low: self.psi_low.0[l],
            stage: self.stage[l],
            stage_start: self.stage_start[l],
            t: self.t,
            ..self.one.clone()
        }
    }

    /// Writes `s` into lane `l`.
    fn set_lane(&mut self, l: usize, s: &TwoStage) {
        self.v[0].0[l] = s.v[0];
        self.v[1].0[l] = s.v[1];
        (self.k_e[0].0[l], self.k_e[1].0[l]) = s.k_e;
        (self.k_n[0].0[l], self.k_n[1].0[l]) = s.k_n;
        self.k_heading.0[l] = s.k_heading;
        self.psi_low.0[l] = s.psi_low;
        self.stage[l] = s.stage;
        self.stage_start[l] = s.stage_start;
    }

    /// `ψ̂` of every lane ([`TwoStage::heading_estimate`]).
    #[inline(always)]
    fn heading_estimate(&self) -> F4 {
        (-self.k_n[1] * self.v[1]) / F4::splat(EARTH_RADIUS * self.one.omega_n)
    }

    /// The torquing rates of every lane [rad/s] by axis (`TwoStage::command`).
    #[inline(always)]
    pub fn command(&self) -> [F4; 3] {
        let r = F4::splat(EARTH_RADIUS);
        let w_n = self.k_e[1] * self.v[0] / r;
        let w_e = -self.k_n[1] * self.v[1] / r;
        let w_u = -self.k_heading * self.heading_estimate();
        let e = &self.one.earth_rate;
        [
            F4::splat(e.x) + w_e,
            F4::splat(e.y) + w_n,
            F4::splat(e.z) + w_u,
        ]
    }

    /// [`Algorithm::step`] of every lane, its measurement at time `t` with the
    /// accelerometer outputs `accel` by axis; the next commands ([`Self::command`]).
    #[inline(always)]
    pub fn step(&mut self, t: f64, accel: &[F4; 3]) -> [F4; 3] {
        self.t = t;
        let (fx, fy) = (accel[0], accel[1]);
        let a = F4::splat(self.one.tilt_alpha);
        let f = if self.f_started {
            let [x, y] = self.f_low;
            [x + a * (fx - x), y + a * (fy - y)]
        } else {
            [fx, fy]
        };
        (self.f_low, self.f_started) = (f, true);
        let tilt = (f[0] * f[0] + f[1] * f[1]).sqrt() / F4::splat(self.one.g);
        let dt = F4::splat(self.one.dt);
        self.v[0] = self.v[0] + (fx - self.k_e[0] * self.v[0]) * dt;
        self.v[1] = self.v[1] + (fy - self.k_n[0] * self.v[1]) * dt;
        if self.stage.contains(&1) {
            let low = self.psi_low
                + F4::splat(self.one.psi_alpha) * (self.heading_estimate() - self.psi_low);
            for l in 0..LANES {
                if self.stage[l] == 1 {
                    self.psi_low.0[l] = low.0[l];
                }
            }
        }
        for l in 0..LANES {
            let (stage, psi) = (self.stage[l], self.psi_low.0[l]);
            if stage_ends(
                &self.one.cfg,
                stage,
                tilt.0[l],
                psi,
                t,
                &self.stage_start[l],
            ) {
                let mut one = self.lane(l);
                one.switch();
                self.set_lane(l, &one);
            }
        }
        self.command()
    }
}
