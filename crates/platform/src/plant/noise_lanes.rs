//! The draws of four plants of one config made together ([`NoiseLanes`]), their noise
//! streams in columns ([`StreamLanes`]): the lockstep engine's source of noise.

use super::{DrawLanes, LANES, Plant};
use crate::lanes::F4;
use crate::sensor::{NoiseSource, Triad};
use gyroalign_noise::gauss::Normals4;
use gyroalign_noise::stream::StreamLanes;

/// Three standard normals per lane, x, y, z in turn, times `s` (IEEE `×` commutes, so
/// `σ w` and `w σ` alike).
#[inline(always)]
fn scaled_normals<G: Normals4>(s: F4, rngs: &mut G) -> [F4; 3] {
    let w = [rngs.gauss4(), rngs.gauss4(), rngs.gauss4()];
    [w[0] * s, w[1] * s, w[2] * s]
}

/// One triad's noise of four plants, as [`Triad::draw_noise`] draws it.
#[derive(Debug, Clone)]
enum TriadLanes {
    Silent,
    White(F4),
    Streams(Box<[StreamLanes; 3]>),
}

impl TriadLanes {
    fn of(t: [&Triad; LANES]) -> Option<Self> {
        Some(match t.map(Triad::noise_source) {
            [
                NoiseSource::Silent,
                NoiseSource::Silent,
                NoiseSource::Silent,
                NoiseSource::Silent,
            ] => Self::Silent,
            [
                NoiseSource::White(a),
                NoiseSource::White(b),
                NoiseSource::White(c),
                NoiseSource::White(d),
            ] => Self::White(F4([a, b, c, d])),
            [
                NoiseSource::Streams(a),
                NoiseSource::Streams(b),
                NoiseSource::Streams(c),
                NoiseSource::Streams(d),
            ] => {
                let axis = |i: usize| StreamLanes::new([&a[i], &b[i], &c[i], &d[i]]);
                Self::Streams(Box::new([axis(0)?, axis(1)?, axis(2)?]))
            }
            _ => return None,
        })
    }

    /// `Triad::draw_noise` of each lane, by axis: per lane x, y, z in turn, as it draws.
    #[inline(always)]
    fn draw<G: Normals4>(&mut self, rngs: &mut G) -> [F4; 3] {
        match self {
            Self::Silent => [F4::splat(0.0); 3],
            Self::White(c) => scaled_normals(*c, rngs),
            Self::Streams(s) => {
                let [x, y, z] = s.as_mut();
                [x.next(rngs), y.next(rngs), z.next(rngs)]
            }
        }
    }
}

/// The noise of four plants of one config on a static base, drawn together: lane `l`'s
/// draws are bit for bit what [`Plant::draw`] of plant `l` draws from RNG `l`, in the same
/// order (gyro, accelerometer, angle sensors), with the colored streams advanced in
/// columns (`docs/lockstep.md`).
#[derive(Debug, Clone)]
pub struct NoiseLanes {
    gyro: TriadLanes,
    accel: TriadLanes,
    /// The angle sensors' σ by lane, when they are noisy.
    angle: Option<F4>,
}

impl NoiseLanes {
    /// The noise of `plants` as it is now (their streams copied); `None` when a base sways
    /// or the plants' noise differs in its terms (plants of one config never do).
    pub fn new(plants: &[Plant; LANES]) -> Option<Self> {
        if plants.iter().any(|p| !p.sway.is_static()) {
            return None;
        }
        let sigma = plants.each_ref().map(|p| p.angle_sensor.sigma());
        let angle = match sigma.map(|s| s > 0.0) {
            [true, true, true, true] => Some(F4(sigma)),
            [false, false, false, false] => None,
            _ => return None,
        };
        Some(Self {
            gyro: TriadLanes::of(plants.each_ref().map(|p| &p.gyro))?,
            accel: TriadLanes::of(plants.each_ref().map(|p| &p.accel))?,
            angle,
        })
    }

    /// The next step's draws of the four plants, lane `l` from RNG `l` of `rngs`, by axis
    /// (lane `l`'s as [`Plant::draw`] draws them: [`DrawLanes::lane`]).
    #[inline(always)]
    pub fn draw<G: Normals4>(&mut self, rngs: &mut G) -> DrawLanes {
        let gyro = self.gyro.draw(rngs);
        let accel = self.accel.draw(rngs);
        // A `match`, not `map_or` with a closure: that was compiled out of line (without
        // AVX2) and cost a call and a round trip through memory every step.
        let angle = match self.angle {
            Some(s) => scaled_normals(s, rngs),
            None => [F4::splat(0.0); 3],
        };
        DrawLanes { gyro, accel, angle }
    }
}
