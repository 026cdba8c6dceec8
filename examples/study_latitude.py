"""How does the heading accuracy depend on latitude? A sweep study, from Python.

`pyalign.study` runs a study file's text in memory (as `montecarlo study FILE` does on
disk): here the navigation-grade sensors at four latitudes, every point on the same random
numbers. It prints the CLI's table and draws the share of runs within ±3′ against
latitude, with its 95 % band and the requirement line, into latitude_sweep.png.
"""

import matplotlib

matplotlib.use("Agg")  # no window: write the figure to a file

import pyalign  # noqa: E402
import pyalign.plot  # noqa: E402

STUDY = """
extends = "navigation_grade"
runs = 40
duration_s = 300.0
[study]
kind = "sweep"
parameters = { "plant.site.latitude_deg" = [0, 30, 60, 75] }
requirement = { channel = "heading", statistic = "share_within", at_s = 300.0, tolerance_arcmin = 3.0, at_least = 0.95 }
"""

result = pyalign.study(STUDY)
print(result["tables"])
points = result["points"]  # study.csv as numpy columns
heading = points["channel"] == "heading"
for lat in sorted(set(points["plant.site.latitude_deg"])):
    rows = (heading & (points["plant.site.latitude_deg"] == lat)).nonzero()[0]
    best = rows[points["within_tolerance"][rows].argmax()]
    print(f"{lat:4.0f}° N: best {points['algorithm'][best]}, "
          f"{points['within_tolerance'][best]:.0%} of runs within ±3′ at 300 s")
pyalign.plot.sweep(result).savefig("latitude_sweep.png")
