//! A synthetic static IMU log generated row by row behind `std::io::Read`: the tests of
//! the IMU-log reader feed it whole logs without ever holding one.
#![allow(dead_code)]

use gyroalign_noise::NoiseModel;
use gyroalign_noise::stream::NoiseStream;
use gyroalign_platform::units::DEG_PER_H;
use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use std::io::Write;

/// Sample rate of the synthetic logs, Hz.
pub const FS: f64 = 100.0;

/// A static log `t, gx, gy, gz, ax, ay, az` at [`FS`]: the gyros in °/h (10 °/h of Earth
/// rate on z), the accelerometers in m/s² (gravity on z), each axis its model's noise
/// from the streaming generators (a true random walk at every length), after a header
/// and a comment. Rows are made as they are read: memory is one row.
pub struct SyntheticLog {
    streams: Vec<NoiseStream>,
    rng: Xoshiro256PlusPlus,
    rows: u64,
    row: u64,
    buf: Vec<u8>,
    pos: usize,
}

impl SyntheticLog {
    /// `rows` samples of `gyro` (SI) on each gyro and `accel` on each accelerometer.
    pub fn new(gyro: &NoiseModel, accel: &NoiseModel, rows: u64, seed: u64) -> Self {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        let streams = (0..6)
            .map(|c| NoiseStream::new(if c < 3 { gyro } else { accel }, FS, &mut rng).unwrap())
            .collect();
        SyntheticLog {
            streams,
            rng,
            rows,
            row: 0,
            buf: b"# a static log\nt,gx,gy,gz,ax,ay,az\n".to_vec(),
            pos: 0,
        }
    }

    fn next_row(&mut self) {
        self.buf.clear();
        self.pos = 0;
        let mut v = [0.0; 6];
        for (x, s) in v.iter_mut().zip(&mut self.streams) {
            *x = s.next(&mut self.rng);
        }
        let _ = writeln!(
            self.buf,
            "{},{},{},{},{},{},{}",
            self.row as f64 / FS,
            v[0] / DEG_PER_H,
            v[1] / DEG_PER_H,
            10.0 + v[2] / DEG_PER_H,
            v[3],
            v[4],
            9.81 + v[5]
        );
        self.row += 1;
    }
}

impl std::io::Read for SyntheticLog {
    fn read(&mut self, out: &mut [u8]) -> std::io::Result<usize> {
        if self.pos == self.buf.len() {
            if self.row == self.rows {
                return Ok(0);
            }
            self.next_row();
        }
        let n = out.len().min(self.buf.len() - self.pos);
        out[..n].copy_from_slice(&self.buf[self.pos..self.pos + n]);
        self.pos += n;
        Ok(n)
    }
}
