import numpy as np
import pyalign

# Allan deviation with AllanTools' calling convention (a drop-in for allantools.oadev;
# one difference: data_type defaults to "freq", rate samples, where AllanTools' is "phase")
gyro = pyalign.noise(pyalign.NoiseModel(random_walk=1e-6, bias_instability=3e-8),
                     360_000, fs=100.0, method="fractional_difference", seed=1)   # rad/s
taus, devs, errs, ns = pyalign.oadev(gyro, rate=100.0, data_type="freq", taus="octave")
curve = pyalign.allan_deviation(gyro, rate=100.0)       # with edf and 68 % intervals
fit = pyalign.identify(curve)                           # five-term IEEE fit
print(fit.n, fit.b)                                     # (value, sigma) in SI

# One run of one algorithm: time series in numpy arrays
scn = pyalign.Scenario.preset("paper")
run = pyalign.simulate(scn, case="white", algorithm="optimization", run=0, every=10)
print(run.t[-1], run.heading_arcmin[-1])

# A campaign: the CLI's tables and per-run metrics (the GIL is released meanwhile;
# Ctrl-C stops it)
res = pyalign.montecarlo(scn.replace(runs=50), threads=2)
print(res["tables"])
settle = res["runs"]["heading_settle_s"]

# The paper's figures (Figs. 3, 4, 8, 9), Allan plots and Monte Carlo histograms
import pyalign.plot
fig = pyalign.plot.paper_alignment("two_stage")
fig.savefig("fig8.png")
