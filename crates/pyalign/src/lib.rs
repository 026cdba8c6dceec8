//! `pyalign._pyalign`: the pyo3 layer of the Python package `pyalign`.
//!
//! A thin layer over `gyroalign_noise` and `gyroalign_align`: each function copies its
//! arguments out of Python (numpy arrays in), releases the GIL around the Rust work
//! (`Python::detach`), and converts the result back (numpy arrays, dicts, frozen classes).
//! No algorithm lives here.
//!
//! Errors: an argument of the wrong type raises `TypeError`, a bad value `ValueError`, each
//! naming the parameter, its value and what is allowed (the Rust crates' messages; see
//! `args`); a request that would not fit in the memory available, `MemoryError` before
//! anything is allocated (`memory`); domain failures (gimbal lock) raise
//! `pyalign.AlignmentError`. No call raises pyo3's `PanicException` (python/tests/
//! test_fuzz_api.py). The long calls — simulate, montecarlo, study, run_shard, merge_shards — stop
//! on Ctrl-C with `KeyboardInterrupt`. The Python package (`python/pyalign`) re-exports
//! everything and adds plotting; its `_pyalign.pyi` stubs are checked against this module
//! by `python -m mypy.stubtest pyalign._pyalign`.

mod allan;
mod args;
mod error;
mod memory;
mod noise;
mod numpy_init;
mod shard;
mod sim;
mod study;
mod toml_py;

/// Native core of pyalign: noise generation, Allan deviations, PSD, identification,
/// alignment runs, Monte Carlo campaigns and their shards (see the pyalign package for the documented
/// API).
#[pyo3::pymodule]
mod _pyalign {
    use pyo3::prelude::*;

    #[pymodule_export]
    use crate::error::AlignmentError;

    #[pymodule_export]
    use crate::allan::{
        AllanDeviation, adev, allan_deviation, frequency2phase, hdev, htotdev, mdev, mtotdev,
        oadev, ohdev, phase2frequency, tdev, theo1, totdev, ttotdev,
    };

    #[pymodule_export]
    use crate::noise::{
        NoiseFit, NoiseModel, colored_noise, identify, identify_from_rate, log_bin, noise,
        powerlaw_psd_gaussian, slope_readoff, welch,
    };

    #[pymodule_export]
    use crate::sim::{Scenario, Trajectory, montecarlo, simulate};

    #[pymodule_export]
    use crate::shard::{merge_shards, run_shard, shard_range};

    #[pymodule_export]
    use crate::study::study;

    /// Names of the built-in scenarios (Scenario.preset).
    #[pymodule_export]
    const PRESETS: [&str; gyroalign_align::PRESETS.len()] = gyroalign_align::PRESETS;

    /// Plant steps per sample of the trajectories a campaign keeps (montecarlo "traces").
    #[pymodule_export]
    const TRACE_EVERY: usize = gyroalign_align::TRACE_EVERY;

    /// Arcminutes per radian.
    #[pymodule_export]
    const ARCMIN_PER_RAD: f64 = gyroalign_align::ARCMIN_PER_RAD;

    #[pymodule_init]
    fn init(m: &Bound<'_, PyModule>) -> PyResult<()> {
        crate::numpy_init::prepare(m.py())?;
        // The columns of the CLI's runs.csv, in its order (montecarlo "runs" has them all).
        let runs_columns: Vec<&str> = gyroalign_align::run_columns().collect();
        m.add(
            "RUNS_COLUMNS",
            pyo3::types::PyTuple::new(m.py(), runs_columns)?,
        )?;
        m.add("__version__", env!("CARGO_PKG_VERSION"))
    }
}
