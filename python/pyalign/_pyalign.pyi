"""Type stubs of the native core ``pyalign._pyalign`` (Rust, pyo3).

Kept honest by ``python -m mypy.stubtest pyalign._pyalign``. Units are SI unless a name
says otherwise; "unit" is the unit of the rate data (rad/s for a gyro, m/s² for an
accelerometer).

Errors: an argument of the wrong type raises TypeError, one out of range ValueError, both
naming the parameter; a request that would not fit in the memory available raises
MemoryError before it allocates; domain failures (gimbal lock) raise AlignmentError.
simulate, montecarlo, run_shard and merge_shards stop on Ctrl-C (KeyboardInterrupt).
"""

import os
from typing import Any, Callable, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple, Union, final

import numpy as np
import numpy.typing as npt

_F64 = npt.NDArray[np.float64]
_I64 = npt.NDArray[np.int64]
_ArrayLike = npt.ArrayLike
_Taus = Union[str, Sequence[float], npt.NDArray[Any], None]
_Index = Union[int, str]
_AllanTuple = Tuple[_F64, _F64, _F64, _I64]

__all__ = [
    "AlignmentError",
    "AllanDeviation",
    "adev",
    "allan_deviation",
    "hdev",
    "mdev",
    "oadev",
    "ohdev",
    "tdev",
    "totdev",
    "mtotdev",
    "ttotdev",
    "htotdev",
    "theo1",
    "frequency2phase",
    "phase2frequency",
    "NoiseFit",
    "NoiseModel",
    "colored_noise",
    "identify",
    "identify_from_rate",
    "log_bin",
    "noise",
    "powerlaw_psd_gaussian",
    "slope_readoff",
    "welch",
    "Scenario",
    "Trajectory",
    "merge_shards",
    "montecarlo",
    "run_shard",
    "shard_range",
    "simulate",
    "study",
    "PRESETS",
    "TRACE_EVERY",
    "RUNS_COLUMNS",
    "ARCMIN_PER_RAD",
    "__version__",
]

__version__: str
PRESETS: List[str]
TRACE_EVERY: int
RUNS_COLUMNS: Tuple[str, ...]
ARCMIN_PER_RAD: float

class AlignmentError(Exception):
    """A domain failure of an alignment run (e.g. gimbal lock)."""

# --- Allan family -------------------------------------------------------------------

@final
class AllanDeviation:
    """One deviation curve with its error bars (arrays: one entry per tau)."""

    @property
    def statistic(self) -> str:
        """"adev", "oadev", "mdev", "tdev", "hdev" or "ohdev"."""
    @property
    def taus(self) -> _F64:
        """Averaging times [s]."""
    @property
    def devs(self) -> _F64:
        """Deviations [unit; TDEV: unit·s]."""
    @property
    def errs(self) -> _F64:
        """dev/√n [unit]."""
    @property
    def ns(self) -> _I64:
        """Number of terms (AllanTools' count)."""
    @property
    def edf(self) -> _F64:
        """Equivalent degrees of freedom (Greenhall)."""
    @property
    def ci(self) -> float:
        """Two-sided confidence of dev_low..dev_high (0.6827 unless ci= said otherwise)."""
    @property
    def dev_low(self) -> _F64:
        """Lower end of the chi-squared interval at confidence ci [unit]."""
    @property
    def dev_high(self) -> _F64:
        """Upper end of the chi-squared interval at confidence ci [unit]."""
    @property
    def alpha(self) -> npt.NDArray[np.int32]:
        """Power-law exponent α identified at each tau."""
    def as_tuple(self) -> _AllanTuple:
        """(taus, devs, errs, ns), as AllanTools returns them."""
    def __len__(self) -> int: ...

def allan_deviation(
    data: _ArrayLike,
    rate: float = 1.0,
    data_type: str = "freq",
    taus: _Taus = None,
    statistic: str = "oadev",
    *,
    ci: float = 0.6826894921370859,
) -> AllanDeviation:
    """One Allan-family statistic with edf and chi-squared intervals at confidence ci in (0, 1)."""

def adev(data: _ArrayLike, rate: float = 1.0, data_type: str = "freq", taus: _Taus = None) -> _AllanTuple:
    """Allan deviation (non-overlapping) → (taus [s], devs [unit], errs [unit], ns)."""

def oadev(data: _ArrayLike, rate: float = 1.0, data_type: str = "freq", taus: _Taus = None) -> _AllanTuple:
    """Overlapping Allan deviation → (taus [s], devs [unit], errs [unit], ns)."""

def mdev(data: _ArrayLike, rate: float = 1.0, data_type: str = "freq", taus: _Taus = None) -> _AllanTuple:
    """Modified Allan deviation → (taus [s], devs [unit], errs [unit], ns)."""

def tdev(data: _ArrayLike, rate: float = 1.0, data_type: str = "freq", taus: _Taus = None) -> _AllanTuple:
    """Time deviation → (taus [s], devs [unit·s], errs [unit·s], ns)."""

def hdev(data: _ArrayLike, rate: float = 1.0, data_type: str = "freq", taus: _Taus = None) -> _AllanTuple:
    """Hadamard deviation (non-overlapping) → (taus [s], devs [unit], errs [unit], ns)."""

def ohdev(data: _ArrayLike, rate: float = 1.0, data_type: str = "freq", taus: _Taus = None) -> _AllanTuple:
    """Overlapping Hadamard deviation → (taus [s], devs [unit], errs [unit], ns)."""

def totdev(data: _ArrayLike, rate: float = 1.0, data_type: str = "freq", taus: _Taus = None) -> _AllanTuple:
    """Total deviation → (taus [s], devs [unit], errs [unit], ns)."""

def mtotdev(data: _ArrayLike, rate: float = 1.0, data_type: str = "freq", taus: _Taus = None) -> _AllanTuple:
    """Modified total deviation (no bias correction) → (taus [s], devs [unit], errs [unit], ns)."""

def ttotdev(data: _ArrayLike, rate: float = 1.0, data_type: str = "freq", taus: _Taus = None) -> _AllanTuple:
    """Time total deviation (no bias correction) → (taus [s], devs [unit·s], errs [unit·s], ns)."""

def htotdev(data: _ArrayLike, rate: float = 1.0, data_type: str = "freq", taus: _Taus = None) -> _AllanTuple:
    """Hadamard total deviation (no bias correction) → (taus [s], devs [unit], errs [unit], ns)."""

def theo1(data: _ArrayLike, rate: float = 1.0, data_type: str = "freq", taus: _Taus = None) -> _AllanTuple:
    """Theo1 at even m, tau = m/rate → (taus [s], devs [unit], errs = dev/√(N−m) [unit], ns)."""
def frequency2phase(freqdata: _ArrayLike, rate: float) -> _F64:
    """AllanTools' frequency2phase: N rate samples [unit] → N + 1 phase points [unit·s], mean removed."""

def phase2frequency(phase: _ArrayLike, rate: float) -> _F64:
    """AllanTools' phase2frequency: N phase points [unit·s] → N − 1 rate samples [unit]."""

# --- Noise ---------------------------------------------------------------------------

@final
class NoiseModel:
    """The noise of one sensor channel as IEEE Std 952 terms, in SI."""

    def __new__(
        cls,
        *,
        quantization: float = 0.0,
        random_walk: float = 0.0,
        bias_instability: float = 0.0,
        rate_random_walk: float = 0.0,
        rate_ramp: float = 0.0,
        flicker_angle: float = 0.0,
        gauss_markov: Optional[Sequence[Tuple[float, float]]] = None,
        flicker_low_hz: float = 1e-4,
    ) -> "NoiseModel": ...
    @staticmethod
    def from_color(color: str, h: float, fs: float) -> "NoiseModel":
        """One colour at one-sided level h, for data sampled at fs [Hz]."""
    @staticmethod
    def color_with_allan_deviation(color: str, sigma: float, tau: float, fs: float) -> "NoiseModel":
        """One colour whose Allan deviation at tau [s] is sigma [unit]."""
    @property
    def quantization(self) -> float:
        """Q [unit·s]."""
    @property
    def random_walk(self) -> float:
        """N [unit·√s]."""
    @property
    def bias_instability(self) -> float:
        """B [unit]."""
    @property
    def rate_random_walk(self) -> float:
        """K [unit/√s]."""
    @property
    def rate_ramp(self) -> float:
        """R [unit/s]."""
    @property
    def flicker_angle(self) -> float:
        """h₁ [unit²/Hz²]."""
    @property
    def gauss_markov(self) -> List[Tuple[float, float]]:
        """(sigma [unit], correlation_time [s]) pairs."""
    @property
    def flicker_low_hz(self) -> float:
        """Lower edge of the flicker power laws [Hz]."""
    def allan_variance(self, taus: _ArrayLike, fs: float) -> _F64:
        """Model Allan variance [unit²] at each tau [s]."""
    def psd_one_sided(self, freqs: _ArrayLike, fs: float) -> _F64:
        """Model one-sided PSD [unit²/Hz] at each frequency [Hz]."""
    def is_zero(self) -> bool: ...
    def scaled(self, k: float) -> "NoiseModel": ...
    def to_dict(self) -> Dict[str, Any]: ...
    def __eq__(self, value: object, /) -> bool: ...
    def __ne__(self, value: object, /) -> bool: ...

def colored_noise(
    color: str,
    n: int,
    *,
    h: float = 1.0,
    fs: float = 1.0,
    method: str = "spectral",
    seed: Optional[int] = None,
) -> _F64:
    """n samples [unit] of power-law noise S₁(f) = h f^α at fs [Hz] (MemoryError when they
    would not fit in memory)."""

def powerlaw_psd_gaussian(
    exponent: float,
    size: Union[int, Iterable[int]],
    fmin: float = 0.0,
    random_state: Union[int, np.random.Generator, np.random.RandomState, None] = None,
) -> npt.NDArray[np.float64]:
    """Gaussian noise with PSD ∝ 1/f**exponent, unit variance, shape size (the last axis
    is time): PyPI colorednoise's call and distribution. fmin in [0, 0.5] flattens the PSD
    below it; a numpy Generator or RandomState random_state gives one 64-bit seed."""

def noise(
    model: NoiseModel,
    n: int,
    *,
    fs: float = 1.0,
    method: str = "spectral",
    seed: Optional[int] = None,
) -> _F64:
    """n samples [unit] of a NoiseModel at fs [Hz] (MemoryError when they would not fit in
    memory)."""

def welch(data: _ArrayLike, fs: float = 1.0, nperseg: Optional[int] = None) -> Tuple[_F64, _F64]:
    """One-sided PSD → (freqs [Hz], psd [unit²/Hz]), as scipy.signal.welch."""

def log_bin(freqs: _ArrayLike, psd: _ArrayLike, bins_per_decade: int = 10) -> Tuple[_F64, _F64]:
    """PSD averaged in logarithmic bins → (freqs [Hz], psd [unit²/Hz])."""

@final
class NoiseFit:
    """The five IEEE Std 952 coefficients, each (value, sigma) in SI."""

    @property
    def model(self) -> NoiseModel: ...
    @property
    def q(self) -> Tuple[float, float]:
        """Q [unit·s]."""
    @property
    def n(self) -> Tuple[float, float]:
        """N [unit·√s]."""
    @property
    def b(self) -> Tuple[float, float]:
        """B [unit]."""
    @property
    def k(self) -> Tuple[float, float]:
        """K [unit/√s]."""
    @property
    def r(self) -> Tuple[float, float]:
        """R [unit/s]."""
    @property
    def iterations(self) -> int: ...
    @property
    def taus_used(self) -> int: ...
    @property
    def chi2(self) -> float: ...

def identify(
    curve: Any,
    devs: Optional[_ArrayLike] = None,
    *,
    errs: Optional[_ArrayLike] = None,
    edf: Optional[_ArrayLike] = None,
) -> NoiseFit:
    """Fits Q, N, B, K, R to an ADEV/OADEV curve: an AllanDeviation, an AllanTools
    (taus, devs, errs, ns) tuple, an object with taus and devs (read_stable32's), or taus
    [s] with devs= [unit]; weighted by edf= or errs= (1-σ), or equally when neither."""

def identify_from_rate(data: _ArrayLike, fs: float = 1.0) -> NoiseFit:
    """Identifies Q, N, B, K, R from rate samples [unit] at fs [Hz]."""

def slope_readoff(curve: Any, devs: Optional[_ArrayLike] = None) -> Dict[str, Optional[float]]:
    """IEEE Std 952 graphical read-off: "n", "k", "b" (None where not on the curve), of a
    curve given as identify() takes it."""

# --- Alignment -----------------------------------------------------------------------

@final
class Scenario:
    """A Monte Carlo scenario (immutable; replace() returns a modified copy)."""

    @staticmethod
    def preset(name: str = "paper") -> "Scenario": ...
    @staticmethod
    def from_toml(text: str) -> "Scenario": ...
    @staticmethod
    def from_file(path: Union[str, bytes, "os.PathLike[str]", "os.PathLike[bytes]"]) -> "Scenario":
        """A missing or unreadable file raises OSError; a path with a NUL byte ValueError."""
    def to_toml(self) -> str: ...
    def to_dict(self) -> Dict[str, Any]:
        """The scenario's TOML document as a dict; from_dict reads it back to an equal one."""
    @staticmethod
    def from_dict(d: Mapping[str, Any]) -> "Scenario":
        """As from_toml: unknown keys and bad values raise ValueError naming the key."""
    def set(self, path: str, value: float) -> "Scenario":
        """A copy with the numbers at the dotted path (a study parameter path) set."""
    def with_noise_case(
        self, name: str, gyro: Optional[NoiseModel] = None, accel: Optional[NoiseModel] = None
    ) -> "Scenario":
        """A copy with the noise case `name` of SI models (replaced, or added last)."""
    def __reduce__(self) -> Tuple[Callable[[str], "Scenario"], Tuple[str]]: ...
    def replace(
        self,
        *,
        name: Optional[str] = None,
        seed: Optional[int] = None,
        runs: Optional[int] = None,
        duration_s: Optional[float] = None,
        tolerance_arcmin: Optional[float] = None,
        trace_runs: Optional[int] = None,
        cases: Optional[Sequence[_Index]] = None,
        algorithms: Optional[Sequence[_Index]] = None,
    ) -> "Scenario": ...
    @property
    def name(self) -> str: ...
    @property
    def seed(self) -> int: ...
    @property
    def runs(self) -> int: ...
    @property
    def duration_s(self) -> float:
        """Run length [s]."""
    @property
    def tolerance_arcmin(self) -> float:
        """Settling band ± [arcmin]."""
    @property
    def trace_runs(self) -> int: ...
    @property
    def dt_s(self) -> float:
        """Plant time step [s]."""
    @property
    def steps(self) -> int: ...
    @property
    def case_names(self) -> List[str]: ...
    @property
    def algorithm_names(self) -> List[str]:
        """The algorithms' labels, in order (by default the kind: "two_stage", …)."""
    @property
    def jobs(self) -> int: ...
    def __eq__(self, value: object, /) -> bool: ...
    def __ne__(self, value: object, /) -> bool: ...

@final
class Trajectory:
    """The time series of one alignment run (read-only arrays, one row per sample)."""

    @property
    def t(self) -> _F64:
        """Time [s], shape (N,)."""
    @property
    def error_arcmin(self) -> _F64:
        """(pitch, roll, heading) [arcmin], shape (N, 3)."""
    @property
    def pitch_arcmin(self) -> _F64: ...
    @property
    def roll_arcmin(self) -> _F64: ...
    @property
    def heading_arcmin(self) -> _F64: ...
    @property
    def gyro(self) -> _F64:
        """Gyro outputs [rad/s], shape (N, 3)."""
    @property
    def accel(self) -> _F64:
        """Accelerometer outputs [m/s²], shape (N, 3)."""
    @property
    def gimbal(self) -> _F64:
        """Gimbal angles outer, middle, inner [rad], shape (N, 3)."""
    @property
    def command(self) -> _F64:
        """Rate [rad/s] (servo False) or gimbal angles [rad] (servo True), shape (N, 3)."""
    @property
    def servo(self) -> npt.NDArray[np.bool_]: ...
    @property
    def stage(self) -> npt.NDArray[np.uint8]: ...
    @property
    def iteration(self) -> npt.NDArray[np.uint32]: ...
    @property
    def stage_names(self) -> List[str]: ...
    @property
    def case(self) -> str: ...
    @property
    def algorithm(self) -> str: ...
    @property
    def run(self) -> int: ...
    @property
    def every(self) -> int: ...
    @property
    def metrics(self) -> Dict[str, Optional[float]]:
        """The run's metrics keyed as runs.csv's columns (s, arcmin)."""
    def to_dict(self) -> Dict[str, npt.NDArray[Any]]: ...
    def __len__(self) -> int: ...

def simulate(
    scenario: Scenario,
    case: _Index,
    algorithm: _Index,
    run: int = 0,
    every: int = 1,
) -> Trajectory:
    """One run of one algorithm: job (case, algorithm, run) of the campaign; case and
    algorithm by index or name (an algorithm's name is its label, Scenario.algorithm_names).
    Ctrl-C stops it; a trajectory beyond the memory available raises MemoryError."""

def montecarlo(
    scenario: Scenario,
    threads: Optional[int] = None,
    progress: Optional[Callable[[int], Any]] = None,
) -> Dict[str, Any]:
    """A whole campaign → {"summary", "summary_csv", "tables", "runs", "traces"}; progress
    (a callable) is called with the runs done about every 50 ms and at the end; Ctrl-C
    stops it; a result beyond the memory available raises MemoryError before it starts."""

def study(
    config: str,
    runs: Optional[int] = None,
    seed: Optional[int] = None,
    threads: Optional[int] = None,
) -> Dict[str, Any]:
    """A study file's text (a scenario and a [study] table) run in memory → {"kind",
    "parameters", "requirement", "solution", "points", "budget", "result", "tables"};
    Ctrl-C stops it."""

def run_shard(scenario: Scenario, start: int, stop: int, threads: Optional[int] = None) -> bytes:
    """Jobs start..stop of the campaign → a shard (bytes: JSON lines, picklable); Ctrl-C stops
    it; a shard beyond the memory available raises MemoryError before it starts."""

def merge_shards(
    scenario: Scenario, shards: Iterable[Union[bytes, str, "os.PathLike[str]"]]
) -> Dict[str, Any]:
    """Every shard of a campaign (run_shard's bytes, or the path of a CLI shard folder, its
    runs.sqlite or a saved shard) → exactly what montecarlo(scenario) returns; Ctrl-C stops
    it between shards; a result beyond the memory available raises MemoryError."""

def shard_range(jobs: int, k: int, n: int) -> Tuple[int, int]:
    """(start, stop) of shard k of n (1-based k), as the CLI's --shard k/n."""
