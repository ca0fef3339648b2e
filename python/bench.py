"""The Python call overhead of a lap: ribbonlap.lap against the same ribbonlap_lap called from C.

    python bench.py RIBBON.csv VEHICLE.yaml [--jerk long] [--integrator grid] [--reps 30] [--rounds 5]

Builds python/bench_lap.c against the installed library (pkg-config, as the package itself is built), then
in alternating rounds times REPS laps from C and REPS laps through the package (a result with every
channel as numpy arrays and the summary parsed into a dict), and prints the median seconds per call of
each, and their ratio per round and overall. Both run one lap at a time, in one process each.
"""
import argparse
import os
import shlex
import statistics
import subprocess
import sys
import tempfile
import time

# the installed package, not the source folder this script sits in
sys.path = [p for p in sys.path if os.path.abspath(p or ".") != os.path.dirname(os.path.abspath(__file__))]
import ribbonlap as rl  # noqa: E402


def build_c(here):
    """bench_lap.c compiled against the installed libribbonlap, into a temporary folder."""
    flags = shlex.split(subprocess.run(["pkg-config", "--cflags", "--libs", "ribbonlap"], check=True,
                                       capture_output=True, text=True).stdout)
    libdirs = [f[2:] for f in flags if f.startswith("-L")]
    exe = os.path.join(tempfile.mkdtemp(prefix="ribbonlap-bench-"), "bench_lap")
    subprocess.run(["cc", "-O2", "-std=c11", os.path.join(here, "bench_lap.c"), "-o", exe, *flags,
                    *[f"-Wl,-rpath,{d}" for d in libdirs]], check=True)
    return exe


def python_median(road, bike, jerk, integrator, reps):
    times, lap_time = [], 0.0
    for _ in range(reps):
        t0 = time.perf_counter()
        res = rl.lap(road, bike, jerk=jerk, integrator=integrator)
        times.append(time.perf_counter() - t0)
        lap_time = res.lap_time
    return statistics.median(times), lap_time


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("ribbon")
    ap.add_argument("vehicle")
    ap.add_argument("--jerk", default="long", choices=["none", "long", "full"])
    ap.add_argument("--integrator", default="grid", choices=["cvode", "grid"])
    ap.add_argument("--reps", type=int, default=30)
    ap.add_argument("--rounds", type=int, default=5)
    a = ap.parse_args()
    exe = build_c(os.path.dirname(os.path.abspath(__file__)))
    road, bike = rl.Road.read(a.ribbon), rl.Vehicle.load(a.vehicle)
    jerk_code, integ_code = {"none": 0, "long": 1, "full": 2}[a.jerk], {"cvode": 0, "grid": 1}[a.integrator]
    ratios, py_all, c_all = [], [], []
    print(f"ribbonlap {rl.version()}: {a.jerk} / {a.integrator}, {a.reps} laps per round, median per call")
    for k in range(a.rounds):
        out = subprocess.run([exe, a.ribbon, a.vehicle, str(jerk_code), str(integ_code), str(a.reps)], check=True,
                             capture_output=True, text=True).stdout.split()
        t_c, lap_c = float(out[0]), float(out[1])
        t_py, lap_py = python_median(road, bike, a.jerk, a.integrator, a.reps)
        if abs(lap_c - lap_py) > 1e-9 * lap_c:
            sys.exit(f"bench: the laps differ: C {lap_c!r} s, Python {lap_py!r} s")
        ratios.append(t_py / t_c)
        py_all.append(t_py)
        c_all.append(t_c)
        print(f"  round {k + 1}: C {1e3 * t_c:8.3f} ms  Python {1e3 * t_py:8.3f} ms  ratio {t_py / t_c:.4f}")
    print(f"median: C {1e3 * statistics.median(c_all):.3f} ms, Python {1e3 * statistics.median(py_all):.3f} ms, "
          f"Python/C {statistics.median(ratios):.4f} (lap {lap_py:.6f} s)")


if __name__ == "__main__":
    main()
