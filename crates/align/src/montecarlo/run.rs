//! One alignment run: a plant, an algorithm, the metrics — and optionally the time series.

use super::metrics::{MetricsTracker, RunMetrics};
use super::trace::Trace;
use crate::algorithms::analytic::TrackingLanes;
use crate::algorithms::kalman::KalmanLanes;
use crate::algorithms::optimization::WindowLanes;
use crate::algorithms::two_stage::TwoStageLanes;
use crate::montecarlo::metrics::MetricsLanes;
use crate::{Algorithm, AlignError, Command, Result};
#[cfg(target_arch = "x86_64")]
use gyroalign_noise::xoshiro4::Avx2;
use gyroalign_noise::xoshiro4::{Words, Xoshiro4};
use gyroalign_platform::frames::{rotation_vector, rotation_vector_lanes, same_bits};
use gyroalign_platform::lanes::{F4, M4, Q4, columns3, lane3, scale3};
use gyroalign_platform::{
    DrawLanes, Draws, LANES, Measurement, Mode, NoiseLanes, Plant, PlantLanes, PlatformError,
    ServoLanes, ServoStep,
};
use multiversion::{multiversion, target::match_target};
use nalgebra::{UnitQuaternion, Vector3};
use rand::Rng;
use rand_xoshiro::Xoshiro256PlusPlus;

/// Arcminutes per radian.
pub const ARCMIN_PER_RAD: f64 = 180.0 * 60.0 / std::f64::consts::PI;

/// What one run gives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunOutcome {
    /// Settle times, steady state and final errors per channel.
    pub metrics: RunMetrics,
    /// When the algorithm declared itself aligned, if it did.
    pub aligned_at: Option<f64>,
    /// The algorithm's own final 1-σ `[pitch, roll, heading]` \[arcmin\], if it has one.
    pub reported_sigma_arcmin: Option<[f64; 3]>,
}

/// The true misalignment `[pitch, roll, heading]` \[arcmin\] of `plant` from the orientation
/// `R_U(reference_azimuth)`: `φ = log(C_p^n R_Uᵀ)`.
pub fn error_arcmin(plant: &Plant, reference_azimuth: f64) -> [f64; 3] {
    error_from(plant.attitude(), reference(reference_azimuth).as_ref())
}

/// `R_U(reference_azimuth)ᵀ`, or `None` for a zero azimuth (no product).
#[inline]
fn reference(reference_azimuth: f64) -> Option<UnitQuaternion<f64>> {
    (reference_azimuth != 0.0)
        .then(|| UnitQuaternion::from_axis_angle(&Vector3::z_axis(), -reference_azimuth))
}

/// [`error_arcmin`] of the attitude `q` with the reference rotation made.
#[inline]
fn error_from(mut q: UnitQuaternion<f64>, reference: Option<&UnitQuaternion<f64>>) -> [f64; 3] {
    if let Some(r) = reference {
        q *= r;
    }
    let phi = rotation_vector(&q) * ARCMIN_PER_RAD;
    [phi.x, phi.y, phi.z]
}

/// `R_U(reference_azimuth)ᵀ` ([`reference`]) of the azimuth last asked, made again
/// (its `sin_cos`) only when the azimuth's bits change: for the Kalman filter only while
/// it turns, never for the others.
struct Reference {
    azimuth: u64,
    rotation: Option<UnitQuaternion<f64>>,
}

impl Reference {
    fn new(reference_azimuth: f64) -> Self {
        Self {
            azimuth: reference_azimuth.to_bits(),
            rotation: reference(reference_azimuth),
        }
    }

    /// The reference rotation for `reference_azimuth` (`None`: none to make).
    #[inline(always)]
    fn at(&mut self, reference_azimuth: f64) -> Option<UnitQuaternion<f64>> {
        let azimuth = reference_azimuth.to_bits();
        if azimuth != self.azimuth {
            *self = Self::new(reference_azimuth);
        }
        self.rotation
    }
}

/// [`error_arcmin`] for each step of a run, bit for bit, with the work that repeats kept:
/// the reference rotation ([`Reference`]), and the error, formed again only when the
/// attitude's or the azimuth's bits change (a caged platform at rest on a static base
/// keeps its attitude bit for bit).
struct ErrorCache {
    /// Also serves errors formed elsewhere (in columns); the cache's attitude and error
    /// are then stale, and [`Self::new`] makes it anew before it serves [`Self::error`].
    reference: Reference,
    attitude: UnitQuaternion<f64>,
    error: [f64; 3],
}

impl ErrorCache {
    fn new(q: UnitQuaternion<f64>, reference_azimuth: f64) -> Self {
        let reference = Reference::new(reference_azimuth);
        Self {
            error: error_from(q, reference.rotation.as_ref()),
            reference,
            attitude: q,
        }
    }

    #[inline(always)]
    fn error(&mut self, q: UnitQuaternion<f64>, reference_azimuth: f64) -> [f64; 3] {
        if reference_azimuth.to_bits() == self.reference.azimuth && same_bits(&q, &self.attitude) {
            return self.error;
        }
        let r = self.reference.at(reference_azimuth);
        self.attitude = q;
        self.error = error_from(q, r.as_ref());
        self.error
    }
}

/// `cmd` copied field by field. The algorithms store a returned command's vector in
/// pieces (16 bytes, then 8); a plain move of the whole command loads it back in two
/// 16-byte halves that straddle those stores, which then cannot be forwarded and wait
/// until the stores complete. Field by field the loads match the stores.
#[inline(always)]
fn fresh(cmd: Command) -> Command {
    match cmd {
        Command::Stabilized { rate: v } => Command::Stabilized {
            rate: Vector3::new(v.x, v.y, v.z),
        },
        Command::Servo { gimbal: v } => Command::Servo {
            gimbal: Vector3::new(v.x, v.y, v.z),
        },
    }
}

/// One run in progress, its plant aside: algorithm, metrics, error cache, the command for
/// the next step, trace.
struct Stepper<'a> {
    alg: &'a mut dyn Algorithm,
    metrics: MetricsTracker,
    errors: ErrorCache,
    cmd: Command,
    trace: Option<&'a mut Trace>,
    /// Steps taken, for the trace's sampling (untraced members in columns do not count).
    k: usize,
    /// The algorithm holds its command and nothing is traced: while the plant is quiet,
    /// a step only counts and takes the same error ([`Algorithm::holds`]).
    held: bool,
    /// The algorithm's reference azimuth is always 0 ([`Algorithm::never_turns_reference`]).
    north: bool,
}

impl<'a> Stepper<'a> {
    /// The run at t = 0 on `plant`: the algorithm's first command, the first error sample.
    fn new(
        plant: &Plant,
        alg: &'a mut dyn Algorithm,
        steps: usize,
        tol_arcmin: f64,
        mut trace: Option<&'a mut Trace>,
    ) -> Self {
        // Steady state: the last third of the run (see `metrics`).
        let steady_from = 2.0 / 3.0 * steps as f64 * plant.dt();
        let mut metrics = MetricsTracker::new(tol_arcmin, steady_from);
        let cmd = alg.start();
        let north = alg.never_turns_reference();
        let errors = ErrorCache::new(plant.attitude(), alg.reference_azimuth());
        let e0 = errors.error;
        metrics.push(0.0, e0);
        if let Some(tr) = trace.as_deref_mut() {
            tr.push(0.0, e0, None, &cmd, alg);
        }
        Self {
            alg,
            metrics,
            errors,
            cmd,
            trace,
            k: 0,
            held: false,
            north,
        }
    }

    /// One step with the plant's draws `d`: the plant advances under the command and
    /// returns its measurement, the metrics take the true error, the algorithm answers
    /// with the next command.
    #[inline(always)]
    fn step(&mut self, plant: &mut Plant, d: &Draws) -> Result<()> {
        if self.held
            && let Some(t) = plant.step_idle(&self.cmd)
        {
            // What the full step would do: the attitude, the azimuth, hence the error, and
            // the command are those of the last step.
            self.metrics.push(t, self.errors.error);
            self.k += 1;
            return Ok(());
        }
        let m = plant.step_with(&self.cmd, d)?;
        self.answer(&m, plant.attitude())
    }

    /// The rest of a full step, which measured `m` and left the platform at `attitude`:
    /// the metrics take the true error, the algorithm answers with the next command.
    #[inline(always)]
    fn answer(&mut self, m: &Measurement, attitude: UnitQuaternion<f64>) -> Result<()> {
        let e = self.error(m.t, attitude)?;
        self.metrics.push(m.t, e);
        self.respond(m, e);
        Ok(())
    }

    /// The true error of a full step that ended at `t` with the platform at `attitude`,
    /// or [`AlignError::Diverged`] when it is not finite.
    #[inline(always)]
    fn error(&mut self, t: f64, attitude: UnitQuaternion<f64>) -> Result<[f64; 3]> {
        let e = self.errors.error(attitude, self.alg.reference_azimuth());
        if !e.iter().all(|v| v.is_finite()) {
            return Err(AlignError::Diverged { t_s: t });
        }
        Ok(e)
    }

    /// The rest of [`Self::answer`] once the metrics have the error `e`: the algorithm
    /// answers `m` with the next command, the trace takes its sample.
    #[inline(always)]
    fn respond(&mut self, m: &Measurement, e: [f64; 3]) {
        self.cmd = fresh(self.alg.step(m));
        self.held = self.trace.is_none() && self.alg.holds();
        self.k += 1;
        if let Some(tr) = self.trace.as_deref_mut()
            && self.k.is_multiple_of(tr.every)
        {
            tr.push(m.t, e, Some(m), &self.cmd, self.alg);
        }
    }

    fn finish(self) -> RunOutcome {
        RunOutcome {
            metrics: self.metrics.finish(),
            aligned_at: self.alg.aligned_at(),
            reported_sigma_arcmin: self
                .alg
                .reported_sigma()
                .filter(|s| s.iter().all(|v| v.is_finite()))
                .map(|s| {
                    [
                        s.x * ARCMIN_PER_RAD,
                        s.y * ARCMIN_PER_RAD,
                        s.z * ARCMIN_PER_RAD,
                    ]
                }),
        }
    }
}

/// Runs `alg` on `plant` for `steps` steps with a ±`tol_arcmin` settling band, drawing the
/// plant's noise from `rng`, recording into `trace` if given.
///
/// ```
/// use gyroalign_align::{AlgorithmConfig, Datasheet, Site, Trace, run};
/// use gyroalign_platform::{Plant, PlantConfig};
/// use rand::SeedableRng;
///
/// let pc = PlantConfig::default(); // perfect sensors, the paper's 3°, 2°, 1° errors, 100 Hz
/// let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(1);
/// let mut plant = Plant::new(&pc, &mut rng).unwrap();
/// let sheet = Datasheet::of(&pc, 60.0);
/// let mut alg = AlgorithmConfig::defaults()[2].build(&Site::from_plant(&pc), &sheet).unwrap(); // analytic
/// let mut trace = Trace::every(100); // a sample a second
/// let out = run(&mut plant, alg.as_mut(), 6000, 3.0, &mut rng, Some(&mut trace)).unwrap();
/// let heading = out.metrics.channels[2];
/// assert!(heading.settle_time.unwrap() < 60.0 && heading.final_error.abs() < 0.1); // arcmin
/// assert_eq!(trace.len(), 61);
/// ```
///
/// The loop: the algorithm's first command; then each step the plant advances under the
/// command and returns its measurement, the metrics take the true error, the algorithm
/// answers with the next command. Errors: the plant's (gimbal lock, a non-finite command),
/// and [`crate::AlignError::Diverged`] when the attitude error stops being finite (so
/// that no run ever records a NaN metric).
pub fn run<R: Rng + ?Sized>(
    plant: &mut Plant,
    alg: &mut dyn Algorithm,
    steps: usize,
    tol_arcmin: f64,
    rng: &mut R,
    trace: Option<&mut Trace>,
) -> Result<RunOutcome> {
    run_until(plant, alg, steps, tol_arcmin, rng, trace, &mut || true)
}

/// Steps between two calls of [`run_until`]'s `keep_going` (~5 ms of a run).
pub const KEEP_GOING_EVERY: usize = 4096;

/// [`run`], asking `keep_going` before every [`KEEP_GOING_EVERY`] steps whether to go on (a
/// front end's Ctrl-C check): when it answers `false` the run stops there with
/// [`AlignError::Interrupted`] (0 of 1 runs kept). Otherwise bit for bit [`run`].
pub fn run_until<R: Rng + ?Sized>(
    plant: &mut Plant,
    alg: &mut dyn Algorithm,
    steps: usize,
    tol_arcmin: f64,
    rng: &mut R,
    trace: Option<&mut Trace>,
    keep_going: &mut dyn FnMut() -> bool,
) -> Result<RunOutcome> {
    let mut s = Stepper::new(plant, alg, steps, tol_arcmin, trace);
    let mut done = 0;
    while done < steps {
        if !keep_going() {
            return Err(AlignError::Interrupted { kept: 0, total: 1 });
        }
        let n = (steps - done).min(KEEP_GOING_EVERY);
        for _ in 0..n {
            let d = plant.draw(rng);
            s.step(plant, &d)?;
        }
        done += n;
    }
    Ok(s.finish())
}

/// One member of [`run_together`]: a plant, the algorithm that drives it, its trace.
pub type Member<'a> = (&'a mut Plant, &'a mut dyn Algorithm, Option<&'a mut Trace>);

/// [`run`] of several algorithms on the same sensors and noise, stepped side by side and
/// the noise drawn once: `source` draws each step (from `rng`) for every member. `source`
/// and the members' plants must have been built from the same config and RNG state, with
/// `rng` left where those builds left it; each member's outcome is then bit for bit what
/// [`run`] gives it alone. A member that fails stops; the others go on.
pub fn run_together<R: Rng + ?Sized>(
    source: &mut Plant,
    members: Vec<Member<'_>>,
    steps: usize,
    tol_arcmin: f64,
    rng: &mut R,
) -> Vec<Result<RunOutcome>> {
    // Each member with its failure, if it failed (then it is no longer stepped).
    let mut runs: Vec<(&mut Plant, Stepper<'_>, Option<AlignError>)> = members
        .into_iter()
        .map(|(plant, alg, trace)| {
            let s = Stepper::new(plant, alg, steps, tol_arcmin, trace);
            (plant, s, None)
        })
        .collect();
    for _ in 0..steps {
        let d = source.draw(rng);
        for (plant, s, failure) in runs.iter_mut() {
            if failure.is_none()
                && let Err(e) = s.step(plant, &d)
            {
                *failure = Some(e);
            }
        }
    }
    runs.into_iter()
        .map(|(_, s, failure)| failure.map_or_else(|| Ok(s.finish()), Err))
        .collect()
}

/// One member of [`run_lockstep`]: one algorithm on [`LANES`] runs, for each lane its plant
/// (built as that lane's source was), the algorithm that drives it and its trace.
pub type LaneMember<'a> = [(Plant, &'a mut dyn Algorithm, Option<&'a mut Trace>); LANES];

/// The commands of `runs` by axis, if every `live` run's is a servo command (`servo`) or
/// a stabilized one (`!servo`).
fn commands(runs: &[Stepper<'_>; LANES], live: [bool; LANES], servo: bool) -> Option<[F4; 3]> {
    let mut cmd = [Vector3::zeros(); LANES];
    for l in 0..LANES {
        match (runs[l].cmd, servo) {
            (Command::Servo { gimbal: v }, true) | (Command::Stabilized { rate: v }, false) => {
                cmd[l] = v;
            }
            _ if live[l] => return None,
            _ => {}
        }
    }
    Some(columns3(|l| cmd[l]))
}

/// One step's draws of four runs: by axis, and by lane where they were drawn so (a
/// swaying base: the sway is not in the columns).
struct StepDraws {
    columns: DrawLanes,
    lanes: Option<[Draws; LANES]>,
}

impl StepDraws {
    fn of(d: [Draws; LANES]) -> Self {
        Self {
            columns: DrawLanes::of(&d),
            lanes: Some(d),
        }
    }

    /// Lane `l`'s draws.
    #[inline(always)]
    fn lane(&self, l: usize) -> Draws {
        match &self.lanes {
            Some(d) => d[l],
            None => self.columns.lane(l),
        }
    }
}

/// A member of [`run_lockstep`] in progress: its four runs, and how their plants step.
struct Group<'a> {
    runs: [Stepper<'a>; LANES],
    engine: Engine,
    /// The plants could go in columns when caged ([`ServoLanes::covers`], no trace).
    servo_covered: bool,
}

/// How a [`Group`]'s plants (and, for the two-stage loops and the Kalman filter,
/// algorithms and metrics) step.
enum Engine {
    /// The two-stage loops or the Kalman filter on four untraced runs of a config the
    /// plant's kernel covers: plant, algorithm and metrics in columns; the runs keep what
    /// the outcomes are made of (the algorithms, and the trackers the metrics go back to).
    Algorithm(Box<AlgorithmColumns>),
    /// Four stabilized plants and their metrics in columns, each lane's algorithm on its
    /// own (from the start, while every command is a stabilized one).
    Stabilized(Box<Columns<PlantLanes>>),
    /// Four caged plants and their metrics in columns, each lane's algorithm on its own.
    Servo(Box<Columns<ServoLanes>>),
    /// Any other: each lane its own plant and [`Stepper`], as in [`run_together`].
    Scalar(Box<[Plant; LANES]>),
}

/// Plant, algorithm and metrics of four runs in columns, with the rates commanded for the
/// next step and the reference rotation of the errors.
struct AlgorithmColumns {
    plants: PlantLanes,
    alg: LaneAlgorithm,
    metrics: MetricsLanes,
    rate: [F4; 3],
    reference: Reference,
}

/// The algorithms [`Engine::Algorithm`] steps in columns (in its box, so the sizes of
/// the variants do not matter).
#[allow(clippy::large_enum_variant)]
enum LaneAlgorithm {
    TwoStage(TwoStageLanes),
    Kalman(KalmanLanes),
}

impl LaneAlgorithm {
    /// The algorithms of `runs` in columns, if they are of a kind that goes there and
    /// agree (as four runs of one job group do).
    fn new(runs: &mut [Stepper<'_>; LANES]) -> Option<Self> {
        if let Some(algs) = all(runs.each_mut().map(|s| s.alg.two_stage())) {
            return TwoStageLanes::new(algs).map(Self::TwoStage);
        }
        let algs = all(runs.each_mut().map(|s| s.alg.kalman()))?;
        KalmanLanes::new(algs).map(Self::Kalman)
    }

    /// The reference azimuth of the errors ([`Algorithm::reference_azimuth`]), the same in
    /// every lane.
    #[inline(always)]
    fn reference_azimuth(&self) -> f64 {
        match self {
            Self::TwoStage(_) => 0.0,
            Self::Kalman(k) => k.reference_azimuth(),
        }
    }

    /// Every lane's [`Algorithm::step`] on a step that ended at `t` with the accelerometer
    /// outputs `accel`: the next rates commanded, those of the lanes not `live` not to be
    /// read. `reference`: the error metric's reference rotation of this step and its
    /// azimuth, if one was made (the Kalman filter's next reference).
    #[inline(always)]
    fn step(
        &mut self,
        t: f64,
        accel: &[F4; 3],
        live: [bool; LANES],
        reference: Option<(f64, UnitQuaternion<f64>)>,
    ) -> [F4; 3] {
        match self {
            Self::TwoStage(a) => a.step(t, accel),
            Self::Kalman(k) => k.step(t, accel, live, reference),
        }
    }

    /// Lane `l`'s algorithm written back into `alg`, the run's own.
    fn write_back(&self, l: usize, alg: &mut dyn Algorithm) {
        match self {
            Self::TwoStage(a) => {
                if let Some(one) = alg.two_stage() {
                    *one = a.lane(l);
                }
            }
            Self::Kalman(k) => {
                if let Some(one) = alg.kalman() {
                    *one = k.lane(l);
                }
            }
        }
    }
}

/// Four runs' plants (`P`: [`PlantLanes`] or [`ServoLanes`]) and metrics in columns, with
/// each lane's last error (the sample a step that keeps the attitude takes again).
struct Columns<P> {
    plants: P,
    metrics: MetricsLanes,
    error: [F4; 3],
    /// Caged members only: the algorithms' windows in columns once every lane's can be
    /// ([`Windows`]), and the steps until the engine looks again whether they can.
    windows: Option<Windows>,
    look_in: u32,
    /// Caged members only: the live lanes and their commands once every live lane holds
    /// and the last step was idle ([`step_caged`] then steps the plants idle alone).
    parked: Option<([bool; LANES], [F4; 3])>,
}

/// Steps between two looks of a caged member in columns at whether its algorithms'
/// windows can go in columns (a look asks the four algorithms).
const WINDOWS_LOOK_EVERY: u32 = 128;

/// A caged member's algorithms' windows in columns: the analytic algorithms' once every
/// lane tracks, the optimizations' once every lane has its setpoint. A step adds the
/// lanes' readings to their windows, and says which lanes answer it on their own
/// algorithm ([`Windows::put`], [`Stepper::respond`], [`Windows::take`]).
// Held in a boxed `Columns` and made once a member: the variants' sizes cost nothing.
#[allow(clippy::large_enum_variant)]
enum Windows {
    Analytic(TrackingLanes),
    Optimization(WindowLanes),
}

impl Windows {
    /// The windows of `runs` in columns, if their algorithms' can be.
    fn of(runs: &mut [Stepper<'_>; LANES]) -> Option<Self> {
        if let Some(a) = all(runs.each_mut().map(|s| s.alg.analytic())) {
            return TrackingLanes::new(a).map(Self::Analytic);
        }
        all(runs.each_mut().map(|s| s.alg.optimization()))
            .and_then(WindowLanes::new)
            .map(Self::Optimization)
    }

    /// The step `step` of the `live` lanes (their draws from `d`): the readings added to
    /// the windows of the lanes that only add them; the lanes that answer on their own.
    #[inline(always)]
    fn step(
        &mut self,
        step: &ServoStep,
        plants: &ServoLanes,
        d: &StepDraws,
        live: [bool; LANES],
    ) -> [bool; LANES] {
        match self {
            Self::Analytic(tr) => tr.step(step.t, &step.accel, &step.gyro, live),
            Self::Optimization(w) => {
                let (own, add) = w.due(step.t, live);
                if add.any() {
                    let gimbal = plants.readings(step, add, |l| d.lane(l));
                    w.push(add, step.t, &step.accel, &step.gyro, &gimbal);
                }
                own
            }
        }
    }

    /// Lane `l`'s window written into `alg`, its algorithm.
    fn put(&self, l: usize, alg: &mut dyn Algorithm) {
        match self {
            Self::Analytic(tr) => {
                if let Some(a) = alg.analytic() {
                    tr.put(l, a);
                }
            }
            Self::Optimization(w) => {
                if let Some(a) = alg.optimization() {
                    w.put(l, a);
                }
            }
        }
    }

    /// Lane `l`'s window read back from `alg`, its algorithm, after a step of its own.
    fn take(&mut self, l: usize, alg: &mut dyn Algorithm) {
        match self {
            Self::Analytic(tr) => {
                if let Some(a) = alg.analytic() {
                    tr.take(l, a);
                }
            }
            Self::Optimization(w) => {
                if let Some(a) = alg.optimization() {
                    w.take(l, a);
                }
            }
        }
    }
}

/// The four references if every lane has one.
fn all<T>(a: [Option<&mut T>; LANES]) -> Option<[&T; LANES]> {
    let [a, b, c, d] = a;
    Some([&*a?, &*b?, &*c?, &*d?])
}

impl<P> Columns<P> {
    /// `plants` in columns with the metrics and last errors of `runs`.
    fn new(plants: P, runs: &[Stepper<'_>; LANES]) -> Self {
        Self {
            plants,
            metrics: MetricsLanes::new(runs.each_ref().map(|s| &s.metrics)),
            error: std::array::from_fn(|c| F4::from_fn(|l| runs[l].errors.error[c])),
            windows: None,
            look_in: WINDOWS_LOOK_EVERY,
            parked: None,
        }
    }
}

impl<'a> Group<'a> {
    fn new(member: LaneMember<'a>, steps: usize, tol_arcmin: f64) -> Self {
        let [a, b, c, d] = member;
        let plants = [a.0, b.0, c.0, d.0];
        let mut runs = [(a.1, a.2), (b.1, b.2), (c.1, c.2), (d.1, d.2)]
            .into_iter()
            .zip(&plants)
            .map(|((alg, trace), plant)| Stepper::new(plant, alg, steps, tol_arcmin, trace));
        let mut runs: [Stepper<'a>; LANES] = std::array::from_fn(|_| runs.next().expect("four"));
        let untraced = runs.iter().all(|s| s.trace.is_none());
        let servo_covered = untraced && plants.iter().all(ServoLanes::covers);
        let engine = if !untraced {
            Engine::Scalar(Box::new(plants))
        } else if let Some(c) = Self::algorithm_columns(&plants, &mut runs) {
            Engine::Algorithm(Box::new(c))
        } else if commands(&runs, [true; LANES], false).is_some()
            && let Some(p) = PlantLanes::new(plants.clone())
        {
            Engine::Stabilized(Box::new(Columns::new(p, &runs)))
        } else {
            Engine::Scalar(Box::new(plants))
        };
        Self {
            runs,
            engine,
            servo_covered,
        }
    }

    /// The columns of a member whose algorithms and plants the column engines cover.
    fn algorithm_columns(
        plants: &[Plant; LANES],
        runs: &mut [Stepper<'a>; LANES],
    ) -> Option<AlgorithmColumns> {
        let rate = commands(runs, [true; LANES], false)?;
        let alg = LaneAlgorithm::new(runs)?;
        let plants = PlantLanes::new(plants.clone())?;
        let metrics = MetricsLanes::new(runs.each_ref().map(|s| &s.metrics));
        Some(AlgorithmColumns {
            plants,
            reference: Reference::new(alg.reference_azimuth()),
            alg,
            metrics,
            rate,
        })
    }

    /// Lane by lane, after a step that left every lane live and caged under servo
    /// commands: the plants go in columns ([`ServoLanes`]) if the kernel takes them.
    #[inline(always)]
    fn cage_columns(&mut self) {
        if let Engine::Scalar(plants) = &self.engine
            && plants.iter().all(|p| p.mode() == Mode::Servo)
            && commands(&self.runs, [true; LANES], true).is_some()
        {
            self.enter_servo_columns();
        }
    }

    /// The move of [`Self::cage_columns`], and [`Self::leave_columns`]: cold (once
    /// a caging) and out of line, so that the copies of four plants they make do not
    /// enlarge the stepping functions' stack frames (~30 kB, probed page by page at every
    /// call).
    #[cold]
    #[inline(never)]
    fn enter_servo_columns(&mut self) {
        let Engine::Scalar(plants) = &self.engine else {
            return;
        };
        if let Some(plants) = ServoLanes::new((**plants).clone()) {
            self.engine = Engine::Servo(Box::new(Columns::new(plants, &self.runs)));
        }
    }

    /// Back to lane by lane: the plants out of the columns, the metrics back to the runs.
    #[cold]
    #[inline(never)]
    fn leave_columns(&mut self) {
        self.hand_back_windows();
        let (back, metrics) = match &self.engine {
            Engine::Stabilized(c) => (c.plants.clone().into_plants(), &c.metrics),
            Engine::Servo(c) => (c.plants.clone().into_plants(), &c.metrics),
            Engine::Algorithm(_) | Engine::Scalar(_) => return,
        };
        for (l, run) in self.runs.iter_mut().enumerate() {
            run.metrics = metrics.lane(l);
            // The stabilized columns form the errors themselves (`Reference::at`).
            run.errors = ErrorCache::new(back[l].attitude(), run.alg.reference_azimuth());
        }
        self.engine = Engine::Scalar(Box::new(back));
    }

    /// A caged member in columns: its algorithms' windows in columns if they can be
    /// ([`Windows::of`]). Cold (once every [`WINDOWS_LOOK_EVERY`] steps).
    #[cold]
    #[inline(never)]
    fn look_for_windows(&mut self) {
        let Engine::Servo(c) = &mut self.engine else {
            return;
        };
        c.look_in = WINDOWS_LOOK_EVERY;
        c.windows = Windows::of(&mut self.runs);
    }

    /// The windows in columns, if any, written back into the runs' algorithms.
    fn hand_back_windows(&mut self) {
        let Engine::Servo(c) = &self.engine else {
            return;
        };
        let Some(w) = &c.windows else {
            return;
        };
        for (l, run) in self.runs.iter_mut().enumerate() {
            w.put(l, run.alg);
        }
    }

    /// For a step of plants in columns: the live lanes and their commands, if every live
    /// run's is of the columns' kind (`servo`: caged, else stabilized). `None` when no lane
    /// is live, and when one's command is of the other kind: then the step is taken lane
    /// by lane, out of the columns.
    #[inline(always)]
    fn column_commands(
        &mut self,
        servo: bool,
        d: &StepDraws,
        failures: &mut [Option<AlignError>; LANES],
    ) -> Option<([bool; LANES], [F4; 3])> {
        let live: [bool; LANES] = std::array::from_fn(|l| failures[l].is_none());
        if !live.contains(&true) {
            return None;
        }
        let cmd = commands(&self.runs, live, servo);
        if cmd.is_none() {
            self.leave_columns();
            self.step_scalar(d, failures);
        }
        Some((live, cmd?))
    }

    /// The outcomes, each lane's failure or its run's metrics (from the columns, if there)
    /// and its algorithm's answers.
    fn finish(mut self, failures: [Option<AlignError>; LANES]) -> [Result<RunOutcome>; LANES] {
        self.hand_back_windows();
        let mut runs = self.runs;
        let metrics = match &self.engine {
            Engine::Algorithm(c) => Some(&c.metrics),
            Engine::Stabilized(c) => Some(&c.metrics),
            Engine::Servo(c) => Some(&c.metrics),
            Engine::Scalar(_) => None,
        };
        for (l, s) in runs.iter_mut().enumerate() {
            if let Some(m) = metrics {
                s.metrics = m.lane(l);
            }
            if let Engine::Algorithm(c) = &self.engine {
                c.alg.write_back(l, s.alg);
            }
        }
        let mut failures = failures.into_iter();
        runs.map(|s| {
            failures
                .next()
                .flatten()
                .map_or_else(|| Ok(s.finish()), Err)
        })
    }

    /// One step lane by lane ([`Stepper::step`]); then the plants go in columns if they
    /// can.
    #[inline(never)]
    fn step_scalar(&mut self, d: &StepDraws, failures: &mut [Option<AlignError>; LANES]) {
        let Engine::Scalar(plants) = &mut self.engine else {
            return;
        };
        for l in 0..LANES {
            if failures[l].is_none()
                && let Err(e) = self.runs[l].step(&mut plants[l], &d.lane(l))
            {
                failures[l] = Some(e);
            }
        }
        if self.servo_covered && failures.iter().all(Option::is_none) {
            self.cage_columns();
        }
    }
}

/// One step of the caged plants in columns with the draws `columns` (by axis; `None`:
/// form them from `d`) and `d` (by lane), each live lane's run answering as
/// [`Stepper::step`] would, the metrics taking the errors in columns; back to lane by
/// lane when a run frees its platform. A function of its own, with an AVX2 version as
/// [`run_lockstep`]'s: inlined, it slowed `run_lockstep`'s two-stage columns
/// (`docs/lockstep.md`).
#[multiversion(targets("x86_64+avx2"))]
fn step_caged(group: &mut Group<'_>, d: &StepDraws, failures: &mut [Option<AlignError>; LANES]) {
    // Parked: the lanes that hold keep their commands and no idle step fails, so the
    // live lanes and the commands are those of the last step.
    if let Engine::Servo(c) = &mut group.engine
        && let Some((live, cmd)) = &c.parked
    {
        if c.plants.step_idle(cmd, live.map(|b| !b)) {
            c.metrics.push(c.plants.time(), &c.error, M4::of(*live));
            return;
        }
        c.parked = None;
    }
    let Some((mut live, cmd)) = group.column_commands(true, d, failures) else {
        return;
    };
    let Engine::Servo(c) = &mut group.engine else {
        return;
    };
    let dead = live.map(|b| !b);
    if (0..LANES).all(|l| !live[l] || group.runs[l].held) && c.plants.step_idle(&cmd, dead) {
        c.metrics.push(c.plants.time(), &c.error, M4::of(live));
        c.parked = Some((live, cmd));
        return;
    }
    let still = c.plants.still();
    let step = c.plants.step(&cmd, &d.columns);
    let rotated = rotated(&mut group.runs, c.plants.attitude(), live);
    let failure = |l| c.plants.failure(l);
    let e = lane_errors(&rotated, step.ok, step.t, failure, &mut live, failures);
    // The windows in columns, the lanes that answer on their own.
    let own = c
        .windows
        .as_mut()
        .map(|w| w.step(&step, &c.plants, d, live));
    for l in (0..LANES).filter(|&l| live[l]) {
        let run = &mut group.runs[l];
        // An idle step of a lane keeps its last error (the same, bit for bit).
        if run.held && still[l] && step.kept[l] {
            continue;
        }
        let e = lane3(&e, l);
        for (col, e) in c.error.iter_mut().zip(e.iter()) {
            col.0[l] = *e;
        }
        // The measurement formed in each arm that reads it: a closure called from two
        // arms was compiled out of line (without AVX2).
        match (own, &mut c.windows) {
            (Some(own), _) if !own[l] => {}
            (Some(_), Some(w)) => {
                // The lane's own step, from its window and back.
                w.put(l, run.alg);
                let m = c.plants.measurement(&step, l, &d.lane(l));
                run.respond(&m, [e.x, e.y, e.z]);
                w.take(l, run.alg);
            }
            _ => run.respond(&c.plants.measurement(&step, l, &d.lane(l)), [e.x, e.y, e.z]),
        }
    }
    c.metrics.push(step.t, &c.error, M4::of(live));
    if c.windows.is_none() {
        c.look_in -= 1;
        if c.look_in == 0 {
            group.look_for_windows();
        }
    }
}

/// One step of the stabilized plants in columns, as [`step_caged`] of the caged ones:
/// each live lane's run answering as [`Stepper::step`] would (a stabilized plant never
/// idles), the metrics taking the errors in columns; back to lane by lane when a run
/// commands its servo.
#[multiversion(targets("x86_64+avx2"))]
fn step_stabilized(
    group: &mut Group<'_>,
    d: &StepDraws,
    failures: &mut [Option<AlignError>; LANES],
) {
    let Some((mut live, rate)) = group.column_commands(false, d, failures) else {
        return;
    };
    let Engine::Stabilized(c) = &mut group.engine else {
        return;
    };
    let step = c.plants.step(&rate, &d.columns);
    let rotated = rotated(&mut group.runs, c.plants.attitude(), live);
    let failure = |l| c.plants.failure(l);
    c.error = lane_errors(&rotated, step.ok, step.t, failure, &mut live, failures);
    for l in (0..LANES).filter(|&l| live[l]) {
        let m = c.plants.measurement(&step, l, &d.lane(l));
        let e = lane3(&c.error, l);
        group.runs[l].respond(&m, [e.x, e.y, e.z]);
    }
    c.metrics.push(step.t, &c.error, M4::of(live));
}

/// The attitudes `q` of the `live` lanes of `runs` times their reference rotations, as
/// `error_arcmin` forms them: `C_p^n R_Uᵀ`, the product made in the lanes whose reference
/// azimuth is not zero (each lane's [`Reference`] keeps its `sin_cos`).
#[inline(always)]
fn rotated(runs: &mut [Stepper<'_>; LANES], q: &Q4, live: [bool; LANES]) -> Q4 {
    let mut rotate = [false; LANES];
    let mut r = [UnitQuaternion::identity(); LANES];
    for (l, run) in runs.iter_mut().enumerate() {
        if !live[l] || run.north {
            continue;
        }
        if let Some(x) = run.errors.reference.at(run.alg.reference_azimuth()) {
            (rotate[l], r[l]) = (true, x);
        }
    }
    if !rotate.contains(&true) {
        return *q;
    }
    let (p, m) = (*q * Q4::gather(r.each_ref()), M4::of(rotate));
    Q4 {
        w: m.pick(p.w, q.w),
        x: m.pick(p.x, q.x),
        y: m.pick(p.y, q.y),
        z: m.pick(p.z, q.z),
    }
}

/// The true errors \[arcmin\] of four lanes whose platforms, the reference product made,
/// are `rotated`, by axis, after a step that ended at `t` and succeeded in the lanes `ok`;
/// a `live` lane whose step failed (`failure` says why) or whose error is not finite fails
/// (`failures`, and no longer `live`) as [`Stepper::answer`] fails it.
#[inline(always)]
fn lane_errors(
    rotated: &Q4,
    ok: [bool; LANES],
    t: f64,
    mut failure: impl FnMut(usize) -> Option<PlatformError>,
    live: &mut [bool; LANES],
    failures: &mut [Option<AlignError>; LANES],
) -> [F4; 3] {
    let e = scale3(&rotation_vector_lanes(rotated), F4::splat(ARCMIN_PER_RAD));
    // x · 0 is ±0 exactly when x is finite: the lanes to look at one by one.
    let zero = e[0] * F4::splat(0.0) + e[1] * F4::splat(0.0) + e[2] * F4::splat(0.0);
    let finite = zero.abs().lt_mask(F4::splat(1.0));
    let fine = ok == [true; LANES] && finite.all();
    for l in (0..LANES).filter(|_| !fine) {
        if !live[l] {
            continue;
        }
        if !ok[l] {
            failures[l] = failure(l).map(AlignError::from);
            live[l] = false;
        } else if !lane3(&e, l).iter().all(|v| v.is_finite()) {
            failures[l] = Some(AlignError::Diverged { t_s: t });
            live[l] = false;
        }
    }
    e
}

/// One step of `group` by its engine, with the draws `d`.
#[inline(always)]
fn step_group(group: &mut Group<'_>, d: &StepDraws, failures: &mut [Option<AlignError>; LANES]) {
    let c = match &mut group.engine {
        Engine::Scalar(_) => return group.step_scalar(d, failures),
        Engine::Stabilized(_) => return step_stabilized(group, d, failures),
        Engine::Servo(_) => return step_caged(group, d, failures),
        Engine::Algorithm(c) => c.as_mut(),
    };
    let mut live: [bool; LANES] = std::array::from_fn(|l| failures[l].is_none());
    if !live.contains(&true) {
        return;
    }
    let step = c.plants.step(&c.rate, &d.columns);
    // The errors as `error_arcmin` forms them, the reference product made unless the
    // lanes' shared azimuth is zero.
    let mut q = *c.plants.attitude();
    let azimuth = c.alg.reference_azimuth();
    let reference = c.reference.at(azimuth);
    if let Some(r) = &reference {
        q = q * Q4::splat(r);
    }
    let failure = |l| c.plants.failure(l);
    let e = lane_errors(&q, step.ok, step.t, failure, &mut live, failures);
    c.metrics.push(step.t, &e, M4::of(live));
    c.rate = c
        .alg
        .step(step.t, &step.accel, live, reference.map(|r| (azimuth, r)));
}

/// [`run_together`] of [`LANES`] runs at once (Monte Carlo runs of one case: lane `l` the
/// run whose plant is `sources[l]` and whose RNG is `rngs[l]`): each lane's outcome is bit
/// for bit what [`run`] gives that run alone. A member of two-stage or Kalman runs is
/// stepped in columns (plant, algorithm, error and metrics four lanes at a time:
/// [`PlantLanes`], [`TwoStageLanes`] or [`KalmanLanes`], [`rotation_vector_lanes`]);
/// another member has its plants, errors
/// and metrics in columns while they are stabilized from the start ([`PlantLanes`]) or
/// caged ([`ServoLanes`]), its algorithms lane by lane; the others (traced, or plants the
/// kernels do not cover) lane by lane. A lane that fails stops; the others go on. On a
/// static base the four RNGs draw in columns ([`Xoshiro4`], their words in an AVX2
/// register where the CPU has it) and are given back as they end. Outcomes by member,
/// then lane.
#[multiversion(targets("x86_64+avx2"))]
pub fn run_lockstep(
    sources: &mut [Plant; LANES],
    members: Vec<LaneMember<'_>>,
    steps: usize,
    tol_arcmin: f64,
    rngs: &mut [Xoshiro256PlusPlus; LANES],
) -> Vec<[Result<RunOutcome>; LANES]> {
    let mut groups: Vec<(Group<'_>, [Option<AlignError>; LANES])> = members
        .into_iter()
        .map(|m| (Group::new(m, steps, tol_arcmin), Default::default()))
        .collect();
    match NoiseLanes::new(sources) {
        Some(mut noise) => {
            // The four generators in columns, drawn from together, and given back after;
            // their words in an AVX2 register in the AVX2 version.
            match_target! {
                "x86_64+avx2" => {
                    *rngs = match Xoshiro4::<Avx2>::detect(rngs) {
                        Some(g) => step_columns(&mut noise, g, &mut groups, steps),
                        None => step_columns(&mut noise, Xoshiro4::new(rngs), &mut groups, steps),
                    };
                }
                _ => {
                    *rngs = step_columns(&mut noise, Xoshiro4::new(rngs), &mut groups, steps);
                }
            }
        }
        None => {
            for _ in 0..steps {
                let [s0, s1, s2, s3] = sources.each_mut();
                let [r0, r1, r2, r3] = rngs.each_mut();
                let d = StepDraws::of([s0.draw(r0), s1.draw(r1), s2.draw(r2), s3.draw(r3)]);
                for (group, failures) in groups.iter_mut() {
                    step_group(group, &d, failures);
                }
            }
        }
    }
    groups
        .into_iter()
        .map(|(group, failures)| group.finish(failures))
        .collect()
}

/// `steps` steps of `groups` with the draws of `noise` from the four generators in
/// columns `g`; the generators as they end.
#[inline(always)]
fn step_columns<W: Words>(
    noise: &mut NoiseLanes,
    mut g: Xoshiro4<W>,
    groups: &mut [(Group<'_>, [Option<AlignError>; LANES])],
    steps: usize,
) -> [Xoshiro256PlusPlus; LANES] {
    for _ in 0..steps {
        let d = StepDraws {
            columns: noise.draw(&mut g),
            lanes: None,
        };
        for (group, failures) in groups.iter_mut() {
            step_group(group, &d, failures);
        }
    }
    g.lanes()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Algorithm, Marker, Measurement};
    use gyroalign_platform::PlantConfig;
    use rand::SeedableRng;

    /// The engine's kind.
    fn engine_kind(g: &Group<'_>) -> &'static str {
        match &g.engine {
            Engine::Algorithm(c) => match c.alg {
                LaneAlgorithm::TwoStage(_) => "two-stage",
                LaneAlgorithm::Kalman(_) => "kalman",
            },
            Engine::Stabilized(_) => "stabilized",
            Engine::Servo(c) => match c.windows {
                Some(Windows::Analytic(_)) => "tracking",
                Some(Windows::Optimization(_)) => "windows",
                None => "servo",
            },
            Engine::Scalar(_) => "scalar",
        }
    }

    /// The paper's plant, its site and its datasheet (for 60 s).
    fn paper_plant() -> (PlantConfig, crate::Site, crate::Datasheet) {
        let pc = crate::montecarlo::scenario::paper().plant;
        let (site, sheet) = site_sheet(&pc);
        (pc, site, sheet)
    }

    /// The site of `pc` and its datasheet (for 60 s).
    fn site_sheet(pc: &PlantConfig) -> (crate::Site, crate::Datasheet) {
        (crate::Site::from_plant(pc), crate::Datasheet::of(pc, 60.0))
    }

    /// Builds default algorithm `kind` for `pc` (its site, its datasheet) at each call.
    fn default_algorithm(pc: &PlantConfig, kind: usize) -> impl Fn() -> crate::BoxedAlgorithm {
        let (site, sheet) = site_sheet(pc);
        move || {
            crate::AlgorithmConfig::defaults()[kind]
                .build(&site, &sheet)
                .unwrap()
        }
    }

    /// Lane `l`'s RNG of the four runs seeded from `seed`.
    fn seeded(seed: u64, l: usize) -> rand_xoshiro::Xoshiro256PlusPlus {
        rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(seed + l as u64)
    }

    /// Four runs of `pc`, lane `l`'s plant built from [`seeded`]`(seed, l)`, and the RNGs
    /// where the builds leave them.
    fn seeded_plants(
        pc: &PlantConfig,
        seed: u64,
    ) -> ([rand_xoshiro::Xoshiro256PlusPlus; LANES], [Plant; LANES]) {
        let mut rngs: [_; LANES] = std::array::from_fn(|l| seeded(seed, l));
        let plants = std::array::from_fn(|l| Plant::new(pc, &mut rngs[l]).unwrap());
        (rngs, plants)
    }

    /// The member of the four runs `sources` (copies of them) with the algorithms `algs`,
    /// untraced.
    fn lane_member<'a>(
        sources: &[Plant; LANES],
        algs: &'a mut [crate::BoxedAlgorithm; LANES],
    ) -> LaneMember<'a> {
        let mut plants = sources.clone().into_iter();
        let mut lanes = algs.iter_mut();
        std::array::from_fn(|_| {
            let alg = lanes.next().unwrap().as_mut() as &mut dyn Algorithm;
            (plants.next().unwrap(), alg, None)
        })
    }

    #[test]
    fn an_algorithm_that_never_turns_its_reference_keeps_it_at_zero() {
        // The lockstep engine skips `reference_azimuth` for an algorithm that says it
        // never turns its reference: the four kinds as they come, at every step of 40 s;
        // the two-position and carousel filters, which turn it, must not say so.
        let (pc, site, sheet) = paper_plant();
        let turning = |two_position, carousel_rate_deg_per_s| {
            crate::AlgorithmConfig::Kalman(crate::KalmanConfig {
                two_position,
                turn_at_s: 20.0,
                carousel_rate_deg_per_s,
                ..Default::default()
            })
        };
        let mut configs = crate::AlgorithmConfig::defaults().to_vec();
        configs.extend([turning(true, 0.0), turning(false, 6.0)]);
        for (i, cfg) in configs.iter().enumerate() {
            let mut alg = cfg.build(&site, &sheet).unwrap();
            let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(i as u64);
            let mut plant = Plant::new(&pc, &mut rng).unwrap();
            let mut cmd = alg.start();
            let mut turned = false;
            for _ in 0..4000 {
                let m = plant.step(&cmd, &mut rng).unwrap();
                cmd = alg.step(&m);
                turned |= alg.reference_azimuth() != 0.0;
            }
            assert_eq!(alg.never_turns_reference(), i < 4, "{}", cfg.name());
            assert_eq!(turned, i >= 4, "{}", cfg.name());
        }
    }

    #[test]
    fn members_go_in_columns_where_the_kernels_cover_them() {
        // The members `run_lockstep` makes, at the start and after two steps: the two-stage
        // loops in columns on the paper's plant; the optimization's and the analytic
        // algorithm's plants in stabilized columns until their second step has caged them
        // (the first holds them), then in servo columns; the Kalman filter in columns with
        // its plants; all lane by lane when a lane is traced, and when the plant has a
        // stabilization lag.
        let member = |pc: &PlantConfig, kind: usize, traced: bool| {
            let make = default_algorithm(pc, kind);
            let mut algs: Vec<crate::BoxedAlgorithm> = (0..LANES).map(|_| make()).collect();
            let mut traces: Vec<Trace> = (0..LANES).map(|_| Trace::every(100)).collect();
            let mut rngs: [_; LANES] =
                std::array::from_fn(|l| rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(l as u64));
            let mut sources: [Plant; LANES] =
                std::array::from_fn(|l| Plant::new(pc, &mut rngs[l]).unwrap());
            let mut lanes = algs.iter_mut().zip(traces.iter_mut()).zip(sources.clone());
            let m: LaneMember<'_> = std::array::from_fn(|_| {
                let ((alg, trace), plant) = lanes.next().unwrap();
                (
                    plant,
                    alg.as_mut() as &mut dyn Algorithm,
                    traced.then_some(trace),
                )
            });
            let mut g = Group::new(m, 100, 3.0);
            let start = engine_kind(&g);
            let mut failures = Default::default();
            for _ in 0..2 {
                let d: [Draws; LANES] = std::array::from_fn(|l| sources[l].draw(&mut rngs[l]));
                step_group(&mut g, &StepDraws::of(d), &mut failures);
            }
            assert!(failures.iter().all(Option::is_none));
            (start, engine_kind(&g))
        };
        let paper = crate::montecarlo::scenario::paper().plant;
        assert_eq!(member(&paper, 0, false), ("two-stage", "two-stage"));
        assert_eq!(member(&paper, 1, false), ("stabilized", "servo"));
        assert_eq!(member(&paper, 2, false), ("stabilized", "servo"));
        assert_eq!(member(&paper, 3, false), ("kalman", "kalman"));
        for kind in 0..4 {
            assert_eq!(member(&paper, kind, true), ("scalar", "scalar"), "{kind}");
        }
        let lagged = PlantConfig {
            stabilization_lag_s: 0.05,
            ..paper
        };
        assert_eq!(member(&lagged, 0, false), ("scalar", "scalar"));
        assert_eq!(member(&lagged, 3, false), ("scalar", "scalar"));
    }

    #[test]
    fn run_lockstep_gives_the_generators_back_where_the_runs_alone_leave_theirs() {
        // The paper's pink case, on a static base: the four RNGs draw in columns (the
        // streams' too); after 300 steps each is where its run alone leaves it, and the
        // outcomes are the runs alone.
        let pc = crate::montecarlo::scenario::paper().plant_for_case(2);
        let make = default_algorithm(&pc, 0);
        let (mut rngs, mut sources) = seeded_plants(&pc, 7);
        assert!(NoiseLanes::new(&sources).is_some());
        let mut algs: [crate::BoxedAlgorithm; LANES] = std::array::from_fn(|_| make());
        let member = lane_member(&sources, &mut algs);
        let out = run_lockstep(&mut sources, vec![member], 300, 3.0, &mut rngs);
        for (l, got) in out[0].iter().enumerate() {
            let mut r = seeded(7, l);
            let mut plant = Plant::new(&pc, &mut r).unwrap();
            let alone = run(&mut plant, make().as_mut(), 300, 3.0, &mut r, None);
            assert_eq!(format!("{got:?}"), format!("{alone:?}"), "lane {l}");
            assert_eq!(rngs[l], r, "lane {l}");
        }
    }

    /// Cages the platform at its second step and turns its inner gimbal, frees it at
    /// step 1650, cages it again at step 1750 where it then is, and from step 1800 holds it
    /// there (and says so).
    #[derive(Clone, Default)]
    struct CageFreeCage {
        k: usize,
        hold: Option<Vector3<f64>>,
    }
    impl Algorithm for CageFreeCage {
        fn stages(&self) -> &'static [&'static str] {
            &["caged"]
        }
        fn start(&mut self) -> Command {
            Command::Stabilized {
                rate: Vector3::zeros(),
            }
        }
        fn step(&mut self, m: &Measurement) -> Command {
            self.k += 1;
            if (1650..1750).contains(&self.k) {
                self.hold = None;
                return self.start();
            }
            let hold = *self.hold.get_or_insert_with(|| m.gimbal());
            let turn = if self.k < 1800 {
                1e-4 * (self.k % 100) as f64
            } else {
                0.0
            };
            Command::Servo {
                gimbal: hold + Vector3::new(0.0, 0.0, turn),
            }
        }
        fn marker(&self) -> Marker {
            Marker::default()
        }
        fn holds(&self) -> bool {
            self.k >= 1800
        }
    }

    /// Four runs of `pc` (seeds 3–6) with the algorithms `make` builds, as one member
    /// stepped by hand for `steps` steps: the engine's kind after each step in `at`, and
    /// how many runs failed. Every outcome, failures included, must be that of the run
    /// alone, bit for bit.
    fn by_hand(
        pc: &PlantConfig,
        make: &dyn Fn() -> crate::BoxedAlgorithm,
        steps: usize,
        at: &[usize],
    ) -> (Vec<&'static str>, usize) {
        let (mut rngs, mut sources) = seeded_plants(pc, 3);
        let mut algs: [crate::BoxedAlgorithm; LANES] = std::array::from_fn(|_| make());
        let mut g = Group::new(lane_member(&sources, &mut algs), steps, 3.0);
        let mut failures = Default::default();
        let mut kinds = vec![];
        for k in 0..steps {
            let d: [Draws; LANES] = std::array::from_fn(|l| sources[l].draw(&mut rngs[l]));
            step_group(&mut g, &StepDraws::of(d), &mut failures);
            if at.contains(&k) {
                kinds.push(engine_kind(&g));
            }
        }
        let failed = failures.iter().filter(|f| f.is_some()).count();
        let together = g.finish(failures).map(|r| format!("{r:?}"));
        for (l, got) in together.iter().enumerate() {
            let mut r = seeded(3, l);
            let mut plant = Plant::new(pc, &mut r).unwrap();
            let alone = run(&mut plant, make().as_mut(), steps, 3.0, &mut r, None);
            assert_eq!(*got, format!("{alone:?}"), "lane {l}");
        }
        (kinds, failed)
    }

    #[test]
    fn caged_members_leave_and_return_to_the_servo_columns_bit_for_bit() {
        // Four noisy runs of `CageFreeCage`: in stabilized columns for their first step,
        // in servo columns while caged, lane by lane while free.
        // Aligned from the start: the errors stay in the band, so that the steady state
        // (from step 1600) counts every step's sample, idle or not, in the columns before
        // the freeing at 1650 and after the caging at 1750.
        let mut pc = PlantConfig {
            initial_misalignment_deg: Default::default(),
            ..PlantConfig::default()
        };
        pc.gyro.noise.arw_deg_per_sqrt_h = 1e-3;
        pc.accel.noise.vrw_m_per_s_per_sqrt_h = 1e-4;
        pc.gimbal.angle_sensor.noise_arcsec = 1.0;
        let make = || Box::new(CageFreeCage::default()) as crate::BoxedAlgorithm;
        // Caged, free, caged again, held, held with the servo settled (idle steps).
        let kinds = by_hand(&pc, &make, 2400, &[0, 50, 1700, 1760, 1850, 2350]);
        let want = ["stabilized", "servo", "scalar", "servo", "servo", "servo"];
        assert_eq!(kinds, (want.to_vec(), 0));
    }

    #[test]
    fn a_kalman_member_turns_in_columns_bit_for_bit() {
        // The two-position Kalman filter on the paper's plant for 330 s: its platform turns
        // from 300 to 318 s (the reference azimuth changing every step of the turn, then
        // π), filter, plant and metrics in columns throughout.
        let (pc, site, sheet) = paper_plant();
        let cfg = crate::AlgorithmConfig::Kalman(crate::KalmanConfig {
            two_position: true,
            ..Default::default()
        });
        let make = || cfg.build(&site, &sheet).unwrap();
        let kinds = by_hand(&pc, &make, 33_000, &[0, 29_999, 30_500, 32_999]);
        assert_eq!(kinds, (vec!["kalman"; 4], 0));
    }

    #[test]
    fn tracking_analytic_members_keep_their_windows_in_columns_bit_for_bit() {
        // The analytic algorithm on noisy sensors for 120 s: caged at its second step,
        // tracking from 50 s (its windows in columns from the next look), solving at 23,
        // 26.5, 30.4 … s of averaging (from 73 s on), each solve a lane's own step.
        let mut pc = crate::montecarlo::scenario::paper().plant;
        pc.gyro.noise.arw_deg_per_sqrt_h = 1e-3;
        pc.accel.noise.vrw_m_per_s_per_sqrt_h = 1e-4;
        pc.gimbal.angle_sensor.noise_arcsec = 1.0;
        let make = default_algorithm(&pc, 2);
        let kinds = by_hand(&pc, &make, 12_000, &[0, 4_990, 5_200, 11_999]);
        let want = ["stabilized", "servo", "tracking", "tracking"];
        assert_eq!(kinds, (want.to_vec(), 0));
    }

    #[test]
    fn optimization_members_keep_their_windows_in_columns_bit_for_bit() {
        use crate::JacobianForm;
        // The paper's optimization on noisy sensors for 200 s: caged at its second step,
        // its schedules and windows in columns from the first look (step 129), each end
        // of a settling (2 s) or a window (9 s) a lane's own step, aligned (held, the
        // member parked) at ~86 s. With ideal angle sensors the readings are the
        // columns' true angles; with noisy ones each lane's own.
        let mut pc = crate::montecarlo::scenario::paper().plant;
        pc.gyro.noise.arw_deg_per_sqrt_h = 1e-5;
        pc.accel.noise.vrw_m_per_s_per_sqrt_h = 1e-4;
        let want = ["stabilized", "servo", "windows", "windows"];
        let at = [0, 50, 1_000, 19_999];
        // The angles-and-rates Jacobian reads the windows' first readings too (it does not
        // stop by 200 s with noisy angle sensors).
        let cases = [
            (0.0, JacobianForm::Angles),
            (1.0, JacobianForm::Angles),
            (1.0, JacobianForm::AnglesRates),
        ];
        for (angle_noise_arcsec, jacobian) in cases {
            pc.gimbal.angle_sensor.noise_arcsec = angle_noise_arcsec;
            let (site, sheet) = site_sheet(&pc);
            let cfg = crate::AlgorithmConfig::Optimization(crate::OptimizationConfig {
                criterion: crate::algorithms::optimization::Criterion::Paper,
                jacobian,
                ..Default::default()
            });
            let make = || cfg.build(&site, &sheet).unwrap();
            assert_eq!(by_hand(&pc, &make, 20_000, &at), (want.to_vec(), 0));
            let mut r = seeded(3, 0);
            let mut plant = Plant::new(&pc, &mut r).unwrap();
            let alone = run(&mut plant, make().as_mut(), 20_000, 3.0, &mut r, None).unwrap();
            if jacobian == JacobianForm::Angles {
                assert!(alone.aligned_at.unwrap() < 150.0, "{:?}", alone.aligned_at);
            }
        }
    }

    #[test]
    fn runaway_lanes_in_the_stabilized_columns_fail_as_alone() {
        // Torqued at 1e300 rad/s, the attitudes stop being finite: each lane fails (as it
        // does alone: a diverged error or a platform error) and the member stays in the
        // columns.
        let pc = crate::montecarlo::scenario::paper().plant;
        let make = || Box::new(Runaway) as crate::BoxedAlgorithm;
        assert_eq!(by_hand(&pc, &make, 50, &[49]), (vec!["stabilized"], 4));
    }

    /// Torques the platform at an absurd rate: its attitude stops being finite.
    #[derive(Clone)]
    struct Runaway;
    impl Algorithm for Runaway {
        fn stages(&self) -> &'static [&'static str] {
            &["runaway"]
        }
        fn start(&mut self) -> Command {
            Command::Stabilized {
                rate: Vector3::new(1e300, 1e300, 1e300),
            }
        }
        fn step(&mut self, _: &Measurement) -> Command {
            self.start()
        }
        fn marker(&self) -> Marker {
            Marker::default()
        }
    }

    #[test]
    fn the_error_cache_is_error_arcmin_bit_for_bit() {
        // A caged plant at rest (attitude repeating) and then freed (attitude changing),
        // under an azimuth that holds, changes and returns to zero.
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(2);
        let mut plant = Plant::new(&PlantConfig::default(), &mut rng).unwrap();
        let mut cache = ErrorCache::new(plant.attitude(), 0.0);
        let hold = plant.truth().gimbal;
        for k in 0..600 {
            let cmd = if k < 300 {
                Command::Servo { gimbal: hold }
            } else {
                Command::Stabilized {
                    rate: Vector3::new(1e-4, 0.0, 0.0),
                }
            };
            plant.step(&cmd, &mut rng).unwrap();
            let azimuth = match k % 200 {
                0..50 => 0.0,
                50..100 => 0.3,
                _ => 1e-3 * k as f64,
            };
            let got = cache.error(plant.attitude(), azimuth);
            let want = error_arcmin(&plant, azimuth);
            assert_eq!(got.map(f64::to_bits), want.map(f64::to_bits), "step {k}");
        }
    }

    #[test]
    fn run_until_stops_when_told_and_is_run_otherwise() {
        let alg = || {
            crate::AlgorithmConfig::defaults()[2]
                .build(
                    &crate::Site::from_plant(&PlantConfig::default()),
                    &crate::Datasheet::perfect(100.0),
                )
                .unwrap()
        };
        let start = || {
            let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(3);
            let plant = Plant::new(&PlantConfig::default(), &mut rng).unwrap();
            (plant, rng)
        };
        let steps = 3 * KEEP_GOING_EVERY + 5;
        let (mut p, mut rng) = start();
        let plain = run(&mut p, alg().as_mut(), steps, 3.0, &mut rng, None).unwrap();
        // Asked before each chunk of steps: 4 times, all yes, the same outcome.
        let (mut p, mut rng) = start();
        let mut asked = 0;
        let mut yes = || {
            asked += 1;
            true
        };
        let same = run_until(&mut p, alg().as_mut(), steps, 3.0, &mut rng, None, &mut yes);
        assert_eq!(same.unwrap(), plain);
        assert_eq!(asked, 4);
        // A no at the second question: stopped after one chunk.
        let (mut p, mut rng) = start();
        let mut asked = 0;
        let mut second_no = || {
            asked += 1;
            asked < 2
        };
        let stopped = run_until(
            &mut p,
            alg().as_mut(),
            steps,
            3.0,
            &mut rng,
            None,
            &mut second_no,
        );
        assert_eq!(stopped, Err(AlignError::Interrupted { kept: 0, total: 1 }));
        assert_eq!(asked, 2);
        let t = p.truth().t;
        assert!(
            (t - KEEP_GOING_EVERY as f64 * p.dt()).abs() < 1e-6,
            "stopped at {t} s"
        );
    }

    #[test]
    fn a_diverging_run_is_an_error_not_a_nan_metric() {
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(1);
        let mut plant = Plant::new(&PlantConfig::default(), &mut rng).unwrap();
        let r = run(&mut plant, &mut Runaway, 100, 3.0, &mut rng, None);
        match r {
            Err(crate::AlignError::Diverged { t_s }) => assert!(t_s > 0.0),
            Err(crate::AlignError::Platform(_)) => {}
            other => panic!("a runaway run must fail, got {other:?}"),
        }
    }
}
