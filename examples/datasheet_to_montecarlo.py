"""From a datasheet to a Monte Carlo: which algorithm aligns these sensors within ±3′?

The gyro's and the accelerometer's Allan-deviation curves, read off their datasheet plots
(a few points each), are fitted with the five IEEE Std 952 terms by `pyalign.identify`
(all points weighted alike: a datasheet gives no error bars, so the fit's sigmas come from
the scatter about the fit). The fitted noise becomes a noise case of the navigation-grade
scenario, which runs it with every algorithm.
"""

import math

import pyalign

# Read off the datasheet plots: averaging times [s] and ADEV (gyro [rad/s], accel [m/s²]).
TAUS = [0.01, 0.1, 1, 10, 100, 1000, 10000]
GYRO_ADEV = [5.8e-6, 1.8e-6, 5.8e-7, 1.8e-7, 5.9e-8, 2.1e-8, 1.2e-8]
ACCEL_ADEV = [8.3e-4, 2.7e-4, 8.9e-5, 4.2e-5, 3.4e-5, 3.3e-5, 3.3e-5]

gyro = pyalign.identify(TAUS, GYRO_ADEV)
accel = pyalign.identify(TAUS, ACCEL_ADEV)
DEG = 180 / math.pi
print(f"gyro:  ARW {gyro.n[0] * DEG * 60:.4f} °/√h, bias instability {gyro.b[0] * DEG * 3600:.4f} °/h")
print(f"accel: VRW {accel.n[0] * 60:.4f} m/s/√h, bias instability {accel.b[0] / 9.80665e-6:.2f} µg")

scenario = (
    pyalign.Scenario.preset("navigation_grade")
    .with_noise_case("datasheet", gyro=gyro.model, accel=accel.model)
    .replace(cases=["datasheet"], runs=100)
)
result = pyalign.montecarlo(scenario, progress=True)
for group in result["summary"]["groups"]:
    channel = {c["channel"]: c for c in group["channels"]}["heading"]
    print(f"{group['algorithm']:>12}: heading RMS {channel['final_error']['rms']:5.2f}′, "
          f"{channel['within_tolerance']:.0%} of runs within ±3′")
