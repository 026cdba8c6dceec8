//! What the servo-mode (caged) algorithms share: averaging windows of the readings and
//! turning the platform by a rotation through the gimbals.

use crate::Measurement;
use gyroalign_platform::frames::exp_rotation_vector;
use gyroalign_platform::gimbal;
use gyroalign_platform::lanes::{F4, M4, lane3};
use nalgebra::Vector3;
use std::f64::consts::{PI, TAU};

/// Running sums of the sensor outputs and gimbal readings over an averaging window.
#[derive(Debug, Clone, Default)]
pub(crate) struct Window {
    n: usize,
    accel: Vector3<f64>,
    gyro: Vector3<f64>,
    gimbal: Vector3<f64>,
    first_gimbal: Option<Vector3<f64>>,
    last_gimbal: Vector3<f64>,
    start: f64,
    end: f64,
}

/// The means over a window.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Means {
    /// Mean specific force \[m/s²\].
    pub accel: Vector3<f64>,
    /// Mean gyro output \[rad/s\].
    pub gyro: Vector3<f64>,
    /// Mean gimbal reading \[rad\].
    pub gimbal: Vector3<f64>,
    /// Gimbal rate over the window (last − first reading)/span \[rad/s\].
    pub gimbal_rate: Vector3<f64>,
}

impl Window {
    /// A window starting at `t` \[s\] (the time of the first sample's step start).
    pub fn starting_at(t: f64) -> Self {
        Self {
            start: t,
            end: t,
            ..Self::default()
        }
    }

    pub fn push(&mut self, m: &Measurement) {
        self.n += 1;
        self.accel += m.accel;
        self.gyro += m.gyro;
        let gimbal = m.gimbal();
        self.gimbal += gimbal;
        self.first_gimbal.get_or_insert(gimbal);
        self.last_gimbal = gimbal;
        self.end = m.t;
    }

    pub fn span(&self) -> f64 {
        self.end - self.start
    }

    pub fn means(&self) -> Means {
        let k = 1.0 / self.n.max(1) as f64;
        let first = self.first_gimbal.unwrap_or(self.last_gimbal);
        // The first reading is at the end of the first step, one step after `start`.
        let rate_span = (self.span() - self.span() / self.n.max(1) as f64).max(f64::MIN_POSITIVE);
        Means {
            accel: self.accel * k,
            gyro: self.gyro * k,
            gimbal: self.gimbal * k,
            gimbal_rate: (self.last_gimbal - first) / rate_span,
        }
    }
}

/// Four [`Window`]s in columns (the lockstep engine's): [`Window::push`] of the lanes that
/// add a reading at once, bit for bit. The counts as exact `f64` (below 2⁵³).
#[derive(Debug, Clone)]
pub(crate) struct WindowColumns {
    n: F4,
    accel: [F4; 3],
    gyro: [F4; 3],
    gimbal: [F4; 3],
    has_first: M4,
    first: [F4; 3],
    last: [F4; 3],
    start: F4,
    end: F4,
}

impl WindowColumns {
    /// Four empty windows.
    pub fn new() -> Self {
        let zero = [F4::splat(0.0); 3];
        Self {
            n: F4::splat(0.0),
            accel: zero,
            gyro: zero,
            gimbal: zero,
            has_first: M4::NONE,
            first: zero,
            last: zero,
            start: F4::splat(0.0),
            end: F4::splat(0.0),
        }
    }

    /// Lane `l`'s window.
    pub fn lane(&self, l: usize) -> Window {
        Window {
            n: self.n.0[l] as usize,
            accel: lane3(&self.accel, l),
            gyro: lane3(&self.gyro, l),
            gimbal: lane3(&self.gimbal, l),
            first_gimbal: self.has_first.lane(l).then(|| lane3(&self.first, l)),
            last_gimbal: lane3(&self.last, l),
            start: self.start.0[l],
            end: self.end.0[l],
        }
    }

    /// `w` as lane `l`'s window.
    pub fn set(&mut self, l: usize, w: &Window) {
        self.n.0[l] = w.n as f64;
        self.start.0[l] = w.start;
        self.end.0[l] = w.end;
        self.has_first.0[l] = if w.first_gimbal.is_some() {
            u64::MAX
        } else {
            0
        };
        let first = w.first_gimbal.unwrap_or_default();
        for i in 0..3 {
            self.accel[i].0[l] = w.accel[i];
            self.gyro[i].0[l] = w.gyro[i];
            self.gimbal[i].0[l] = w.gimbal[i];
            self.first[i].0[l] = first[i];
            self.last[i].0[l] = w.last_gimbal[i];
        }
    }

    /// [`Window::push`] in the lanes `add` of a measurement at `t` with the outputs
    /// `accel`, `gyro` and the gimbal readings `gimbal`, by axis.
    #[inline(always)]
    pub fn push(&mut self, add: M4, t: f64, accel: &[F4; 3], gyro: &[F4; 3], gimbal: &[F4; 3]) {
        self.n = add.pick(self.n + F4::splat(1.0), self.n);
        for i in 0..3 {
            self.accel[i] = add.pick(self.accel[i] + accel[i], self.accel[i]);
            self.gyro[i] = add.pick(self.gyro[i] + gyro[i], self.gyro[i]);
            self.gimbal[i] = add.pick(self.gimbal[i] + gimbal[i], self.gimbal[i]);
            self.first[i] = (add & !self.has_first).pick(gimbal[i], self.first[i]);
            self.last[i] = add.pick(gimbal[i], self.last[i]);
        }
        self.has_first = self.has_first | add;
        self.end = add.pick(F4::splat(t), self.end);
    }
}

/// Gimbal angles that turn the platform, now at gimbal angles `now`, by the rotation
/// vector `delta` \[rad\] in its own axes: `C_p^b(new) = C_p^b(now) · exp([δ×])`.
/// `None` if the result would be within `lock_margin` of gimbal lock.
pub(crate) fn turn(
    now: &Vector3<f64>,
    delta: &Vector3<f64>,
    lock_margin: f64,
) -> Option<Vector3<f64>> {
    let q = gimbal::attitude(now) * exp_rotation_vector(delta);
    let mut a = gimbal::angles(&q, lock_margin).ok()?;
    // Keep each angle on the branch nearest the current one (no 2π jumps of a servo).
    for i in 0..3 {
        let d = a[i] - now[i];
        a[i] = now[i] + (d + PI).rem_euclid(TAU) - PI;
    }
    Some(a)
}
