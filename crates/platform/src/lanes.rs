//! Two-lane `f64` arithmetic and quaternions held as two lane pairs, for the plant's hot
//! path ([`crate::plant::Plant::step`]); four-lane `f64` arithmetic ([`F4`]) for the lockstep
//! kernels ([`crate::plant::PlantLanes`]), one run per lane.
//!
//! Every operation is the IEEE operation of each lane, so results are bit for bit those
//! of the same scalar expressions; writing the quaternion products as pairs of lanes (with
//! their different signs and permutations) keeps the paired arithmetic in one place. (An SSE2-intrinsics version of these lanes was measured
//! and gave no gain beyond the noise of this machine, so the plain arrays stay.)

use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use std::ops::{Add, Mul, Sub};

mod imp {
    /// Two `f64` lanes, `lo` and `hi`.
    #[derive(Debug, Clone, Copy)]
    pub(crate) struct F2(pub(super) [f64; 2]);

    impl F2 {
        #[inline(always)]
        pub(crate) fn new(lo: f64, hi: f64) -> Self {
            Self([lo, hi])
        }

        #[inline(always)]
        pub(crate) fn splat(v: f64) -> Self {
            Self([v, v])
        }

        #[inline(always)]
        pub(crate) fn lo(self) -> f64 {
            self.0[0]
        }

        #[inline(always)]
        pub(crate) fn hi(self) -> f64 {
            self.0[1]
        }

        /// `(lo, lo)`.
        #[inline(always)]
        pub(crate) fn splat_lo(self) -> Self {
            Self([self.0[0], self.0[0]])
        }

        /// `(hi, hi)`.
        #[inline(always)]
        pub(crate) fn splat_hi(self) -> Self {
            Self([self.0[1], self.0[1]])
        }

        /// `(hi, lo)`.
        #[inline(always)]
        pub(crate) fn swap(self) -> Self {
            Self([self.0[1], self.0[0]])
        }

        /// `(lo, −hi)`.
        #[inline(always)]
        pub(crate) fn neg_hi(self) -> Self {
            Self([self.0[0], -self.0[1]])
        }

        /// `(−lo, hi)`.
        #[inline(always)]
        pub(crate) fn neg_lo(self) -> Self {
            Self([-self.0[0], self.0[1]])
        }

        /// `(−lo, −hi)`.
        #[inline(always)]
        pub(crate) fn neg(self) -> Self {
            Self([-self.0[0], -self.0[1]])
        }
    }

    #[inline(always)]
    pub(super) fn add(a: F2, b: F2) -> F2 {
        F2([a.0[0] + b.0[0], a.0[1] + b.0[1]])
    }

    #[inline(always)]
    pub(super) fn sub(a: F2, b: F2) -> F2 {
        F2([a.0[0] - b.0[0], a.0[1] - b.0[1]])
    }

    #[inline(always)]
    pub(super) fn mul(a: F2, b: F2) -> F2 {
        F2([a.0[0] * b.0[0], a.0[1] * b.0[1]])
    }
}

pub(crate) use imp::F2;

impl Add for F2 {
    type Output = F2;
    #[inline(always)]
    fn add(self, b: F2) -> F2 {
        imp::add(self, b)
    }
}

impl Sub for F2 {
    type Output = F2;
    #[inline(always)]
    fn sub(self, b: F2) -> F2 {
        imp::sub(self, b)
    }
}

impl Mul for F2 {
    type Output = F2;
    #[inline(always)]
    fn mul(self, b: F2) -> F2 {
        imp::mul(self, b)
    }
}

/// A quaternion as the lane pairs `(x, y)` and `(z, w)` (nalgebra's storage order).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Q2 {
    pub(crate) xy: F2,
    pub(crate) zw: F2,
}

impl Q2 {
    #[inline(always)]
    pub(crate) fn from_unit(q: &UnitQuaternion<f64>) -> Self {
        let c = &q.as_ref().coords;
        Self {
            xy: F2::new(c[0], c[1]),
            zw: F2::new(c[2], c[3]),
        }
    }

    #[inline(always)]
    pub(crate) fn to_unit(self) -> UnitQuaternion<f64> {
        UnitQuaternion::new_unchecked(Quaternion::new(
            self.zw.hi(),
            self.xy.lo(),
            self.xy.hi(),
            self.zw.lo(),
        ))
    }

    /// `|q|²` as `(x² + z²) + (y² + w²)`.
    #[inline(always)]
    pub(crate) fn norm_squared(self) -> f64 {
        let s = self.xy * self.xy + self.zw * self.zw;
        s.lo() + s.hi()
    }

    /// `k q`.
    #[inline(always)]
    pub(crate) fn scale(self, k: f64) -> Self {
        let k = F2::splat(k);
        Self {
            xy: self.xy * k,
            zw: self.zw * k,
        }
    }

    /// `self ⊗ b` (Hamilton), bit for bit nalgebra's `self * b`: [`Left::mul`].
    #[inline(always)]
    pub(crate) fn mul(self, b: Q2) -> Q2 {
        Left::of(self).mul(b)
    }
}

/// The right factor `b` of products `a ⊗ b` in the form they use: its components in the
/// lane order and with the signs of each term ([`Left::mul`]), made once for several left
/// factors.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Right {
    /// `(b_x, b_y)`, `(b_z, b_w)`.
    lo: F2,
    hi: F2,
    /// `(b_w, −b_z)`.
    w_nz: F2,
    /// `(−b_y, b_x)`.
    ny_x: F2,
    /// `(b_y, −b_x)`.
    y_nx: F2,
    /// `(−b_x, −b_y)`.
    nx_ny: F2,
}

impl Right {
    #[inline(always)]
    pub(crate) fn of(b: Q2) -> Self {
        let (lo, hi) = (b.xy, b.zw);
        let (lo_swapped, hi_swapped) = (lo.swap(), hi.swap());
        Self {
            lo,
            hi,
            w_nz: hi_swapped.neg_hi(),
            ny_x: lo_swapped.neg_lo(),
            y_nx: lo_swapped.neg_hi(),
            nx_ny: lo.neg(),
        }
    }

    /// `a ⊗ b`, bit for bit [`Left::mul`]: the same products (`a_x (−b_z)` is
    /// `(−a_x) b_z`) summed in the same order.
    #[inline(always)]
    pub(crate) fn mul_left(&self, a: Q2) -> Q2 {
        let (w, x, y, z) = (
            a.zw.splat_hi(),
            a.xy.splat_lo(),
            a.xy.splat_hi(),
            a.zw.splat_lo(),
        );
        Q2 {
            xy: w * self.lo + x * self.w_nz + y * self.hi + z * self.ny_x,
            zw: w * self.hi + x * self.y_nx + y * self.nx_ny + z * self.w_nz,
        }
    }
}

/// The left factor `a` of a product `a ⊗ b` in the form the product uses: its components
/// broadcast to both lanes with the signs they take in each lane. Precomputed for a
/// constant left factor.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Left {
    /// `(a_w, a_w)`.
    w: F2,
    /// `(a_x, −a_x)`.
    x: F2,
    /// `(a_y, a_y)`.
    y: F2,
    /// `(−a_z, a_z)`.
    z: F2,
    /// `(−a_y, −a_y)`.
    neg_y: F2,
    /// `(a_z, −a_z)`.
    neg_z: F2,
}

impl Left {
    #[inline(always)]
    pub(crate) fn of(a: Q2) -> Self {
        let (y, z) = (a.xy.splat_hi(), a.zw.splat_lo().neg_lo());
        Self {
            w: a.zw.splat_hi(),
            x: a.xy.splat_lo().neg_hi(),
            y,
            z,
            neg_y: y.neg(),
            neg_z: z.neg(),
        }
    }

    #[inline(always)]
    pub(crate) fn of_unit(a: &UnitQuaternion<f64>) -> Self {
        Self::of(Q2::from_unit(a))
    }

    /// `a ⊗ b`. nalgebra's components, in storage order:
    ///
    /// ```text
    /// x = a_w b_x + a_x b_w + a_y b_z − a_z b_y
    /// y = a_w b_y − a_x b_z + a_y b_w + a_z b_x
    /// z = a_w b_z + a_x b_y − a_y b_x + a_z b_w
    /// w = a_w b_w − a_x b_x − a_y b_y − a_z b_z
    /// ```
    ///
    /// summed left to right; here lane by lane in the same order, each `− p·q` as
    /// `+ (−p)·q` (identical rounding).
    #[inline(always)]
    pub(crate) fn mul(&self, b: Q2) -> Q2 {
        let (lo, hi) = (b.xy, b.zw);
        let (lo_swapped, hi_swapped) = (lo.swap(), hi.swap());
        // (x, y): a_w (b_x, b_y) + (a_x, −a_x)(b_w, b_z) + a_y (b_z, b_w) + (−a_z, a_z)(b_y, b_x).
        let xy = self.w * lo + self.x * hi_swapped + self.y * hi + self.z * lo_swapped;
        // (z, w): a_w (b_z, b_w) + (a_x, −a_x)(b_y, b_x) + (−a_y)(b_x, b_y) + (a_z, −a_z)(b_w, b_z).
        let zw = self.w * hi + self.x * lo_swapped + self.neg_y * lo + self.neg_z * hi_swapped;
        Q2 { xy, zw }
    }
}

pub use gyroalign_noise::lanes::{F4, M4};

/// Four quaternions, one per lane, by component.
#[derive(Debug, Clone, Copy)]
pub struct Q4 {
    /// Scalar parts.
    pub w: F4,
    /// First vector components.
    pub x: F4,
    /// Second vector components.
    pub y: F4,
    /// Third vector components.
    pub z: F4,
}

impl Q4 {
    /// The four quaternions `q`, by component.
    #[inline(always)]
    pub fn gather(q: [&UnitQuaternion<f64>; 4]) -> Self {
        Self {
            w: F4::from_fn(|l| q[l].w),
            x: F4::from_fn(|l| q[l].i),
            y: F4::from_fn(|l| q[l].j),
            z: F4::from_fn(|l| q[l].k),
        }
    }

    /// `q` in every lane.
    #[inline(always)]
    pub fn splat(q: &UnitQuaternion<f64>) -> Self {
        Self::gather([q; 4])
    }

    /// Writes `q` into lane `l`.
    #[inline(always)]
    pub fn set_lane(&mut self, l: usize, q: &UnitQuaternion<f64>) {
        (self.w.0[l], self.x.0[l], self.y.0[l], self.z.0[l]) = (q.w, q.i, q.j, q.k);
    }

    /// Each lane's `q v` of the by-axis `v`, bit for bit nalgebra's `transform_vector`.
    #[inline(always)]
    pub fn transform_vector(&self, v: &[F4; 3]) -> [F4; 3] {
        rotate(self.w, [self.x, self.y, self.z], v)
    }

    /// Each lane's `q⁻¹ v`, bit for bit nalgebra's `inverse_transform_vector` (the
    /// conjugate's `transform_vector`).
    #[inline(always)]
    pub fn inverse_transform_vector(&self, v: &[F4; 3]) -> [F4; 3] {
        rotate(self.w, [-self.x, -self.y, -self.z], v)
    }

    /// Lane `l`'s quaternion.
    #[inline(always)]
    pub fn lane(&self, l: usize) -> UnitQuaternion<f64> {
        UnitQuaternion::new_unchecked(Quaternion::new(
            self.w.0[l],
            self.x.0[l],
            self.y.0[l],
            self.z.0[l],
        ))
    }

    /// `k q`.
    #[inline(always)]
    pub fn scale(self, k: F4) -> Self {
        Self {
            w: self.w * k,
            x: self.x * k,
            y: self.y * k,
            z: self.z * k,
        }
    }

    /// `|q|²` as the scalar step sums it: `(x² + z²) + (y² + w²)`.
    #[inline(always)]
    pub fn norm_squared(self) -> F4 {
        (self.x * self.x + self.z * self.z) + (self.y * self.y + self.w * self.w)
    }
}

impl Mul for Q4 {
    type Output = Q4;
    /// `self ⊗ b` (Hamilton) with the terms and the order of the scalar step's (nalgebra's
    /// formula, each `− p·q` as `+ (−p)·q`, summed left to right).
    #[inline(always)]
    fn mul(self, b: Q4) -> Q4 {
        let a = self;
        Q4 {
            x: a.w * b.x + a.x * b.w + a.y * b.z + (-a.z) * b.y,
            y: a.w * b.y + (-a.x) * b.z + a.y * b.w + a.z * b.x,
            z: a.w * b.z + a.x * b.y + (-a.y) * b.x + a.z * b.w,
            w: a.w * b.w + (-a.x) * b.x + (-a.y) * b.y + (-a.z) * b.z,
        }
    }
}

/// The rotation of `v` by the quaternion `(w, u)` as nalgebra forms it: `t = 2 u × v`,
/// `(t w + u × t) + v`, each cross product `(a_y b_z − a_z b_y, …)`.
#[inline(always)]
fn rotate(w: F4, u: [F4; 3], v: &[F4; 3]) -> [F4; 3] {
    let cross = |a: &[F4; 3], b: &[F4; 3]| {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    };
    let two = F4::splat(2.0);
    let t = cross(&u, v).map(|c| c * two);
    let ut = cross(&u, &t);
    std::array::from_fn(|i| (t[i] * w + ut[i]) + v[i])
}

/// `k v` of a by-axis vector.
#[inline(always)]
pub fn scale3(v: &[F4; 3], k: F4) -> [F4; 3] {
    [v[0] * k, v[1] * k, v[2] * k]
}

/// Lane `l` of a by-axis vector.
#[inline(always)]
pub fn lane3(v: &[F4; 3], l: usize) -> Vector3<f64> {
    Vector3::new(v[0].0[l], v[1].0[l], v[2].0[l])
}

/// `[f(0), f(1), f(2), f(3)]` by axis.
#[inline(always)]
pub fn columns3(f: impl Fn(usize) -> Vector3<f64>) -> [F4; 3] {
    let v: [Vector3<f64>; 4] = std::array::from_fn(f);
    std::array::from_fn(|i| F4([v[0][i], v[1][i], v[2][i], v[3][i]]))
}
