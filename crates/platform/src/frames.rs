//! Frames, rotations and every sign convention of the crate — written once, here.
//!
//! **Conventions.** The navigation frame n is **ENU** (x east, y north, z up) at the site
//! (SPEC §1); the aligned platform has **x_p = E, y_p = N, z_p = U**. `C_p^n` takes
//! platform to navigation coordinates, `v^n = C_p^n v^p`, held as the unit quaternion
//! `q_p^n` (Hamilton product). The misalignment `φ = (φ_E, φ_N, φ_U)` is the rotation
//! vector with `C_p^n = exp([φ×])` (the exact log map, [`rotation_vector`]), reported as
//! **pitch = φ_E, roll = φ_N, heading = φ_U**, right-handed: positive pitch makes the north
//! accelerometer read `+g·φ_E`, positive roll the east one `−g·φ_N`, and positive heading
//! turns the platform counter-clockwise seen from above (opposite to a compass azimuth).
//! The paper's platform axes (x_П up, y_П north, z_П east) are our (z_p, y_p, x_p).
//!
//! **Euler angles** (the paper's pitch ϑ, roll γ, heading ψ; [`attitude_from_euler`]):
//! `C_p^n = R_U(ψ) · R_E(ϑ) · R_N(γ)`, equal to φ to first order.
//!
//! **Kinematics**, exact for a platform rate `ω_ip^p` constant over the step (Savage, JGCD
//! 21(1), 1998; Titterton & Weston 2nd ed. ch. 3), the exponential [`exp_rotation_vector`]:
//!
//! `C_p^n(t+dt) = exp(−[Ω^n×]dt) · C_p^n(t) · exp([ω_ip^p×]dt)`
//!
//! **Psi-angle equation** of a stationary platform torqued at `ω_cmd = Ω^n`, with gyro
//! error ε (Titterton & Weston 2nd ed. ch. 12): `φ̇ = −Ω^n × φ − ε`.
//!
//! Frames, the paper's axes, Euler angles and the derivations: `docs/conventions.md`.

use crate::lanes::{F4, M4, Q2, Q4, lane3};
use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

/// Pitch, roll and heading, in the unit the context names (rad in code, deg in a config key
/// ending in `_deg`).
///
/// As a misalignment vector: pitch = φ_E, roll = φ_N, heading = φ_U ([`Self::from_vector`]).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PitchRollHeading {
    /// Pitch: about East (the platform's x_p) [rad or as named].
    pub pitch: f64,
    /// Roll: about North (y_p).
    pub roll: f64,
    /// Heading: about Up (z_p), counter-clockwise seen from above.
    pub heading: f64,
}

impl PitchRollHeading {
    /// From a misalignment vector `(φ_E, φ_N, φ_U)`.
    pub fn from_vector(v: &Vector3<f64>) -> Self {
        Self {
            pitch: v.x,
            roll: v.y,
            heading: v.z,
        }
    }

    /// As a vector `(pitch, roll, heading)` = `(φ_E, φ_N, φ_U)`.
    pub fn to_vector(&self) -> Vector3<f64> {
        Vector3::new(self.pitch, self.roll, self.heading)
    }

    /// Every angle multiplied by `k` (e.g. [`crate::units::DEG`] to turn degrees to rad).
    pub fn scaled(&self, k: f64) -> Self {
        Self::from_vector(&(self.to_vector() * k))
    }
}

/// Below this θ² the exponential uses its Taylor series (θ < 0.2 rad: the first neglected
/// term of `cos(θ/2)` is `(θ/2)¹⁰/10! < 3·10⁻¹⁷`).
const EXP_SERIES_MAX_THETA2: f64 = 0.04;
/// Below this θ² two terms fewer suffice (θ < 10⁻³ rad: `(θ/2)⁶/720 < 3·10⁻²²`), the usual
/// case of one step of a platform's motion.
const EXP_SHORT_SERIES_MAX_THETA2: f64 = 1e-6;
/// Below this `u = |q_v|/q_w` the log uses the series of `atan(u)/u` (first neglected term
/// `u¹⁰/11 < 10⁻¹⁸`).
const LOG_SERIES_MAX_U2: f64 = 4e-4;

/// `exp([r×])` as a unit quaternion: the rotation by |r| \[rad\] about r.
///
/// Rodrigues' formula in quaternion form, `q = (cos(θ/2), sin(θ/2)/θ · r)`, exact to
/// round-off for every θ: a Taylor series in θ² for θ < 0.2 rad (no transcendental
/// function, no cancellation), `sin_cos` above.
#[inline]
pub fn exp_rotation_vector(r: &Vector3<f64>) -> UnitQuaternion<f64> {
    let t2 = r.norm_squared();
    let (c, s) = if t2 < EXP_SERIES_MAX_THETA2 {
        // Horner in x² = (θ/2)², reciprocal coefficients folded at compile time (no division).
        let x2 = 0.25 * t2;
        if t2 < EXP_SHORT_SERIES_MAX_THETA2 {
            let c = 1.0 - x2 * (1.0 / 2.0 - x2 * (1.0 / 24.0));
            let s = 0.5 * (1.0 - x2 * (1.0 / 6.0 - x2 * (1.0 / 120.0)));
            return UnitQuaternion::new_unchecked(Quaternion::new(c, s * r.x, s * r.y, s * r.z));
        }
        let c =
            1.0 - x2 * (1.0 / 2.0 - x2 * (1.0 / 24.0 - x2 * (1.0 / 720.0 - x2 * (1.0 / 40_320.0))));
        let s = 0.5
            * (1.0
                - x2 * (1.0 / 6.0
                    - x2 * (1.0 / 120.0 - x2 * (1.0 / 5040.0 - x2 * (1.0 / 362_880.0)))));
        (c, s)
    } else {
        let t = t2.sqrt();
        let (s, c) = (0.5 * t).sin_cos();
        (c, s / t)
    };
    UnitQuaternion::new_unchecked(Quaternion::new(c, s * r.x, s * r.y, s * r.z))
}

/// Whether `a` and `b` are the same bit for bit (`==` would equate ±0), for the caches
/// that reuse a step's result while its input repeats exactly. Component by component,
/// each `f64` loaded alone: a fresh copy of an attitude is stored in 8-byte halves, which
/// wider loads would have to wait for (no store-to-load forwarding).
#[inline(always)]
pub fn same_bits(a: &UnitQuaternion<f64>, b: &UnitQuaternion<f64>) -> bool {
    let (a, b) = (&a.as_ref().coords, &b.as_ref().coords);
    (0..4).all(|i| a[i].to_bits() == b[i].to_bits())
}

/// [`same_bits`] of two vectors.
#[inline(always)]
pub fn same_vector_bits(a: &Vector3<f64>, b: &Vector3<f64>) -> bool {
    (0..3).all(|i| a[i].to_bits() == b[i].to_bits())
}

/// The rotation vector of `q` (log map) \[rad\], angle in `[0, π]`.
///
/// `2 atan(|v|/w) · v/|v|` with the sign of `q` chosen so that `w ≥ 0`; a series of
/// `atan(u)/u` for small angles (exact to round-off, unlike `acos(w)`, which loses half
/// the digits near the identity). Scale-invariant in `q`, so a slightly non-unit `q` gives
/// the rotation it represents.
#[inline]
pub fn rotation_vector(q: &UnitQuaternion<f64>) -> Vector3<f64> {
    let q = q.quaternion();
    let (w, v) = if q.w < 0.0 {
        (-q.w, -q.imag())
    } else {
        (q.w, q.imag())
    };
    let s2 = v.norm_squared();
    if s2 < LOG_SERIES_MAX_U2 * w * w {
        let inv_w = 1.0 / w;
        let u2 = s2 * inv_w * inv_w;
        let atan_u_over_u =
            1.0 - u2 * (1.0 / 3.0 - u2 * (1.0 / 5.0 - u2 * (1.0 / 7.0 - u2 * (1.0 / 9.0))));
        v * (2.0 * atan_u_over_u * inv_w)
    } else {
        let s = s2.sqrt();
        v * (2.0 * s.atan2(w) / s)
    }
}

/// [`rotation_vector`] of four attitudes held by component ([`Q4`]), by axis; each lane
/// bit for bit the scalar function's: the series in four lanes when all four take it
/// (inlined into the caller, AVX2 where the caller is compiled for it), else the scalar
/// function lane by lane. For the error metric of runs in lockstep.
#[inline(always)]
pub fn rotation_vector_lanes(q4: &Q4) -> [F4; 3] {
    let neg = q4.w.lt_mask(F4::splat(0.0));
    let w = neg.pick(-q4.w, q4.w);
    let v = [
        neg.pick(-q4.x, q4.x),
        neg.pick(-q4.y, q4.y),
        neg.pick(-q4.z, q4.z),
    ];
    let s2 = (v[0] * v[0] + v[1] * v[1]) + v[2] * v[2];
    if !s2.lt_mask(F4::splat(LOG_SERIES_MAX_U2) * w * w).all() {
        // Written out: `array::from_fn`'s closure was called out of line.
        let r = [
            rotation_vector(&q4.lane(0)),
            rotation_vector(&q4.lane(1)),
            rotation_vector(&q4.lane(2)),
            rotation_vector(&q4.lane(3)),
        ];
        return [
            F4([r[0].x, r[1].x, r[2].x, r[3].x]),
            F4([r[0].y, r[1].y, r[2].y, r[3].y]),
            F4([r[0].z, r[1].z, r[2].z, r[3].z]),
        ];
    }
    let inv_w = F4::splat(1.0) / w;
    let u2 = s2 * inv_w * inv_w;
    let c = F4::splat;
    let atan_u_over_u = c(1.0)
        - u2 * (c(1.0 / 3.0) - u2 * (c(1.0 / 5.0) - u2 * (c(1.0 / 7.0) - u2 * c(1.0 / 9.0))));
    let k = c(2.0) * atan_u_over_u * inv_w;
    [v[0] * k, v[1] * k, v[2] * k]
}

/// [`exp_rotation_vector`] of four rotation vectors held by axis, each lane bit for bit
/// the scalar function's: its two series in four lanes, each lane the one the scalar
/// function takes, when every lane not in `skip` takes one; else the scalar function lane
/// by lane. For the lockstep kernels (`skip`: failed lanes, whose values nobody reads).
#[inline(always)]
pub fn exp_rotation_vector_lanes(r: &[F4; 3], skip: M4) -> Q4 {
    let c = F4::splat;
    let t2 = (r[0] * r[0] + r[1] * r[1]) + r[2] * r[2];
    if !(t2.lt_mask(c(EXP_SERIES_MAX_THETA2)) | skip).all() {
        let e: [UnitQuaternion<f64>; 4] =
            std::array::from_fn(|l| exp_rotation_vector(&lane3(r, l)));
        return Q4::gather(e.each_ref());
    }
    let x2 = c(0.25) * t2;
    let one = c(1.0);
    let short = t2.lt_mask(c(EXP_SHORT_SERIES_MAX_THETA2));
    let short_cos = one - x2 * (c(1.0 / 2.0) - x2 * c(1.0 / 24.0));
    let short_sin = c(0.5) * (one - x2 * (c(1.0 / 6.0) - x2 * c(1.0 / 120.0)));
    let (cos, sin) = if short.all() {
        (short_cos, short_sin)
    } else {
        let cos = one
            - x2 * (c(1.0 / 2.0)
                - x2 * (c(1.0 / 24.0) - x2 * (c(1.0 / 720.0) - x2 * c(1.0 / 40_320.0))));
        let sin = c(0.5)
            * (one
                - x2 * (c(1.0 / 6.0)
                    - x2 * (c(1.0 / 120.0) - x2 * (c(1.0 / 5040.0) - x2 * c(1.0 / 362_880.0)))));
        (short.pick(short_cos, cos), short.pick(short_sin, sin))
    };
    Q4 {
        w: cos,
        x: sin * r[0],
        y: sin * r[1],
        z: sin * r[2],
    }
}

/// The misalignment vector φ = (φ_E, φ_N, φ_U) \[rad\] of a platform attitude `C_p^n`:
/// `C_p^n = exp([φ×])` (module doc).
pub fn misalignment(attitude: &UnitQuaternion<f64>) -> Vector3<f64> {
    rotation_vector(attitude)
}

/// The platform attitude `C_p^n = exp([φ×])` of a misalignment φ \[rad\].
pub fn attitude_from_misalignment(phi: &Vector3<f64>) -> UnitQuaternion<f64> {
    exp_rotation_vector(phi)
}

/// `C = R_U(heading) · R_E(pitch) · R_N(roll)` [angles in rad] (module doc, Euler angles).
pub fn attitude_from_euler(e: &PitchRollHeading) -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(&Vector3::z_axis(), e.heading)
        * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), e.pitch)
        * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), e.roll)
}

/// The Euler pitch, roll, heading \[rad\] of `C`, inverse of [`attitude_from_euler`]:
/// pitch in `[−π/2, π/2]`, roll and heading in `(−π, π]`.
pub fn euler(attitude: &UnitQuaternion<f64>) -> PitchRollHeading {
    // C = R_z(ψ) R_x(ϑ) R_y(γ): C₂₁ = sin ϑ, (C₂₀, C₂₂) = cos ϑ (−sin γ, cos γ),
    // (C₀₁, C₁₁) = cos ϑ (−sin ψ, cos ψ).
    let c = attitude.to_rotation_matrix();
    let c = c.matrix();
    PitchRollHeading {
        pitch: c[(2, 1)].atan2(c[(2, 0)].hypot(c[(2, 2)])),
        roll: (-c[(2, 0)]).atan2(c[(2, 2)]),
        heading: (-c[(0, 1)]).atan2(c[(1, 1)]),
    }
}

/// `R_x(a₀) · R_y(a₁) · R_z(a₂)` \[rad\]: the x–y–z rotation sequence of the gimbals
/// ([`crate::gimbal`]) and of the base sway.
#[inline]
pub fn rotation_xyz(a: &Vector3<f64>) -> UnitQuaternion<f64> {
    let (sx, cx) = (0.5 * a.x).sin_cos();
    let (sy, cy) = (0.5 * a.y).sin_cos();
    let (sz, cz) = (0.5 * a.z).sin_cos();
    // (cx + sx i)(cy + sy j)(cz + sz k), expanded.
    UnitQuaternion::new_unchecked(Quaternion::new(
        cx * cy * cz - sx * sy * sz,
        sx * cy * cz + cx * sy * sz,
        cx * sy * cz - sx * cy * sz,
        cx * cy * sz + sx * sy * cz,
    ))
}

/// The axes of the x–y–z sequence resolved in the final frame, as the columns of a matrix
/// `J(a)` \[dimensionless\]: the angular velocity of `R_x(a₀)R_y(a₁)R_z(a₂)` relative to its
/// base, in final-frame axes, is `J(a) · ȧ`.
///
/// Columns: first axis `R_z(−a₂)R_y(−a₁) e_x = (cos a₁ cos a₂, −cos a₁ sin a₂, sin a₁)`,
/// second `R_z(−a₂) e_y = (sin a₂, cos a₂, 0)`, third `e_z`. Singular when cos a₁ = 0.
#[inline]
pub fn rate_axes_xyz(a: &Vector3<f64>) -> Matrix3<f64> {
    let (s1, c1) = a.y.sin_cos();
    let (s2, c2) = a.z.sin_cos();
    Matrix3::new(c1 * c2, s2, 0.0, -c1 * s2, c2, 0.0, s1, 0.0, 1.0)
}

/// [`rotation_xyz`] and [`rate_axes_xyz`] together, from one set of half-angle sines and
/// cosines (three `sin_cos` instead of five).
#[inline]
pub(crate) fn rotation_and_axes_xyz(a: &Vector3<f64>) -> (UnitQuaternion<f64>, Matrix3<f64>) {
    rotation_and_axes_of_halves(&half_sin_cos(a))
}

/// `(sin, cos)` of half of each angle of `a`.
#[inline]
fn half_sin_cos(a: &Vector3<f64>) -> [(f64, f64); 3] {
    [
        (0.5 * a.x).sin_cos(),
        (0.5 * a.y).sin_cos(),
        (0.5 * a.z).sin_cos(),
    ]
}

/// [`rotation_and_axes_xyz`] from the `(sin, cos)` of the half angles.
#[inline]
fn rotation_and_axes_of_halves(h: &[(f64, f64); 3]) -> (UnitQuaternion<f64>, Matrix3<f64>) {
    let [(sx, cx), (sy, cy), (sz, cz)] = *h;
    let q = UnitQuaternion::new_unchecked(Quaternion::new(
        cx * cy * cz - sx * sy * sz,
        sx * cy * cz + cx * sy * sz,
        cx * sy * cz - sx * cy * sz,
        cx * cy * sz + sx * sy * cz,
    ));
    // Double-angle formulas for the full angles a₁, a₂.
    let (s1, c1) = (2.0 * sy * cy, cy * cy - sy * sy);
    let (s2, c2) = (2.0 * sz * cz, cz * cz - sz * sz);
    let j = Matrix3::new(c1 * c2, s2, 0.0, -c1 * s2, c2, 0.0, s1, 0.0, 1.0);
    (q, j)
}

/// Steps between exact re-evaluations of [`HalfAngles`].
pub(crate) const HALF_ANGLES_ANCHOR_EVERY: u32 = 256;
/// Largest angle change per step that [`HalfAngles::advance`] rotates by series (half of
/// it, δ ≤ 0.01: first neglected terms δ⁷/5040 < 2·10⁻¹⁸ and δ⁸/40320 < 3·10⁻²¹, so
/// 1.1° per step, over 100 °/s at 100 Hz); larger changes are evaluated exactly.
pub(crate) const HALF_ANGLES_MAX_STEP: f64 = 0.02;

/// The `(sin, cos)` of the half angles of a slowly changing x–y–z sequence, for
/// [`rotation_and_axes_xyz`] without three `sin_cos` per step: each step rotates each pair
/// by half the angle change (its sine and cosine by their series) and renormalises it to
/// first order; an exact `sin_cos` every [`HALF_ANGLES_ANCHOR_EVERY`] steps, or on a larger
/// change, bounds the accumulated round-off to a few 10⁻¹⁵.
#[derive(Debug, Clone)]
pub(crate) struct HalfAngles {
    pub(crate) sin_cos: [(f64, f64); 3],
    pub(crate) since_anchor: u32,
}

impl HalfAngles {
    /// Exactly at angles `a` \[rad\].
    pub(crate) fn new(a: &Vector3<f64>) -> Self {
        Self {
            sin_cos: half_sin_cos(a),
            since_anchor: 0,
        }
    }

    /// Moves to the angles `a` \[rad\], which are the previous ones plus `d`.
    #[inline]
    pub(crate) fn advance(&mut self, a: &Vector3<f64>, d: &Vector3<f64>) {
        self.since_anchor += 1;
        if self.since_anchor >= HALF_ANGLES_ANCHOR_EVERY || d.amax() > HALF_ANGLES_MAX_STEP {
            *self = Self::new(a);
            return;
        }
        for (i, (s, c)) in self.sin_cos.iter_mut().enumerate() {
            let h = 0.5 * d[i];
            let h2 = h * h;
            let sh = h * (1.0 - h2 * (1.0 / 6.0 - h2 * (1.0 / 120.0)));
            let ch = 1.0 - h2 * (1.0 / 2.0 - h2 * (1.0 / 24.0 - h2 * (1.0 / 720.0)));
            let (s1, c1) = (*s * ch + *c * sh, *c * ch - *s * sh);
            let k = 0.5 * (3.0 - (s1 * s1 + c1 * c1));
            (*s, *c) = (s1 * k, c1 * k);
        }
    }

    /// [`rotation_and_axes_xyz`] of the current angles.
    #[inline]
    pub(crate) fn rotation_and_axes(&self) -> (UnitQuaternion<f64>, Matrix3<f64>) {
        rotation_and_axes_of_halves(&self.sin_cos)
    }
}

/// The rotation `R(a)ᵀ R(a + Δ)` of the x–y–z sequence over an angle increment Δ, from the
/// axes `J(a)` of [`rate_axes_xyz`] at the start: exactly
/// `exp(J₀Δ₀) ⊗ exp(J₁Δ₁) ⊗ exp(J₂Δ₂)` (since `R_x(a₀+Δ₀) = R_x(a₀)R_x(Δ₀)` and
/// `Rᵀ R_a(Δ) R = exp([Rᵀe_a ×]Δ)`), computed from small quantities only, so a small
/// increment keeps its full relative precision.
#[inline(always)]
pub(crate) fn increment_xyz(axes: &Matrix3<f64>, d: &Vector3<f64>) -> UnitQuaternion<f64> {
    let q = |i: usize, di: f64| Q2::from_unit(&exp_rotation_vector(&(axes.column(i) * di)));
    q(0, d.x).mul(q(1, d.y)).mul(q(2, d.z)).to_unit()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// Angle of `a⁻¹ b` by the precise log map (nalgebra's `angle_to` goes through `acos`).
    fn angle_between(a: &UnitQuaternion<f64>, b: &UnitQuaternion<f64>) -> f64 {
        rotation_vector(&(a.inverse() * b)).norm()
    }

    #[test]
    fn exp_and_log_are_exact_to_round_off_on_both_branches() {
        for &theta in &[1e-12, 1e-7, 1e-3, 0.1, 0.199_999, 0.200_001, 1.0, 3.0] {
            let axis = Vector3::new(0.3, -0.5, 0.8).normalize();
            let q = exp_rotation_vector(&(axis * theta));
            let reference =
                UnitQuaternion::from_axis_angle(&nalgebra::Unit::new_normalize(axis), theta);
            let d = (q.quaternion() - reference.quaternion()).norm();
            assert!(d < 2e-16, "theta {theta}: {d}");
            assert!((q.quaternion().norm() - 1.0).abs() < 3e-16);
            let back = rotation_vector(&q);
            assert!(
                (back - axis * theta).norm() <= 4e-16 * theta.max(1e-300) + 1e-300,
                "theta {theta}: {}",
                (back - axis * theta).norm() / theta
            );
        }
        // The log map picks the short way round and handles −q.
        let q = exp_rotation_vector(&Vector3::new(0.0, 0.0, 1.5 * PI));
        let r = rotation_vector(&q);
        assert!((r - Vector3::new(0.0, 0.0, -0.5 * PI)).norm() < 1e-15);
    }

    #[test]
    fn misalignment_signs_match_the_accelerometer_picture() {
        // f^p = C_n^p (0, 0, g): north accelerometer +g·pitch, east −g·roll.
        let g = 9.8;
        let phi = Vector3::new(1e-4, 2e-4, 0.0);
        let f =
            attitude_from_misalignment(&phi).inverse_transform_vector(&Vector3::new(0.0, 0.0, g));
        assert!((f.x + g * phi.y).abs() < 1e-10 && (f.y - g * phi.x).abs() < 1e-10);
        // Positive heading turns x_p from east towards north.
        let x_p = attitude_from_misalignment(&Vector3::new(0.0, 0.0, 0.1)) * Vector3::x();
        assert!(x_p.y > 0.0);
    }

    #[test]
    fn euler_round_trips_and_agrees_with_phi_to_first_order() {
        let e = PitchRollHeading {
            pitch: 0.4,
            roll: -1.2,
            heading: 2.9,
        };
        let back = euler(&attitude_from_euler(&e));
        assert!((back.to_vector() - e.to_vector()).norm() < 1e-14);
        let small = Vector3::new(3e-5, 2e-5, 1e-5);
        let e = euler(&attitude_from_misalignment(&small));
        // Second-order difference: |φ|² scale.
        assert!((e.to_vector() - small).norm() < 1e-9);
    }

    #[test]
    fn stepped_half_angles_stay_exact_to_round_off() {
        // A servo-like sweep: steps of up to 0.02 rad (series), a jump (exact), pauses.
        let mut a = Vector3::new(0.3, -0.7, 2.0);
        let mut h = HalfAngles::new(&a);
        let mut worst: f64 = 0.0;
        for k in 0..5000 {
            let d = if k == 2500 {
                Vector3::new(0.2, 0.0, -0.1)
            } else if k % 700 < 50 {
                Vector3::zeros()
            } else {
                let scale = if k < 2500 { 1e-3 } else { 0.02 };
                Vector3::new(1.0, -0.3, 0.7) * (scale * (0.001 * k as f64).cos())
            };
            // As the plant does: the change is the difference of the angles.
            let next = a + d;
            let d = next - a;
            a = next;
            h.advance(&a, &d);
            let (q, j) = h.rotation_and_axes();
            let (q0, j0) = rotation_and_axes_xyz(&a);
            worst = worst
                .max(angle_between(&q, &q0))
                .max((j - j0).amax())
                .max((q.quaternion().norm() - 1.0).abs());
        }
        assert!(worst < 1e-14, "{worst}");
    }

    #[test]
    fn xyz_increment_composes_exactly() {
        let a = Vector3::new(0.3, -0.7, 2.0);
        let d = Vector3::new(1e-3, -2e-3, 5e-4);
        let exact = rotation_xyz(&a).inverse() * rotation_xyz(&(a + d));
        let inc = increment_xyz(&rate_axes_xyz(&a), &d);
        assert!(angle_between(&inc, &exact) < 1e-15);
        // J(a)·ȧ is the relative angular velocity (first order).
        let r = rotation_vector(&exact);
        assert!((r - rate_axes_xyz(&a) * d).norm() < d.norm_squared());
        let (q2, j2) = rotation_and_axes_xyz(&a);
        assert!(angle_between(&q2, &rotation_xyz(&a)) < 1e-16);
        assert!((j2 - rate_axes_xyz(&a)).amax() < 1e-15);
        let q = rotation_xyz(&a);
        let reference = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), a.x)
            * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), a.y)
            * UnitQuaternion::from_axis_angle(&Vector3::z_axis(), a.z);
        assert!(angle_between(&q, &reference) < 1e-15);
    }
}
