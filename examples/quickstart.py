import numpy as np
import pyalign

# Allan deviations with AllanTools' calling convention (drop-ins for allantools.oadev,
# totdev, …; one difference: data_type defaults to "freq", rate samples, not "phase")
gyro = pyalign.noise(pyalign.NoiseModel(random_walk=1e-6, bias_instability=3e-8),
                     360_000, fs=100.0, method="fractional_difference", seed=1)   # rad/s
taus, devs, errs, ns = pyalign.oadev(gyro, rate=100.0, data_type="freq", taus="octave")
taus, devs, errs, ns = pyalign.totdev(gyro, rate=100.0, taus=[1, 10, 100, 1e6])  # 1e6 s: dropped
curve = pyalign.allan_deviation(gyro, rate=100.0, ci=0.95)  # with edf and 95 % intervals
fit = pyalign.identify(curve)                               # five-term IEEE fit
print(fit.n, fit.b)                                         # (value, sigma) in SI

# identify() from any curve: a datasheet's (taus [s], ADEV [rad/s] read off its plot), an
# AllanTools (taus, devs, errs, ns) tuple, or a Stable32 table (pyalign.read_stable32(path))
sheet = pyalign.identify([0.01, 0.1, 1, 10, 100, 1000],
                         [1.5e-4, 4.8e-5, 1.5e-5, 5.8e-6, 4e-6, 6.4e-6])
print(sheet.n, sheet.b, sheet.k)      # ≈ 1.5e-5 rad/√s, 5.0e-6 rad/s, 2.9e-7 rad/s/√s

# colorednoise's call: unit-variance 1/f**beta noise, fractional beta, size tuples
pink = pyalign.powerlaw_psd_gaussian(1.0, (8, 100_000), random_state=1)

# One run of one algorithm: time series in numpy arrays
scn = pyalign.Scenario.preset("paper")
run = pyalign.simulate(scn, case="white", algorithm="optimization", run=0, every=10)
print(run.t[-1], run.heading_arcmin[-1])

# Scenarios as dicts, dotted-path edits (the studies' paths) and fitted noise cases;
# each returns a new, validated Scenario
d = scn.to_dict()                                     # the TOML document
scn45 = scn.set("plant.site.latitude_deg", 45)        # also "noise_cases.*.gyro.scale", …
mine = scn45.with_noise_case("sheet", gyro=sheet.model).replace(cases=["sheet"])

# A campaign: the CLI's tables and per-run metrics (the GIL is released meanwhile;
# Ctrl-C stops it; progress=True draws runs done and an ETA on stderr)
res = pyalign.montecarlo(scn.replace(runs=50), threads=2, progress=True)
print(res["tables"])
settle = res["runs"]["heading_settle_s"]
summary = res.to_pandas()             # summary.csv as a DataFrame (needs pandas)
runs = res.to_pandas("runs")          # runs.csv

# The paper's figures (Figs. 3, 4, 8, 9), Allan plots and Monte Carlo histograms
import pyalign.plot
fig = pyalign.plot.paper_alignment("two_stage")
fig.savefig("fig8.png")
