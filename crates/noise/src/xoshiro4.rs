//! Four Xoshiro256++ generators in columns ([`Xoshiro4`]), each step of the algorithm one
//! vector operation on the four lanes: the lockstep engine's RNGs (`docs/lockstep.md`).
//!
//! The algorithm is Blackman & Vigna's `xoshiro256plusplus.c` ("Scrambled linear
//! pseudorandom number generators", ACM TOMS 47(4), 2021), as rand_xoshiro writes it;
//! lane `l` is rand_xoshiro's generator `l`, bit for bit (tested). rand_xoshiro's type
//! holds one generator, so four cannot share registers; and on plain `[u64; 4]` arrays
//! LLVM turns each lane's pair of shifts into a scalar rotate (AVX2 has no vector one)
//! and takes the lanes out of the register. So the lanes are `wide`'s vector type
//! ([`Portable`]: two 128-bit halves, `wide` choosing at compile time) or, where the CPU
//! has AVX2, one AVX2 register ([`Avx2`], for the engine's AVX2 version).

use rand::rand_core::utils::fill_bytes_via_next_word;
use rand::{SeedableRng, TryRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use std::convert::Infallible;
use wide::u64x4;

/// Four Xoshiro256++ generators, word `k` of lane `l`'s state in lane `l` of `s[k]`, the
/// lanes held as `W` says ([`Portable`], or [`Avx2`] where the CPU has it).
/// `Clone`, not `Copy` (as rand's generators): a copy made unawares repeats the numbers.
#[derive(Debug, Clone)]
pub struct Xoshiro4<W: Words = Portable> {
    s: [W; 4],
}

/// How a [`Xoshiro4`] holds the four lanes of a state word. Sealed: [`Portable`], and
/// [`Avx2`] on x86-64.
pub trait Words: sealed::Words {}

mod sealed {
    /// The lanes of a word and the generators' step on four words (crate-private: an
    /// [`super::Avx2`] is made only where AVX2 was detected).
    pub trait Words: Copy + std::fmt::Debug {
        fn from_array(a: [u64; 4]) -> Self;
        fn as_array(&self) -> &[u64; 4];
        fn as_mut_array(&mut self) -> &mut [u64; 4];
        /// Xoshiro256++'s step of the four lanes: the output, the state advanced.
        fn step(s: &mut [Self; 4]) -> [u64; 4];
    }
}

/// The lanes as `wide`'s vector type: 128-bit halves where the crate is compiled for the
/// SSE2 baseline (as it is: the engine chooses AVX2 at run time), each step two
/// instructions.
#[derive(Debug, Clone, Copy)]
pub struct Portable(u64x4);

impl Words for Portable {}

impl sealed::Words for Portable {
    fn from_array(a: [u64; 4]) -> Self {
        Self(u64x4::from_array(a))
    }

    #[inline(always)]
    fn as_array(&self) -> &[u64; 4] {
        self.0.as_array()
    }

    #[inline(always)]
    fn as_mut_array(&mut self) -> &mut [u64; 4] {
        self.0.as_mut_array()
    }

    #[inline(always)]
    fn step(s: &mut [Self; 4]) -> [u64; 4] {
        let [Self(s0), Self(s1), Self(s2), Self(s3)] = *s;
        let out = rotl(s0 + s3, 23) + s0;
        let t = s1 << 17;
        let s2 = s2 ^ s0;
        let s3 = s3 ^ s1;
        let s1 = s1 ^ s2;
        let s0 = s0 ^ s3;
        *s = [Self(s0), Self(s1), Self(s2 ^ t), Self(rotl(s3, 45))];
        out.to_array()
    }
}

/// `a` rotated left by `n` bits, lane by lane.
#[inline(always)]
fn rotl(a: u64x4, n: u32) -> u64x4 {
    (a << n) | (a >> (64 - n))
}

#[cfg(target_arch = "x86_64")]
pub use avx2::Avx2;

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use std::arch::x86_64::{
        __m256i, _mm256_add_epi64, _mm256_or_si256, _mm256_slli_epi64, _mm256_srli_epi64,
        _mm256_xor_si256,
    };

    /// The lanes in one AVX2 register, each step one instruction. Made only where the CPU
    /// has AVX2 ([`super::Xoshiro4::<Avx2>::detect`]); for the engine's AVX2 version, in
    /// which the step is inlined (elsewhere it is a call).
    #[derive(Debug, Clone, Copy)]
    pub struct Avx2(__m256i);

    impl super::Words for Avx2 {}

    impl super::sealed::Words for Avx2 {
        fn from_array(a: [u64; 4]) -> Self {
            Self(bytemuck::cast(a))
        }

        #[inline(always)]
        fn as_array(&self) -> &[u64; 4] {
            bytemuck::cast_ref(&self.0)
        }

        #[inline(always)]
        fn as_mut_array(&mut self) -> &mut [u64; 4] {
            bytemuck::cast_mut(&mut self.0)
        }

        #[inline(always)]
        fn step(s: &mut [Self; 4]) -> [u64; 4] {
            // SAFETY: an `Avx2` is made only where AVX2 was detected: its `from_array`
            // is reached only through `Xoshiro4::<Avx2>::detect`, so the CPU has it.
            unsafe { step(s) }
        }
    }

    /// [`super::Portable`]'s step, an AVX2 instruction an operation.
    #[target_feature(enable = "avx2")]
    #[inline]
    fn step(s: &mut [Avx2; 4]) -> [u64; 4] {
        let [Avx2(s0), Avx2(s1), Avx2(s2), Avx2(s3)] = *s;
        let out = _mm256_add_epi64(rotl::<23, 41>(_mm256_add_epi64(s0, s3)), s0);
        let t = _mm256_slli_epi64::<17>(s1);
        let s2 = _mm256_xor_si256(s2, s0);
        let s3 = _mm256_xor_si256(s3, s1);
        let s1 = _mm256_xor_si256(s1, s2);
        let s0 = _mm256_xor_si256(s0, s3);
        let s2 = _mm256_xor_si256(s2, t);
        *s = [Avx2(s0), Avx2(s1), Avx2(s2), Avx2(rotl::<45, 19>(s3))];
        bytemuck::cast(out)
    }

    /// `a` rotated left by `L` bits, lane by lane (`R` = 64 − `L`).
    #[target_feature(enable = "avx2")]
    #[inline]
    fn rotl<const L: i32, const R: i32>(a: __m256i) -> __m256i {
        _mm256_or_si256(_mm256_slli_epi64::<L>(a), _mm256_srli_epi64::<R>(a))
    }
}

impl Xoshiro4 {
    /// The four generators as they are now, lane `l` from `rngs[l]`.
    pub fn new(rngs: &[Xoshiro256PlusPlus; 4]) -> Self {
        Self::of(rngs)
    }
}

#[cfg(target_arch = "x86_64")]
impl Xoshiro4<Avx2> {
    /// [`Xoshiro4::new`] in an AVX2 register, if the CPU has AVX2.
    pub fn detect(rngs: &[Xoshiro256PlusPlus; 4]) -> Option<Self> {
        is_x86_feature_detected!("avx2").then(|| Self::of(rngs))
    }
}

impl<W: Words> Xoshiro4<W> {
    fn of(rngs: &[Xoshiro256PlusPlus; 4]) -> Self {
        let w = rngs.each_ref().map(words);
        Self {
            s: std::array::from_fn(|k| W::from_array([w[0][k], w[1][k], w[2][k], w[3][k]])),
        }
    }

    /// Lane `l`'s generator as it is now.
    pub fn lane(&self, l: usize) -> Xoshiro256PlusPlus {
        let mut seed = [0u8; 32];
        for (chunk, w) in seed.chunks_exact_mut(8).zip(&self.s) {
            chunk.copy_from_slice(&w.as_array()[l].to_le_bytes());
        }
        // `from_seed` takes the state as it is: the all-zero state it remaps is
        // unreachable from any other.
        Xoshiro256PlusPlus::from_seed(seed)
    }

    /// Lane `l`'s generator in place: drawing from it advances lane `l` alone.
    pub fn lane_mut(&mut self, l: usize) -> LaneMut<'_, W> {
        assert!(l < 4, "lane {l} of 4");
        LaneMut { s: &mut self.s, l }
    }

    /// The four generators as they are now.
    pub fn lanes(&self) -> [Xoshiro256PlusPlus; 4] {
        std::array::from_fn(|l| self.lane(l))
    }

    /// The next `u64` of each lane (`next_u64` of its generator).
    #[inline(always)]
    pub fn next_u64x4(&mut self) -> [u64; 4] {
        W::step(&mut self.s)
    }
}

/// One lane of a [`Xoshiro4`] as a generator of its own ([`Xoshiro4::lane_mut`]):
/// rand_xoshiro's `Xoshiro256PlusPlus` step on that lane's words, where they are.
#[derive(Debug)]
pub struct LaneMut<'a, W: Words = Portable> {
    s: &'a mut [W; 4],
    l: usize,
}

impl<W: Words> TryRng for LaneMut<'_, W> {
    type Error = Infallible;

    #[inline]
    fn try_next_u32(&mut self) -> Result<u32, Infallible> {
        // As rand_xoshiro: the upper bits.
        Ok((self.try_next_u64()? >> 32) as u32)
    }

    #[inline]
    fn try_next_u64(&mut self) -> Result<u64, Infallible> {
        let l = self.l;
        let [w0, w1, w2, w3] = &mut *self.s;
        let (s0, s1) = (&mut w0.as_mut_array()[l], &mut w1.as_mut_array()[l]);
        let (s2, s3) = (&mut w2.as_mut_array()[l], &mut w3.as_mut_array()[l]);
        let out = s0.wrapping_add(*s3).rotate_left(23).wrapping_add(*s0);
        let t = *s1 << 17;
        *s2 ^= *s0;
        *s3 ^= *s1;
        *s1 ^= *s2;
        *s0 ^= *s3;
        *s2 ^= t;
        *s3 = s3.rotate_left(45);
        Ok(out)
    }

    fn try_fill_bytes(&mut self, dest: &mut [u8]) -> Result<(), Infallible> {
        fill_bytes_via_next_word(dest, || self.try_next_u64())
    }
}

/// The four state words of `rng`, as `state` writes them (little-endian).
fn words(rng: &Xoshiro256PlusPlus) -> [u64; 4] {
    let b = rng.state();
    std::array::from_fn(|k| u64::from_le_bytes(b[8 * k..8 * k + 8].try_into().expect("8")))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::Rng;

    #[test]
    fn each_lane_is_its_generator_bit_for_bit() {
        let rngs: [Xoshiro256PlusPlus; 4] =
            std::array::from_fn(|l| Xoshiro256PlusPlus::seed_from_u64(l as u64 + 40));
        lanes_are_their_generators(Xoshiro4::new(&rngs), rngs.clone());
        #[cfg(target_arch = "x86_64")]
        {
            let avx2 = Xoshiro4::<Avx2>::detect(&rngs);
            assert_eq!(avx2.is_some(), is_x86_feature_detected!("avx2"));
            if let Some(x) = avx2 {
                lanes_are_their_generators(x, rngs);
            }
        }
    }

    /// `x`, made from `rngs`, draws in columns and lane by lane as each of them.
    fn lanes_are_their_generators<W: Words>(mut x: Xoshiro4<W>, mut rngs: [Xoshiro256PlusPlus; 4]) {
        for k in 0..10_000 {
            let got = x.next_u64x4();
            for (l, rng) in rngs.iter_mut().enumerate() {
                assert_eq!(got[l], rng.next_u64(), "word {k}, lane {l}");
            }
        }
        assert_eq!(x.lanes(), rngs);
        // A lane drawn in place advances as its generator, and that lane alone.
        let before = x.clone();
        let mut bytes = [[0u8; 13]; 2];
        x.lane_mut(3).fill_bytes(&mut bytes[0]);
        rngs[3].fill_bytes(&mut bytes[1]);
        assert_eq!(bytes[0], bytes[1]);
        for _ in 0..1000 {
            assert_eq!(x.lane_mut(3).next_u64(), rngs[3].next_u64());
            assert_eq!(x.lane_mut(3).next_u32(), rngs[3].next_u32());
        }
        assert_eq!(x.lane(3), rngs[3]);
        for l in 0..3 {
            assert_eq!(x.lane(l), before.lane(l));
        }
        // And the four go on in columns from there.
        let got = x.next_u64x4();
        for (l, rng) in rngs.iter_mut().enumerate() {
            assert_eq!(got[l], rng.next_u64(), "lane {l}");
        }
    }
}
