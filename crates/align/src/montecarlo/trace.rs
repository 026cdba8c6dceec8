//! The time series of one run ([`Trace`]), sampled every `every` steps: one row of
//! [`TRACE_COLUMNS`] per sample. That list is the one place the columns are named — the
//! trace CSV files, the journal and Python's `Trajectory` all read it.

use crate::{Algorithm, Command, Measurement};
use nalgebra::Vector3;
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::ops::Range;

/// The columns of a trace row: time, true misalignment, sensor outputs, gimbal readings,
/// the command sent after the sample, whether it is a servo command, the algorithm's
/// stage and iteration.
pub const TRACE_COLUMNS: [&str; 19] = [
    "t_s",
    "pitch_arcmin",
    "roll_arcmin",
    "heading_arcmin",
    "gyro_x",
    "gyro_y",
    "gyro_z",
    "accel_x",
    "accel_y",
    "accel_z",
    "gimbal_outer",
    "gimbal_middle",
    "gimbal_inner",
    "command_x",
    "command_y",
    "command_z",
    "servo",
    "stage",
    "iteration",
];

/// Width of a trace row.
pub const TRACE_WIDTH: usize = TRACE_COLUMNS.len();

/// The columns of [`TRACE_COLUMNS`] grouped by quantity, with their units: a group of three
/// is a vector (x, y, z of the platform frame; pitch, roll, heading; outer, middle, inner).
pub const TRACE_GROUPS: [(&str, Range<usize>); 9] = [
    ("t", 0..1),            // time [s]
    ("error_arcmin", 1..4), // true misalignment [arcmin]
    ("gyro", 4..7),         // gyro outputs [rad/s], NaN at t = 0
    ("accel", 7..10),       // accelerometer outputs [m/s²], NaN at t = 0
    ("gimbal", 10..13),     // gimbal angle readings [rad], NaN at t = 0
    ("command", 13..16),    // a rate [rad/s] or gimbal angles [rad] (servo)
    ("servo", 16..17),      // 1 where the command is a servo command, else 0
    ("stage", 17..18),      // the algorithm's stage index
    ("iteration", 18..19),  // the algorithm's iteration / filter update counter
];

/// The time series of one run, sampled every `every` steps (and at t = 0).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trace {
    /// Record every this many steps (≥ 1).
    pub every: usize,
    rows: Vec<[f64; TRACE_WIDTH]>,
}

impl Trace {
    /// An empty trace recording every `every` steps (0 is taken as 1).
    pub fn every(every: usize) -> Self {
        Self {
            every: every.max(1),
            rows: Vec::new(),
        }
    }

    /// A trace of the given rows.
    pub fn from_rows(every: usize, rows: Vec<[f64; TRACE_WIDTH]>) -> Self {
        Self {
            every: every.max(1),
            rows,
        }
    }

    /// The samples, each a row of [`TRACE_COLUMNS`].
    pub fn rows(&self) -> &[[f64; TRACE_WIDTH]] {
        &self.rows
    }

    /// Column `i` of [`TRACE_COLUMNS`].
    pub fn column(&self, i: usize) -> Vec<f64> {
        self.rows.iter().map(|r| r[i]).collect()
    }

    /// Time of each sample \[s\].
    pub fn t(&self) -> Vec<f64> {
        self.column(0)
    }

    /// True misalignment `[pitch, roll, heading]` of each sample \[arcmin\].
    pub fn error_arcmin(&self) -> Vec<[f64; 3]> {
        self.rows.iter().map(|r| [r[1], r[2], r[3]]).collect()
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.rows.len()
    }

    /// No sample yet.
    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    pub(crate) fn push(
        &mut self,
        t: f64,
        err: [f64; 3],
        m: Option<&Measurement>,
        cmd: &Command,
        alg: &dyn Algorithm,
    ) {
        let nan = Vector3::repeat(f64::NAN);
        let (gyro, accel, gimbal) = m.map_or((nan, nan, nan), |m| (m.gyro, m.accel, m.gimbal()));
        let (c, servo) = match cmd {
            Command::Stabilized { rate } => (rate, 0.0),
            Command::Servo { gimbal } => (gimbal, 1.0),
        };
        let mk = alg.marker();
        self.rows.push([
            t,
            err[0],
            err[1],
            err[2],
            gyro.x,
            gyro.y,
            gyro.z,
            accel.x,
            accel.y,
            accel.z,
            gimbal.x,
            gimbal.y,
            gimbal.z,
            c.x,
            c.y,
            c.z,
            servo,
            f64::from(mk.stage),
            f64::from(mk.iteration),
        ]);
    }
}

/// A trace in the journal: its rows' floats as IEEE-754 bit patterns (exact, NaN included).
#[derive(Serialize, Deserialize)]
struct TraceBits {
    every: usize,
    rows: Vec<Vec<u64>>,
}

/// Serde of `Option<Trace>` through [`TraceBits`] (the journal's `trace` field).
pub(crate) mod bits {
    use super::*;

    pub fn serialize<S: Serializer>(t: &Option<Trace>, s: S) -> Result<S::Ok, S::Error> {
        t.as_ref()
            .map(|t| TraceBits {
                every: t.every,
                rows: t
                    .rows
                    .iter()
                    .map(|r| r.iter().map(|v| v.to_bits()).collect())
                    .collect(),
            })
            .serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<Trace>, D::Error> {
        let Some(b) = Option::<TraceBits>::deserialize(d)? else {
            return Ok(None);
        };
        let rows = b
            .rows
            .into_iter()
            .map(|r| {
                let n = r.len();
                <[u64; TRACE_WIDTH]>::try_from(r)
                    .map(|r| r.map(f64::from_bits))
                    .map_err(|_| {
                        serde::de::Error::custom(format!(
                            "a trace row has {n} values where {TRACE_WIDTH} belong"
                        ))
                    })
            })
            .collect::<Result<_, _>>()?;
        Ok(Some(Trace::from_rows(b.every, rows)))
    }
}
