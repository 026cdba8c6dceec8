//! Four `f64` lanes ([`F4`]), one Monte Carlo run each, for the lockstep engine's kernels:
//! the noise streams of four runs in columns ([`crate::stream::StreamLanes`]) and, above
//! this crate, the plant's and the algorithms' (`docs/lockstep.md`).

/// Four `f64` lanes, one run each, for the lockstep kernels. Plain arrays: inside a
/// function compiled for AVX2 (`multiversion`) each operation is one 256-bit instruction,
/// elsewhere two SSE2 ones; either way the IEEE operation of each lane, so a lane's result
/// is bit for bit the scalar expression's.
#[derive(Debug, Clone, Copy)]
pub struct F4(pub [f64; 4]);

impl F4 {
    /// `v` in every lane.
    #[inline(always)]
    pub fn splat(v: f64) -> Self {
        Self([v; 4])
    }

    /// Lane `l` is `f(l)`.
    #[inline(always)]
    pub fn from_fn(f: impl FnMut(usize) -> f64) -> Self {
        Self(std::array::from_fn(f))
    }

    /// `√v` lane by lane (IEEE: correctly rounded, as the scalar root).
    #[inline(always)]
    pub fn sqrt(self) -> Self {
        let a = self.0;
        Self([a[0].sqrt(), a[1].sqrt(), a[2].sqrt(), a[3].sqrt()])
    }

    /// `|v|` lane by lane.
    #[inline(always)]
    pub fn abs(self) -> Self {
        let a = self.0;
        Self([a[0].abs(), a[1].abs(), a[2].abs(), a[3].abs()])
    }
}

macro_rules! f4_op {
    ($tr:ident, $f:ident, $op:tt) => {
        impl std::ops::$tr for F4 {
            type Output = F4;
            #[inline(always)]
            fn $f(self, b: F4) -> F4 {
                // Written out: a closure per lane is a function of its own, compiled
                // without the caller's AVX2.
                let (a, b) = (self.0, b.0);
                F4([a[0] $op b[0], a[1] $op b[1], a[2] $op b[2], a[3] $op b[3]])
            }
        }
    };
}
f4_op!(Add, add, +);
f4_op!(Sub, sub, -);
f4_op!(Mul, mul, *);
f4_op!(Div, div, /);

impl std::ops::Neg for F4 {
    type Output = F4;
    #[inline(always)]
    fn neg(self) -> F4 {
        let a = self.0;
        F4([-a[0], -a[1], -a[2], -a[3]])
    }
}

/// Four lane masks as a vector compare leaves them (every bit of a true lane set), so
/// that tests, their combinations and [`M4::pick`] stay in vector registers: a `[bool; 4]`
/// is four bytes, which a later test reads back whole, waiting for their stores.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct M4(pub [u64; 4]);

/// `true` as a lane mask.
#[inline(always)]
fn mask(b: bool) -> u64 {
    0u64.wrapping_sub(u64::from(b))
}

macro_rules! f4_cmp {
    ($(#[$doc:meta] $f:ident, $op:tt;)*) => {
        impl F4 {
            $(
                #[$doc]
                #[inline(always)]
                pub fn $f(self, b: F4) -> M4 {
                    let (a, b) = (self.0, b.0);
                    M4([mask(a[0] $op b[0]), mask(a[1] $op b[1]), mask(a[2] $op b[2]), mask(a[3] $op b[3])])
                }
            )*
        }
    };
}
f4_cmp! {
    /// Lane by lane `a < b`, as a mask.
    lt_mask, <;
    /// Lane by lane `a <= b`, as a mask.
    le_mask, <=;
    /// Lane by lane `a != b` (±0 equal, NaN unequal), as a mask.
    ne_mask, !=;
}

impl F4 {
    /// Lane by lane, `a` and `b` the same bit for bit, as a mask.
    #[inline(always)]
    pub fn same_bits(self, b: F4) -> M4 {
        let (a, b) = (self.0, b.0);
        M4([
            mask(a[0].to_bits() == b[0].to_bits()),
            mask(a[1].to_bits() == b[1].to_bits()),
            mask(a[2].to_bits() == b[2].to_bits()),
            mask(a[3].to_bits() == b[3].to_bits()),
        ])
    }
}

impl M4 {
    /// Every lane true.
    pub const ALL: M4 = M4([u64::MAX; 4]);
    /// No lane true.
    pub const NONE: M4 = M4([0; 4]);

    /// The mask of four flags.
    #[inline(always)]
    pub fn of(b: [bool; 4]) -> Self {
        Self([mask(b[0]), mask(b[1]), mask(b[2]), mask(b[3])])
    }

    /// Lane `l`.
    #[inline(always)]
    pub fn lane(self, l: usize) -> bool {
        self.0[l] != 0
    }

    /// The four flags.
    #[inline(always)]
    pub fn flags(self) -> [bool; 4] {
        [self.lane(0), self.lane(1), self.lane(2), self.lane(3)]
    }

    /// Whether every lane is true. Compared whole with all bits set (a true lane's every
    /// bit is), which AVX2 does in one `vptest`; the lanes ANDed took six instructions.
    #[inline(always)]
    pub fn all(self) -> bool {
        self.0 == [u64::MAX; 4]
    }

    /// Whether some lane is true.
    #[inline(always)]
    pub fn any(self) -> bool {
        let m = self.0;
        (m[0] | m[1] | m[2] | m[3]) != 0
    }

    /// Lane by lane `if self { a } else { b }` (bits: `a & m | b & !m`).
    #[inline(always)]
    pub fn pick(self, a: F4, b: F4) -> F4 {
        #[inline(always)]
        fn one(m: u64, a: f64, b: f64) -> f64 {
            f64::from_bits((a.to_bits() & m) | (b.to_bits() & !m))
        }
        let (m, a, b) = (self.0, a.0, b.0);
        F4([
            one(m[0], a[0], b[0]),
            one(m[1], a[1], b[1]),
            one(m[2], a[2], b[2]),
            one(m[3], a[3], b[3]),
        ])
    }
}

macro_rules! m4_op {
    ($tr:ident, $f:ident, $op:tt) => {
        impl std::ops::$tr for M4 {
            type Output = M4;
            #[inline(always)]
            fn $f(self, b: M4) -> M4 {
                let (a, b) = (self.0, b.0);
                M4([a[0] $op b[0], a[1] $op b[1], a[2] $op b[2], a[3] $op b[3]])
            }
        }
    };
}
m4_op!(BitAnd, bitand, &);
m4_op!(BitOr, bitor, |);

impl std::ops::Not for M4 {
    type Output = M4;
    #[inline(always)]
    fn not(self) -> M4 {
        let a = self.0;
        M4([!a[0], !a[1], !a[2], !a[3]])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_mask_tests_read_every_lane() {
        for k in 0..16u32 {
            let flags: [bool; 4] = std::array::from_fn(|l| k >> l & 1 == 1);
            let m = M4::of(flags);
            assert_eq!(m.flags(), flags);
            assert_eq!(m.all(), k == 15, "{flags:?}");
            assert_eq!(m.any(), k != 0, "{flags:?}");
            assert_eq!((!m).all(), k == 0, "{flags:?}");
            let a = F4::from_fn(|l| l as f64);
            let b = F4::from_fn(|l| -(l as f64) - 1.0);
            let want = F4::from_fn(|l| if flags[l] { a.0[l] } else { b.0[l] });
            assert_eq!(m.pick(a, b).same_bits(want), M4::ALL);
            // Compares leave the same masks as `of`.
            let x = F4::from_fn(|l| if flags[l] { 0.0 } else { 2.0 });
            assert_eq!(x.lt_mask(F4::splat(1.0)), m);
        }
    }
}
