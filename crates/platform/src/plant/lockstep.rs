//! Four plants of one config stepped in lockstep, one Monte Carlo run per lane
//! ([`PlantLanes`]), their state held in columns ([`crate::lanes::F4`]) for the whole run.
//!
//! The stabilized step of [`Plant::step_with`] (ideal loop, unquantised diagonal triads,
//! static base) is one kernel over the four runs, compiled for AVX2 and for the SSE2
//! baseline and chosen at run time (`multiversion`), so one binary runs everywhere. Each
//! lane computes the scalar step's expressions in the scalar step's order: IEEE addition,
//! multiplication, division and square root give the same bits in a vector register, and
//! Rust never fuses a multiply and an add, so every lane is bit for bit
//! [`Plant::step_with`]. A rotation too large for the short series takes the scalar
//! exponential; a lane near gimbal lock takes the scalar lock test; a non-finite command
//! fails its lane with the scalar error. Design and measurements: `docs/lockstep.md`.

use super::{Command, Draws, Measurement, Mode, Plant, command_error};
use crate::error::PlatformError;
use crate::frames::{exp_rotation_vector, exp_rotation_vector_lanes};
use crate::gimbal::{Readout, TrueAngles};
use crate::lanes::{F4, M4, Q4, columns3, lane3};
use multiversion::multiversion;
use nalgebra::Vector3;

/// Runs stepped together by [`PlantLanes`] (four `f64` in an AVX2 register).
pub const LANES: usize = 4;

/// What the kernel reads of each lane and that never changes during a run.
#[derive(Debug, Clone)]
struct Consts {
    dt: F4,
    gravity: F4,
    lock_sin: F4,
    /// `exp(−[Ω^n×]dt)`.
    earth: Q4,
    base_row0: [F4; 3],
    gyro_k_inv: [F4; 3],
    gyro_bias: [F4; 3],
    accel_k: [F4; 3],
    accel_bias: [F4; 3],
}

/// The state a stabilized step changes, by lane.
#[derive(Debug, Clone, Copy)]
struct State {
    attitude: Q4,
    force: [F4; 3],
    rate: [F4; 3],
}

/// One lockstep step's outputs, by lane.
#[derive(Debug, Clone, Copy)]
pub struct LaneStep {
    /// Time at the end of the step \[s\] (the same in every lane).
    pub t: f64,
    /// Accelerometer outputs [m/s²] by axis.
    pub accel: [F4; 3],
    /// Gyro outputs [rad/s] by axis: the commands (the ideal loop nulls the gyros against
    /// them).
    pub gyro: [F4; 3],
    /// Whether each lane's step succeeded; [`PlantLanes::failure`] says why one did not.
    pub ok: [bool; LANES],
}

/// Four plants (four runs of one config, each with its own sensors and noise) stepped
/// together in stabilized mode: each lane bit for bit [`Plant::step_with`] of its plant
/// under a stabilized command.
#[derive(Debug, Clone)]
pub struct PlantLanes {
    plants: [Plant; LANES],
    c: Consts,
    s: State,
    /// Steps taken (the same in every lane).
    steps: u64,
    failures: [Option<PlatformError>; LANES],
}

impl PlantLanes {
    /// The four plants as lanes `0..4`, if the kernel covers them: stabilized mode with an
    /// ideal loop, unquantised triads with a diagonal `K`, a static base, one time step,
    /// none stepped yet. `None` otherwise (step such plants one by one).
    pub fn new(plants: [Plant; LANES]) -> Option<Self> {
        let covered = plants.iter().all(|p| {
            !p.lagged
                && p.mode == Mode::Stabilized
                && p.steps == 0
                && p.dt == plants[0].dt
                && p.sway.is_static()
                && p.gyro.elementwise().is_some()
                && p.accel.elementwise().is_some()
        });
        if !covered {
            return None;
        }
        let triads = plants.each_ref().map(|p| {
            let (_, k_inv, gb) = p.gyro.elementwise().expect("covered");
            let (k, _, ab) = p.accel.elementwise().expect("covered");
            (k_inv, gb, k, ab)
        });
        let by = |f: &dyn Fn(usize) -> [f64; 3]| -> [F4; 3] {
            std::array::from_fn(|i| F4::from_fn(|l| f(l)[i]))
        };
        let earth = plants
            .each_ref()
            .map(|p| exp_rotation_vector(&(-p.earth_rate * p.dt)));
        let c = Consts {
            dt: F4::from_fn(|l| plants[l].dt),
            gravity: F4::from_fn(|l| plants[l].gravity),
            lock_sin: F4::from_fn(|l| plants[l].lock_sin),
            earth: Q4::gather(earth.each_ref()),
            base_row0: by(&|l| plants[l].base_row0.into()),
            gyro_k_inv: by(&|l| triads[l].0),
            gyro_bias: by(&|l| triads[l].1),
            accel_k: by(&|l| triads[l].2),
            accel_bias: by(&|l| triads[l].3),
        };
        let s = State {
            attitude: Q4::gather(plants.each_ref().map(|p| &p.attitude)),
            force: columns3(|l| plants[l].force),
            rate: columns3(|l| plants[l].rate),
        };
        Some(Self {
            plants,
            c,
            s,
            steps: 0,
            failures: Default::default(),
        })
    }

    /// The platform attitudes `C_p^n` of the lanes ([`Plant::attitude`]), by component.
    #[inline(always)]
    pub fn attitude(&self) -> &Q4 {
        &self.s.attitude
    }

    /// Time \[s\]: steps taken × dt ([`Plant::time`]).
    #[inline(always)]
    pub fn time(&self) -> f64 {
        self.steps as i64 as f64 * self.c.dt.0[0]
    }

    /// The plants, brought up to date.
    pub fn into_plants(mut self) -> [Plant; LANES] {
        for (l, p) in self.plants.iter_mut().enumerate() {
            p.attitude = self.s.attitude.lane(l);
            p.force = lane3(&self.s.force, l);
            p.rate = lane3(&self.s.rate, l);
            p.steps = self.steps;
        }
        self.plants
    }

    /// Why lane `l`'s step failed (taken: asked once per failure).
    pub fn failure(&mut self, l: usize) -> Option<PlatformError> {
        self.failures[l].take()
    }

    /// One stabilized step of every lane `l`, under the torquing rate `lane3(rate, l)`
    /// [rad/s] with `draws.lane(l)`: [`Plant::step_with`] of `Command::Stabilized`, bit for
    /// bit.
    /// A failed lane (a non-finite command, gimbal lock) is still stepped afterwards; its
    /// values then mean nothing.
    #[inline(always)]
    pub fn step(&mut self, rate: &[F4; 3], draws: &DrawLanes) -> LaneStep {
        let mut ok = [true; LANES];
        // `check_command`: one test on the sum of each lane's elements.
        let sum = (rate[0] + rate[1]) + rate[2];
        for (l, ok) in ok.iter_mut().enumerate() {
            if !sum.0[l].is_finite() {
                let cmd = Command::Stabilized {
                    rate: lane3(rate, l),
                };
                if let Err(e) = command_error(&cmd) {
                    self.failures[l] = Some(e);
                    *ok = false;
                }
            }
        }
        let (accel, sine) = stabilized(&self.c, &mut self.s, rate, &draws.gyro, &draws.accel);
        self.steps += 1;
        for (l, ok) in ok.iter_mut().enumerate() {
            // The lock test on the middle angle itself, once its sine is near the limit.
            if *ok && sine.0[l].abs() > self.c.lock_sin.0[l] {
                let p = &mut self.plants[l];
                p.attitude = self.s.attitude.lane(l);
                if let Err(e) = p.check_lock_stabilized() {
                    self.failures[l] = Some(e);
                    *ok = false;
                }
            }
        }
        LaneStep {
            t: self.time(),
            accel,
            gyro: *rate,
            ok,
        }
    }

    /// Lane `l`'s measurement of `step`, which drew `draws` ([`Plant::step_with`]'s, bit for
    /// bit): the outputs of the step, the gimbal readings formed from the attitude when
    /// read.
    pub fn measurement(&self, step: &LaneStep, l: usize, draws: &Draws) -> Measurement {
        let p = &self.plants[l];
        Measurement {
            t: step.t,
            gyro: lane3(&step.gyro, l),
            accel: lane3(&step.accel, l),
            readout: Readout {
                angles: TrueAngles::Of {
                    attitude: self.s.attitude.lane(l),
                    base_inv: p.base_inv,
                },
                error: p.angle_sensor.error(&draws.angle),
            },
        }
    }
}

/// One step's sensor noise of four runs on a static base, by axis.
#[derive(Debug, Clone, Copy)]
pub struct DrawLanes {
    /// Gyro noise [rad/s].
    pub gyro: [F4; 3],
    /// Accelerometer noise [m/s²].
    pub accel: [F4; 3],
    /// Angle-sensor noise \[rad\].
    pub angle: [F4; 3],
}

impl DrawLanes {
    /// Four runs' draws by axis (their sway angles left out).
    #[inline(always)]
    pub fn of(d: &[Draws; LANES]) -> Self {
        Self {
            gyro: columns3(|l| d[l].gyro),
            accel: columns3(|l| d[l].accel),
            angle: columns3(|l| d[l].angle),
        }
    }

    /// Lane `l`'s draws, as [`Plant::draw`] on a static base draws them (no sway).
    #[inline(always)]
    pub fn lane(&self, l: usize) -> Draws {
        Draws {
            gyro: lane3(&self.gyro, l),
            accel: lane3(&self.accel, l),
            sway: Vector3::zeros(),
            angle: lane3(&self.angle, l),
        }
    }
}

/// The stabilized step of `Plant::step_with` in four lanes: `step_stabilized` (ideal loop),
/// the middle-gimbal sine of the lock test, the specific force and `Triad::output`, each
/// expression as the scalar code writes it. Returns the accelerometer outputs and the sines.
#[multiversion(targets("x86_64+avx2"))]
fn stabilized(
    c: &Consts,
    s: &mut State,
    cmd: &[F4; 3],
    gyro_noise: &[F4; 3],
    accel_noise: &[F4; 3],
) -> ([F4; 3], F4) {
    // ω* = K⁻¹(ω_cmd − Δ − δ_on − δ(t)) (`Triad::input`); the ideal loop's rate.
    // (Per axis written out, here and below: `array::from_fn`'s closure was not inlined.)
    let input = |i: usize| c.gyro_k_inv[i] * ((cmd[i] - c.gyro_bias[i]) - gyro_noise[i]);
    let target = [input(0), input(1), input(2)];
    let q = s.attitude;
    let renorm = F4::splat(0.5) * (F4::splat(3.0) - q.norm_squared());
    let earth_turned = (c.earth * q).scale(renorm);
    let r = [target[0] * c.dt, target[1] * c.dt, target[2] * c.dt];
    // `exp_rotation_vector` (a failed lane's non-finite rotation goes to the scalar one).
    let turn = exp_rotation_vector_lanes(&r, M4::NONE);
    let a = earth_turned * turn;
    // `middle_sine`: row 0 of C_n^b times column 2 of C_p^n.
    let two = F4::splat(2.0);
    let column2 = [
        two * (a.x * a.z + a.w * a.y),
        two * (a.y * a.z - a.w * a.x),
        F4::splat(1.0) - two * (a.x * a.x + a.y * a.y),
    ];
    let b = &c.base_row0;
    let sine = (b[0] * column2[0] + b[1] * column2[1]) + b[2] * column2[2];
    // `specific_force`, the trapezoid with the force at t, and `Triad::output`.
    let g2 = two * c.gravity;
    let force = [
        g2 * (a.x * a.z - a.w * a.y),
        g2 * (a.y * a.z + a.w * a.x),
        c.gravity - g2 * (a.x * a.x + a.y * a.y),
    ];
    let output = |i: usize| {
        let mean = (s.force[i] + force[i]) * F4::splat(0.5);
        (c.accel_k[i] * mean + c.accel_bias[i]) + accel_noise[i]
    };
    let accel = [output(0), output(1), output(2)];
    *s = State {
        attitude: a,
        force,
        rate: target,
    };
    (accel, sine)
}
