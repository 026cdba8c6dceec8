//! What the servo-mode (caged) algorithms share: averaging windows of the readings and
//! turning the platform by a rotation through the gimbals.

use crate::Measurement;
use gyroalign_platform::frames::exp_rotation_vector;
use gyroalign_platform::gimbal;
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
