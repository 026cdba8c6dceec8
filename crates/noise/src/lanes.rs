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

    /// Lane by lane `a < b`.
    #[inline(always)]
    pub fn lt(self, b: F4) -> [bool; 4] {
        let (a, b) = (self.0, b.0);
        [a[0] < b[0], a[1] < b[1], a[2] < b[2], a[3] < b[3]]
    }

    /// Lane by lane `if m { a } else { b }`.
    #[inline(always)]
    pub fn select(m: [bool; 4], a: F4, b: F4) -> F4 {
        let (a, b) = (a.0, b.0);
        let pick = |l: usize| if m[l] { a[l] } else { b[l] };
        Self([pick(0), pick(1), pick(2), pick(3)])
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
