# examples/dask_sweep.py
from dask.distributed import Client, LocalCluster

import pyalign
from pyalign.distributed import sweep

GYROS = {  # angle random walk [°/√h], bias instability [°/h]
    "tactical": (0.02, 0.05),
    "navigation": (0.002, 0.003),
}


def scenario(grade, latitude_deg):
    arw, bi = GYROS[grade]
    return pyalign.Scenario.from_toml(f"""
name = "{grade}-{latitude_deg}N"
runs = 100
[plant.site]
latitude_deg = {latitude_deg}
[[noise_cases]]
name = "{grade}"
gyro = {{ arw_deg_per_sqrt_h = {arw}, bias_instability_deg_per_h = {bi} }}
accel = {{ vrw_m_per_s_per_sqrt_h = 0.005, bias_instability_ug = 5.0 }}
[[algorithms]]
[algorithms.two_stage]
[[algorithms]]
[algorithms.kalman]
""")


if __name__ == "__main__":  # LocalCluster's worker processes re-import this file
    scenarios = {(g, lat): scenario(g, lat) for g in GYROS for lat in (0, 45, 70)}
    with Client(LocalCluster(n_workers=2, threads_per_worker=1)) as client:
        results = sweep(scenarios, client)  # {(grade, latitude): montecarlo()'s result}
    for (grade, lat), r in results.items():
        for group in r["summary"]["groups"]:
            heading = {c["channel"]: c for c in group["channels"]}["heading"]["final_error"]
            print(f"{grade:>10} {lat:2}°N {group['algorithm']:>9}: heading RMS {heading['rms']:5.2f}′")
