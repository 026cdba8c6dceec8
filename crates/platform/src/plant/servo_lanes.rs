//! Four plants of one config in servo (caged) mode stepped in lockstep ([`ServoLanes`]),
//! their state held in columns ([`crate::lanes::F4`]) while they stay caged.
//!
//! The servo step of [`Plant::step_with`] on a static base with unquantised diagonal
//! triads is one kernel over the four runs, compiled for AVX2 and for the SSE2 baseline
//! and chosen at run time (`multiversion`): the servo's linear step, the gimbal increment
//! (three exponentials and their products), the Earth-rate increment, the log map of the
//! inertial increment, the half-angle update, the attitude, the wraps, the lock test, the
//! specific force and both triads' outputs. Each lane computes the scalar step's
//! expressions in the scalar step's order, as `PlantLanes` does, so every lane is bit for
//! bit [`Plant::step_with`]. What the scalar step caches is the same function of the same
//! bits, so the kernel computes it again, except where every lane can reuse it: a step
//! of every lane at rest from the attitude it last ended at (the scalar `RestStep`), and
//! an idle step whose servos sit at a fixed point under the same command. A servo axis at
//! a limit, a rotation too large for the series, a half-angle anchor and a lane near
//! gimbal lock take the scalar code of that lane. Design and measurements:
//! `docs/lockstep.md`.

use super::{Command, DrawLanes, Draws, Measurement, Mode, Plant, command_error};
use crate::error::PlatformError;
use crate::frames::{
    HALF_ANGLES_ANCHOR_EVERY, HALF_ANGLES_MAX_STEP, HalfAngles, exp_rotation_vector_lanes,
    rotation_vector_lanes,
};
use crate::gimbal::{Readout, TrueAngles, check_lock};
use crate::lanes::{F4, M4, Q4, columns3, lane3, scale3};
use crate::plant::LANES;
use crate::servo::Servo;
use multiversion::multiversion;
use nalgebra::{Matrix3, Vector3};
use std::f64::consts::{FRAC_PI_2, PI, TAU};

/// What the kernel reads of each lane and that never changes while caged.
#[derive(Debug, Clone)]
struct Consts {
    dt: F4,
    gravity: F4,
    /// Ω^n [rad/s].
    earth_rate: [F4; 3],
    /// `C_b^n`.
    base: Q4,
    /// π/2 − the lock margin \[rad\].
    lock: F4,
    /// Lane 0's servo, for its linear and clamped steps (functions of the config only,
    /// the same in every lane).
    servo: Servo,
    gyro_k: [F4; 3],
    gyro_bias: [F4; 3],
    accel_k: [F4; 3],
    accel_bias: [F4; 3],
}

/// The axes `J` of the servo angles ([`crate::frames::rate_axes_xyz`]): column 0
/// `(c₁c₂, −c₁s₂, s₁)`, column 1 `(s₂, c₂, 0)`, column 2 `e_z`.
#[derive(Debug, Clone, Copy)]
struct Axes {
    c1c2: F4,
    neg_c1s2: F4,
    s1: F4,
    s2: F4,
    c2: F4,
}

/// The state a servo step changes, by lane.
#[derive(Debug, Clone, Copy)]
struct State {
    attitude: Q4,
    force: [F4; 3],
    /// The last step's mean inertial rate [rad/s].
    rate: [F4; 3],
    angle: [F4; 3],
    servo_rate: [F4; 3],
    /// Half-angle sines and cosines of the servo angles ([`HalfAngles`]).
    sin: [F4; 3],
    cos: [F4; 3],
    since_anchor: [u64; LANES],
    servo_attitude: Q4,
    axes: Axes,
    /// Wrapped servo angles \[rad\].
    gimbal: [F4; 3],
    /// [`Plant`]'s `still`, by lane.
    still: M4,
    /// The lanes whose servo's last step, under `fixed_under`, left its angles and rates
    /// as they were (`Servo::is_fixed_under`): the same command maps them to themselves.
    fixed: M4,
    fixed_under: [F4; 3],
}

/// One lockstep servo step's outputs, by lane.
#[derive(Debug, Clone, Copy)]
pub struct ServoStep {
    /// Time at the end of the step \[s\] (the same in every lane).
    pub t: f64,
    /// Gyro outputs [rad/s] by axis.
    pub gyro: [F4; 3],
    /// Accelerometer outputs [m/s²] by axis.
    pub accel: [F4; 3],
    /// Whether each lane's step succeeded; [`ServoLanes::failure`] says why one did not.
    pub ok: [bool; LANES],
    /// Whether each lane's servo kept its angles bit for bit over the step.
    pub kept: [bool; LANES],
}

/// Four caged plants (four runs of one config) stepped together under servo commands:
/// each lane bit for bit [`Plant::step_with`] of its plant.
#[derive(Debug, Clone)]
pub struct ServoLanes {
    plants: [Plant; LANES],
    c: Consts,
    s: State,
    steps: u64,
    failures: [Option<PlatformError>; LANES],
    /// Failed lanes (still stepped; their values mean nothing).
    dead: M4,
    /// Every lane's angle sensors ideal: a reading is the true angle.
    ideal_angles: bool,
}

impl ServoLanes {
    /// Whether the kernel covers plants of this config: unquantised triads with a diagonal
    /// `K` and a static base (what the mode and the step count do not change).
    pub fn covers(plant: &Plant) -> bool {
        plant.sway.is_static()
            && plant.gyro.elementwise().is_some()
            && plant.accel.elementwise().is_some()
    }

    /// The four plants as lanes `0..4`, if the kernel covers them: [`Self::covers`], all
    /// caged (servo mode), stepped as often, one time step and one servo. `None`
    /// otherwise (step such plants one by one).
    pub fn new(plants: [Plant; LANES]) -> Option<Self> {
        let p0 = &plants[0];
        let covered = plants.iter().all(|p| {
            Self::covers(p)
                && p.mode == Mode::Servo
                && p.steps == p0.steps
                && p.dt == p0.dt
                && p.servo.linear() == p0.servo.linear()
        });
        if !covered {
            return None;
        }
        let triads = plants.each_ref().map(|p| {
            let (gk, _, gb) = p.gyro.elementwise().expect("covered");
            let (ak, _, ab) = p.accel.elementwise().expect("covered");
            (gk, gb, ak, ab)
        });
        let by = |f: &dyn Fn(usize) -> [f64; 3]| -> [F4; 3] {
            std::array::from_fn(|i| F4::from_fn(|l| f(l)[i]))
        };
        let c = Consts {
            dt: F4::from_fn(|l| plants[l].dt),
            gravity: F4::from_fn(|l| plants[l].gravity),
            earth_rate: columns3(|l| plants[l].earth_rate),
            base: Q4::gather(plants.each_ref().map(|p| &p.base)),
            lock: F4::from_fn(|l| FRAC_PI_2 - plants[l].lock_margin),
            servo: p0.servo.clone(),
            gyro_k: by(&|l| triads[l].0),
            gyro_bias: by(&|l| triads[l].1),
            accel_k: by(&|l| triads[l].2),
            accel_bias: by(&|l| triads[l].3),
        };
        let half = |i: usize, sine: bool| {
            F4::from_fn(|l| {
                let (s, c) = plants[l].servo_halves.sin_cos[i];
                if sine { s } else { c }
            })
        };
        let j = |r: usize, col: usize| F4::from_fn(|l| plants[l].servo_axes[(r, col)]);
        let s = State {
            attitude: Q4::gather(plants.each_ref().map(|p| &p.attitude)),
            force: columns3(|l| plants[l].force),
            rate: columns3(|l| plants[l].rate),
            angle: columns3(|l| plants[l].servo.angle()),
            servo_rate: columns3(|l| plants[l].servo.rate()),
            sin: [half(0, true), half(1, true), half(2, true)],
            cos: [half(0, false), half(1, false), half(2, false)],
            since_anchor: plants
                .each_ref()
                .map(|p| u64::from(p.servo_halves.since_anchor)),
            servo_attitude: Q4::gather(plants.each_ref().map(|p| &p.servo_attitude)),
            axes: Axes {
                c1c2: j(0, 0),
                neg_c1s2: j(1, 0),
                s1: j(2, 0),
                s2: j(0, 1),
                c2: j(1, 1),
            },
            gimbal: columns3(|l| plants[l].gimbal),
            still: M4::of(plants.each_ref().map(|p| p.still)),
            fixed: M4::NONE,
            fixed_under: [F4::splat(0.0); 3],
        };
        Some(Self {
            steps: p0.steps,
            ideal_angles: plants.iter().all(|p| p.angle_sensor.is_ideal()),
            plants,
            c,
            s,
            failures: Default::default(),
            dead: M4::NONE,
        })
    }

    /// The platform attitudes `C_p^n` of the lanes ([`Plant::attitude`]), by component.
    #[inline(always)]
    pub fn attitude(&self) -> &Q4 {
        &self.s.attitude
    }

    /// [`Plant`]'s `still` of each lane: its last step left the attitude and the force as
    /// it found them ([`Plant::step_idle`]).
    #[inline(always)]
    pub fn still(&self) -> [bool; LANES] {
        self.s.still.flags()
    }

    /// Time \[s\]: steps taken × dt ([`Plant::time`]).
    #[inline(always)]
    pub fn time(&self) -> f64 {
        self.steps as i64 as f64 * self.c.dt.0[0]
    }

    /// Why lane `l`'s step failed (taken: asked once per failure).
    pub fn failure(&mut self, l: usize) -> Option<PlatformError> {
        self.failures[l].take()
    }

    /// The plants, brought up to date (what they cache is dropped: their next steps form
    /// it again, with the same bits).
    pub fn into_plants(mut self) -> [Plant; LANES] {
        let s = &self.s;
        for (l, p) in self.plants.iter_mut().enumerate() {
            p.attitude = s.attitude.lane(l);
            p.force = lane3(&s.force, l);
            p.rate = lane3(&s.rate, l);
            p.servo.set(lane3(&s.angle, l), lane3(&s.servo_rate, l));
            p.servo_halves = HalfAngles {
                sin_cos: std::array::from_fn(|i| (s.sin[i].0[l], s.cos[i].0[l])),
                since_anchor: s.since_anchor[l] as u32,
            };
            p.servo_attitude = s.servo_attitude.lane(l);
            let a = &s.axes;
            p.servo_axes = Matrix3::new(
                a.c1c2.0[l],
                a.s2.0[l],
                0.0,
                a.neg_c1s2.0[l],
                a.c2.0[l],
                0.0,
                a.s1.0[l],
                0.0,
                1.0,
            );
            p.gimbal = lane3(&s.gimbal, l);
            p.wrapped_from = None;
            p.rest = None;
            p.still = false;
            p.steps = self.steps;
        }
        self.plants
    }

    /// The step of every lane idle, if it can be: every lane not in `skip` is still and
    /// its servo keeps its angles bit for bit under `lane3(cmd, l)` \[rad\]. Then the
    /// servos take their step (their rates may change in their last bits), the time
    /// advances, and `true`: [`Plant::step_idle`] of each lane. Otherwise nothing changes
    /// and `false`.
    #[inline(always)]
    pub fn step_idle(&mut self, cmd: &[F4; 3], skip: [bool; LANES]) -> bool {
        let skip = M4::of(skip);
        if !(self.s.still | skip).all() {
            return false;
        }
        if (self.s.fixed & same_bits3(cmd, &self.s.fixed_under) | skip).all() {
            self.steps += 1;
            return true;
        }
        let (angle, rate) = servo_next_dispatch(&self.c, &self.s, cmd);
        let kept = same_bits3(&angle, &self.s.angle);
        if !(kept | skip).all() {
            return false;
        }
        self.s.fixed = kept & same_bits3(&rate, &self.s.servo_rate);
        self.s.fixed_under = *cmd;
        self.s.servo_rate = rate;
        self.steps += 1;
        true
    }

    /// One servo step of every lane `l` towards the gimbal angles `lane3(cmd, l)` \[rad\]
    /// with `draws.lane(l)`: [`Plant::step_with`] of `Command::Servo`, bit for bit.
    /// A failed lane (a non-finite command, gimbal lock) is still stepped afterwards; its
    /// values then mean nothing.
    #[inline(always)]
    pub fn step(&mut self, cmd: &[F4; 3], draws: &DrawLanes) -> ServoStep {
        let mut ok = [true; LANES];
        // `check_command`: one test on the sum of each lane's elements.
        let sum = (cmd[0] + cmd[1]) + cmd[2];
        for (l, ok) in ok.iter_mut().enumerate() {
            if !sum.0[l].is_finite()
                && let Err(e) = command_error(&Command::Servo {
                    gimbal: lane3(cmd, l),
                })
            {
                self.fail(l, e);
                *ok = false;
            }
        }
        let (gyro, accel, kept) = servo(&self.c, &mut self.s, cmd, self.dead, draws);
        self.steps += 1;
        for (l, ok) in ok.iter_mut().enumerate() {
            let middle = self.s.gimbal[1].0[l];
            if *ok
                && middle.abs() > self.c.lock.0[l]
                && let Err(e) = check_lock(middle, self.plants[l].lock_margin)
            {
                self.fail(l, e);
                *ok = false;
            }
        }
        ServoStep {
            t: self.time(),
            gyro,
            accel,
            ok,
            kept: kept.flags(),
        }
    }

    /// Lane `l`'s measurement of `step`, whose draws were `draws` ([`Plant::step_with`]'s).
    pub fn measurement(&self, step: &ServoStep, l: usize, draws: &Draws) -> Measurement {
        Measurement {
            t: step.t,
            gyro: lane3(&step.gyro, l),
            accel: lane3(&step.accel, l),
            readout: Readout {
                angles: TrueAngles::Known(lane3(&self.s.gimbal, l)),
                error: self.plants[l].angle_sensor.error(&draws.angle),
            },
        }
    }

    /// The angle sensors' readings \[rad\] after `step`, by axis: lane `l`'s
    /// [`Measurement::gimbal`], its draws `draws(l)`, in the lanes `read` (the others'
    /// values mean nothing). Ideal sensors read the true angles: the columns as they are.
    #[inline(always)]
    pub fn readings(&self, step: &ServoStep, read: M4, draws: impl Fn(usize) -> Draws) -> [F4; 3] {
        if self.ideal_angles {
            return self.s.gimbal;
        }
        let mut r = [Vector3::zeros(); LANES];
        for (l, r) in r.iter_mut().enumerate() {
            if read.lane(l) {
                *r = self.measurement(step, l, &draws(l)).gimbal();
            }
        }
        columns3(|l| r[l])
    }

    fn fail(&mut self, l: usize, e: PlatformError) {
        self.failures[l] = Some(e);
        self.dead.0[l] = u64::MAX;
    }
}

/// The servo's angles and rates one step towards `cmd` (`Servo::next`): the linear
/// step in four lanes, an axis of a lane at a limit by the scalar clamped step.
#[inline(always)]
fn servo_next(c: &Consts, s: &State, cmd: &[F4; 3]) -> ([F4; 3], [F4; 3]) {
    let (phi, limits) = c.servo.linear();
    let [p00, p01, p10, p11] = phi.map(F4::splat);
    let [w2, tzw, accel_limit, rate_limit] = limits.map(F4::splat);
    let mut angle = s.angle;
    let mut rate = s.servo_rate;
    for i in 0..3 {
        let (e, v) = (s.angle[i] - cmd[i], s.servo_rate[i]);
        let (mut x, mut y) = (p00 * e + p01 * v, p10 * e + p11 * v);
        // `axis_step`'s test: `accel(e, v) = −ω² e − 2ζω v` at both ends, the end rate.
        let linear = ((-w2) * e - tzw * v).abs().le_mask(accel_limit)
            & ((-w2) * x - tzw * y).abs().le_mask(accel_limit)
            & y.abs().le_mask(rate_limit);
        if !linear.all() {
            clamp(c, linear, (e, v), (&mut x, &mut y));
        }
        angle[i] = cmd[i] + x;
        rate[i] = y;
    }
    (angle, rate)
}

/// [`servo_next`] compiled for AVX2 and the baseline (for the idle steps).
#[multiversion(targets("x86_64+avx2"))]
fn servo_next_dispatch(c: &Consts, s: &State, cmd: &[F4; 3]) -> ([F4; 3], [F4; 3]) {
    servo_next(c, s, cmd)
}

/// `Plant::step_servo` and the rest of the servo branch of `Plant::step_with` in four
/// lanes, the servo's own step first, each expression as the scalar code writes it.
/// Returns the gyro and accelerometer outputs and the lanes whose servo kept its angles.
#[multiversion(targets("x86_64+avx2"))]
fn servo(
    c: &Consts,
    s: &mut State,
    cmd: &[F4; 3],
    skip: M4,
    draws: &DrawLanes,
) -> ([F4; 3], [F4; 3], M4) {
    let (after, servo_rate) = servo_next(c, s, cmd);
    let before = s.angle;
    let kept = same_bits3(&after, &before);
    s.fixed = kept & same_bits3(&servo_rate, &s.servo_rate);
    s.fixed_under = *cmd;
    let d = [
        after[0] - before[0],
        after[1] - before[1],
        after[2] - before[2],
    ];
    // The scalar `after != before` (±0 equal), and `HalfAngles::advance`'s anchor test.
    let moved =
        after[0].ne_mask(before[0]) | after[1].ne_mask(before[1]) | after[2].ne_mask(before[2]);
    let max_step = F4::splat(HALF_ANGLES_MAX_STEP);
    let large =
        max_step.lt_mask(d[0].abs()) | max_step.lt_mask(d[1].abs()) | max_step.lt_mask(d[2].abs());
    let n = &mut s.since_anchor;
    let m = moved.0;
    // `since + 1` in the moved lanes (their mask is −1).
    *n = [
        n[0].wrapping_sub(m[0]),
        n[1].wrapping_sub(m[1]),
        n[2].wrapping_sub(m[2]),
        n[3].wrapping_sub(m[3]),
    ];
    let every = u64::from(HALF_ANGLES_ANCHOR_EVERY);
    let due = M4::of([n[0] >= every, n[1] >= every, n[2] >= every, n[3] >= every]);
    let anchors = moved & (due | large);
    s.angle = after;
    s.servo_rate = servo_rate;
    s.gimbal = [wrap(after[0]), wrap(after[1]), wrap(after[2])];
    if (!moved & s.still | skip).all() {
        // Every lane at rest from the attitude its last step ended at: the scalar step's
        // `RestStep`, its rate and attitude (and so its force) as they were.
        let (gyro, accel) = outputs(c, &s.rate, &s.force, &s.force, draws);
        return (gyro, accel, kept);
    }
    let relative = if moved.any() {
        turn(s, &d, moved, anchors, skip)
    } else {
        Q4 {
            w: F4::splat(1.0),
            x: F4::splat(0.0),
            y: F4::splat(0.0),
            z: F4::splat(0.0),
        }
    };
    // exp([C_n^p Ω^n dt ×]).
    let r = scale3(&s.attitude.inverse_transform_vector(&c.earth_rate), c.dt);
    let earth = exp_rotation_vector_lanes(&r, skip);
    let phi = rotation_vector_lanes(&(earth * relative));
    let mean = [phi[0] / c.dt, phi[1] / c.dt, phi[2] / c.dt];
    // The attitude, `specific_force`, `still`.
    let a = c.base * s.servo_attitude;
    let g2 = F4::splat(2.0) * c.gravity;
    let force = [
        g2 * (a.x * a.z - a.w * a.y),
        g2 * (a.y * a.z + a.w * a.x),
        c.gravity - g2 * (a.x * a.x + a.y * a.y),
    ];
    let start = s.attitude;
    let same_attitude = start.w.same_bits(a.w)
        & start.x.same_bits(a.x)
        & start.y.same_bits(a.y)
        & start.z.same_bits(a.z);
    s.still = !moved & same_attitude & same_bits3(&force, &s.force);
    let (gyro, accel) = outputs(c, &mean, &s.force, &force, draws);
    s.rate = mean;
    s.attitude = a;
    s.force = force;
    (gyro, accel, kept)
}

/// The gimbal increment of the moved lanes over the step (`increment_xyz`, from the axes
/// at its start; identity in the others), and their half angles, servo attitude and
/// axes advanced to its end (`HalfAngles::advance`, the `anchors` exactly, and
/// `rotation_and_axes`).
#[inline(always)]
fn turn(s: &mut State, d: &[F4; 3], moved: M4, anchors: M4, skip: M4) -> Q4 {
    // exp(J₀Δ₀) ⊗ exp(J₁Δ₁) ⊗ exp(J₂Δ₂), the columns of J times Δ.
    let a = s.axes;
    let (zero, one, two, half) = (
        F4::splat(0.0),
        F4::splat(1.0),
        F4::splat(2.0),
        F4::splat(0.5),
    );
    let q0 = exp_rotation_vector_lanes(&[a.c1c2 * d[0], a.neg_c1s2 * d[0], a.s1 * d[0]], skip);
    let q1 = exp_rotation_vector_lanes(&[a.s2 * d[1], a.c2 * d[1], zero * d[1]], skip);
    let q2 = exp_rotation_vector_lanes(&[zero * d[2], zero * d[2], one * d[2]], skip);
    let increment = (q0 * q1) * q2;
    let series = moved & !anchors;
    for (k, d) in d.iter().enumerate() {
        let h = half * *d;
        let h2 = h * h;
        let sh = h * (one - h2 * (F4::splat(1.0 / 6.0) - h2 * F4::splat(1.0 / 120.0)));
        let ch = one
            - h2 * (F4::splat(1.0 / 2.0)
                - h2 * (F4::splat(1.0 / 24.0) - h2 * F4::splat(1.0 / 720.0)));
        let (sn, cs) = (s.sin[k], s.cos[k]);
        let (s1, c1) = (sn * ch + cs * sh, cs * ch - sn * sh);
        let n = half * (F4::splat(3.0) - (s1 * s1 + c1 * c1));
        s.sin[k] = series.pick(s1 * n, sn);
        s.cos[k] = series.pick(c1 * n, cs);
    }
    if anchors.any() {
        anchor(s, anchors);
    }
    let [sx, sy, sz] = s.sin;
    let [cx, cy, cz] = s.cos;
    let sa = s.servo_attitude;
    s.servo_attitude = Q4 {
        w: moved.pick(cx * cy * cz - sx * sy * sz, sa.w),
        x: moved.pick(sx * cy * cz + cx * sy * sz, sa.x),
        y: moved.pick(cx * sy * cz - sx * cy * sz, sa.y),
        z: moved.pick(cx * cy * sz + sx * sy * cz, sa.z),
    };
    let (s1, c1) = (two * sy * cy, cy * cy - sy * sy);
    let (s2, c2) = (two * sz * cz, cz * cz - sz * sz);
    s.axes = Axes {
        c1c2: moved.pick(c1 * c2, a.c1c2),
        neg_c1s2: moved.pick((-c1) * s2, a.neg_c1s2),
        s1: moved.pick(s1, a.s1),
        s2: moved.pick(s2, a.s2),
        c2: moved.pick(c2, a.c2),
    };
    Q4 {
        w: moved.pick(increment.w, one),
        x: moved.pick(increment.x, zero),
        y: moved.pick(increment.y, zero),
        z: moved.pick(increment.z, zero),
    }
}

/// `Triad::output` of the mean rate `mean` and of the trapezoid of the forces `before`
/// and `after` of a step with the draws `draws`: the gyro and accelerometer outputs.
#[inline(always)]
fn outputs(
    c: &Consts,
    mean: &[F4; 3],
    before: &[F4; 3],
    after: &[F4; 3],
    draws: &DrawLanes,
) -> ([F4; 3], [F4; 3]) {
    let half = F4::splat(0.5);
    let gyro = [
        (c.gyro_k[0] * mean[0] + c.gyro_bias[0]) + draws.gyro[0],
        (c.gyro_k[1] * mean[1] + c.gyro_bias[1]) + draws.gyro[1],
        (c.gyro_k[2] * mean[2] + c.gyro_bias[2]) + draws.gyro[2],
    ];
    let f = [
        (before[0] + after[0]) * half,
        (before[1] + after[1]) * half,
        (before[2] + after[2]) * half,
    ];
    let accel = [
        (c.accel_k[0] * f[0] + c.accel_bias[0]) + draws.accel[0],
        (c.accel_k[1] * f[1] + c.accel_bias[1]) + draws.accel[1],
        (c.accel_k[2] * f[2] + c.accel_bias[2]) + draws.accel[2],
    ];
    (gyro, accel)
}

/// The `anchors` lanes' half angles evaluated exactly at their servo angles (an anchor
/// of [`HalfAngles`]).
#[cold]
#[inline(never)]
fn anchor(s: &mut State, anchors: M4) {
    for l in (0..LANES).filter(|&l| anchors.lane(l)) {
        let h = HalfAngles::new(&lane3(&s.angle, l));
        for k in 0..3 {
            (s.sin[k].0[l], s.cos[k].0[l]) = h.sin_cos[k];
        }
        s.since_anchor[l] = 0;
    }
}

/// `gimbal::wrap` in four lanes: `a − 2π round(a/2π)`, then `(−π, π]`. Its `round` is
/// `(x ± (½ − 2⁻⁵⁴)) as i64 as f64` with the sign of `x` below 2⁵²; `trunc` gives the
/// same integer (one instruction with AVX2, where `as i64` has none), the sign restored
/// as there.
#[inline(always)]
fn wrap(a: F4) -> F4 {
    let x = (a * F4::splat(1.0 / TAU)).0;
    let h = 0.499_999_999_999_999_94_f64;
    let t = [
        (x[0] + h.copysign(x[0])).trunc().copysign(x[0]),
        (x[1] + h.copysign(x[1])).trunc().copysign(x[1]),
        (x[2] + h.copysign(x[2])).trunc().copysign(x[2]),
        (x[3] + h.copysign(x[3])).trunc().copysign(x[3]),
    ];
    let x = F4(x);
    let round = x
        .abs()
        .lt_mask(F4::splat(4_503_599_627_370_496.0))
        .pick(F4(t), x);
    let w = a - F4::splat(TAU) * round;
    w.le_mask(F4::splat(-PI)).pick(w + F4::splat(TAU), w)
}

/// Lane by lane, the vectors `a` and `b` the same bit for bit.
#[inline(always)]
fn same_bits3(a: &[F4; 3], b: &[F4; 3]) -> M4 {
    a[0].same_bits(b[0]) & a[1].same_bits(b[1]) & a[2].same_bits(b[2])
}

/// The lanes not `linear` of a servo axis: the scalar clamped step from `(e, v)`.
#[cold]
#[inline(never)]
fn clamp(c: &Consts, linear: M4, (e, v): (F4, F4), (x, y): (&mut F4, &mut F4)) {
    for l in (0..LANES).filter(|&l| !linear.lane(l)) {
        (x.0[l], y.0[l]) = c.servo.clamped_step(e.0[l], v.0[l]);
    }
}
