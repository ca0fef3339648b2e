"""Load a track, run a lap, plot speed and the time delta against another lap (FastF1-style).

    python lap_plot.py LEFT.kml RIGHT.kml VEHICLE.yaml OUT.png

Builds the ribbon from the two edges, runs the Supersport's Level-1 lap on the centreline and on a line
1.5 m to the left of it, and plots both speeds over distance with the time delta between them below
(positive: the offset line is behind). Run by the test suite (python/tests/test_ribbonlap.py).
"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import ribbonlap as rl


def main(left, right, vehicle_file, out):
    road = rl.Road.build([left, right])
    bike = rl.Vehicle.load(vehicle_file)
    centre = rl.lap(road, bike, jerk="long")
    # a line 1.5 m left of the centreline (n > 0 is left), inside the edges of Mugello
    s = np.linspace(0.0, road.length, 200, endpoint=False)
    offset = rl.lap(road, bike, (s, np.full_like(s, 1.5)), jerk="long")

    a, b = centre.to_pandas(), offset.to_pandas()
    # the delta at equal spine position s: the offset lap's time minus the centreline's
    delta = np.interp(a["s_m"], b["s_m"], b["t_s"]) - a["t_s"]

    fig, (ax1, ax2) = plt.subplots(2, 1, sharex=True, figsize=(10, 6), gridspec_kw={"height_ratios": [3, 1]})
    ax1.plot(a["s_m"], a["v_mps"] * 3.6, label=f"centreline {centre.lap_time:.3f} s")
    ax1.plot(b["s_m"], b["v_mps"] * 3.6, label=f"1.5 m left {offset.lap_time:.3f} s")
    ax1.set_ylabel("speed [km/h]")
    ax1.legend(loc="lower right")
    ax2.plot(a["s_m"], delta, color="k")
    ax2.axhline(0.0, color="grey", lw=0.5)
    ax2.set_ylabel("delta [s]")
    ax2.set_xlabel("distance along the spine [m]")
    fig.suptitle(f"Mugello, Level 1, ribbonlap {rl.version()}")
    fig.savefig(out, dpi=100)
    print(f"centreline {centre.lap_time:.3f} s, 1.5 m left {offset.lap_time:.3f} s, "
          f"delta at the line {delta.iloc[-1]:+.3f} s -> {out}")


if __name__ == "__main__":
    if len(sys.argv) != 5:
        sys.exit(__doc__)
    main(*sys.argv[1:])
