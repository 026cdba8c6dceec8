//! Four streams of one model, one Monte Carlo run each, advanced in columns
//! ([`StreamLanes`]): the lockstep engine's noise (`docs/lockstep.md`).

use super::{Flicker, LANES, NoiseStream, Term};
use crate::gauss::Normals4;
use crate::lanes::F4;

/// Four [`NoiseStream`]s with the same terms (four runs of one model, each with its own
/// states) advanced together, every term's coefficients and states in columns.
///
/// Lane `l` draws from RNG `l` (lane `l` of a [`Normals4`]) what stream `l` alone draws,
/// in the same order (term by term, one standard normal each), and each lane evaluates the scalar expressions in
/// their operand order, so its samples are the stream's bit for bit: IEEE `+`, `×` give
/// the same bits in a vector register, and Rust never fuses them.
///
/// ```
/// use gyroalign_noise::{NoiseModel, stream::{NoiseStream, StreamLanes}};
/// use rand::SeedableRng;
/// use rand_xoshiro::Xoshiro256PlusPlus as Rng;
/// let model = NoiseModel { random_walk: 1e-3, bias_instability: 1e-5, ..NoiseModel::none() };
/// let mut rngs: [Rng; 4] = std::array::from_fn(|l| Rng::seed_from_u64(l as u64));
/// let mut alone: Vec<NoiseStream> =
///     rngs.iter_mut().map(|r| NoiseStream::new(&model, 100.0, r).unwrap()).collect();
/// let mut lanes = StreamLanes::new([&alone[0], &alone[1], &alone[2], &alone[3]]).unwrap();
/// let mut again = rngs.clone();
/// let x = lanes.next(&mut rngs);
/// for l in 0..4 {
///     assert_eq!(x.0[l].to_bits(), alone[l].next(&mut again[l]).to_bits());
/// }
/// ```
#[derive(Debug, Clone)]
pub struct StreamLanes {
    terms: Vec<TermLanes>,
}

/// A [`Term`] of four streams in columns.
#[derive(Debug, Clone)]
enum TermLanes {
    White { c: F4 },
    Violet { c: F4, prev: F4 },
    Red { c: F4, y: F4 },
    Flicker(FlickerLanes),
    GaussMarkov { phi: F4, q: F4, x: F4 },
    Ramp { step: F4, y: F4 },
}

/// A [`Flicker`] of four streams: by section (padded as the scalar's), the poles, residues
/// and states of the four lanes.
#[derive(Debug, Clone)]
struct FlickerLanes {
    p: Vec<[F4; LANES]>,
    r: Vec<[F4; LANES]>,
    s: Vec<[F4; LANES]>,
    d: F4,
    c: F4,
}

/// Lane `l` is `f(t[l])`; `None` when a lane's term is not of the variant `f` reads.
fn col(t: &[&Term; LANES], f: impl Fn(&Term) -> Option<f64>) -> Option<F4> {
    Some(F4([f(t[0])?, f(t[1])?, f(t[2])?, f(t[3])?]))
}

/// By section, lane `l` is `v(l)[section]`, grouped in fours as the scalar loop reads them.
fn sections(f: &[&Flicker; LANES], v: impl Fn(&Flicker) -> &[f64]) -> Vec<[F4; LANES]> {
    let by_section: Vec<F4> = (0..v(f[0]).len())
        .map(|i| F4::from_fn(|l| v(f[l])[i]))
        .collect();
    by_section.as_chunks::<LANES>().0.to_vec()
}

impl TermLanes {
    /// The four lanes' terms `t` in columns; `None` unless they are of one variant (and
    /// flicker generators of as many sections).
    fn of(t: [&Term; LANES]) -> Option<Self> {
        Some(match t[0] {
            Term::White { .. } => Self::White {
                c: col(&t, |t| match t {
                    Term::White { c } => Some(*c),
                    _ => None,
                })?,
            },
            Term::Violet { .. } => Self::Violet {
                c: col(&t, |t| match t {
                    Term::Violet { c, .. } => Some(*c),
                    _ => None,
                })?,
                prev: col(&t, |t| match t {
                    Term::Violet { prev, .. } => Some(*prev),
                    _ => None,
                })?,
            },
            Term::Red { .. } => Self::Red {
                c: col(&t, |t| match t {
                    Term::Red { c, .. } => Some(*c),
                    _ => None,
                })?,
                y: col(&t, |t| match t {
                    Term::Red { y, .. } => Some(*y),
                    _ => None,
                })?,
            },
            Term::Flicker(_) => {
                let f = [&t[0], &t[1], &t[2], &t[3]].map(|t| match t {
                    Term::Flicker(f) => Some(f),
                    _ => None,
                });
                let f = [f[0]?, f[1]?, f[2]?, f[3]?];
                if f.iter().any(|g| g.p.len() != f[0].p.len()) {
                    return None;
                }
                Self::Flicker(FlickerLanes {
                    p: sections(&f, |g| &g.p),
                    r: sections(&f, |g| &g.r),
                    s: sections(&f, |g| &g.s),
                    d: F4::from_fn(|l| f[l].d),
                    c: F4::from_fn(|l| f[l].c),
                })
            }
            Term::GaussMarkov { .. } => {
                let parts = |k: usize| {
                    col(&t, |t| match t {
                        Term::GaussMarkov { phi, q, x } => Some([*phi, *q, *x][k]),
                        _ => None,
                    })
                };
                Self::GaussMarkov {
                    phi: parts(0)?,
                    q: parts(1)?,
                    x: parts(2)?,
                }
            }
            Term::Ramp { .. } => {
                let parts = |k: usize| {
                    col(&t, |t| match t {
                        Term::Ramp { step, y } => Some([*step, *y][k]),
                        _ => None,
                    })
                };
                Self::Ramp {
                    step: parts(0)?,
                    y: parts(1)?,
                }
            }
        })
    }

    /// [`Term::next`] of the four lanes.
    #[inline(always)]
    fn next<G: Normals4>(&mut self, rngs: &mut G) -> F4 {
        match self {
            Self::White { c } => *c * rngs.gauss4(),
            Self::Violet { c, prev } => {
                let w = rngs.gauss4();
                let y = *c * (w - *prev);
                *prev = w;
                y
            }
            Self::Red { c, y } => {
                *y = *y + *c * rngs.gauss4();
                *y
            }
            Self::Flicker(f) => f.next(rngs),
            Self::GaussMarkov { phi, q, x } => {
                let out = *x;
                *x = *phi * *x + *q * rngs.gauss4();
                out
            }
            Self::Ramp { step, y } => {
                *y = *y + *step;
                *y
            }
        }
    }
}

impl FlickerLanes {
    /// [`Flicker::next`] of the four lanes: the same four partial sums per lane, added in
    /// the same order (`[f64]::sum` starts from −0, which adds nothing).
    #[inline(always)]
    fn next<G: Normals4>(&mut self, rngs: &mut G) -> F4 {
        let x = rngs.gauss4();
        let mut acc = [F4::splat(0.0); LANES];
        for ((s, p), r) in self.s.iter_mut().zip(&self.p).zip(&self.r) {
            for j in 0..LANES {
                let new = p[j] * s[j] + x;
                acc[j] = acc[j] + r[j] * new;
                s[j] = new;
            }
        }
        self.c * (self.d * x + (((acc[0] + acc[1]) + acc[2]) + acc[3]))
    }
}

impl StreamLanes {
    /// The four streams in columns, their states as they are now; `None` unless they have
    /// the same terms (streams of one model do).
    pub fn new(streams: [&NoiseStream; LANES]) -> Option<Self> {
        let n = streams[0].terms.len();
        if streams.iter().any(|s| s.terms.len() != n) {
            return None;
        }
        let terms = (0..n)
            .map(|i| TermLanes::of(streams.map(|s| &s.terms[i])))
            .collect::<Option<_>>()?;
        Some(Self { terms })
    }

    /// The next sample of each lane, lane `l` drawing from RNG `l` of `rngs`: bit for bit
    /// [`NoiseStream::next`] of stream `l` with that RNG.
    #[inline(always)]
    pub fn next<G: Normals4>(&mut self, rngs: &mut G) -> F4 {
        match self.terms.as_mut_slice() {
            [] => F4::splat(0.0),
            [t] => t.next(rngs),
            // The scalar sum folds from −0, which adds nothing: the first term, then each.
            [first, rest @ ..] => {
                let mut sum = first.next(rngs);
                for t in rest {
                    sum = sum + t.next(rngs);
                }
                sum
            }
        }
    }
}
