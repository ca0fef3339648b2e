"""The Python call overhead of a lap: ribbonlap.lap against the same lap called from C.

    python bench.py RIBBON.csv VEHICLE.yaml [--jerk long] [--integrator grid] [--reps 30] [--rounds 5] [--clock cpu]

ribbonlap.lap runs its laps in a ribbonlap_session (one workspace per thread, road, vehicle and options), so
the C call it is compared with is ribbonlap_session_lap on one session. Two comparisons, each in alternating
rounds, with the median seconds per call and the ratio Python/C:

1. in this process: ribbonlap.lap (a result with every channel as numpy arrays and the summary parsed into
   a dict) against ribbonlap_session_lap + ribbonlap_result_destroy called on the same library, road file and
   vehicle file through ctypes, call for call (in alternating order), so that both see the same heap and
   caches: the overhead of the package itself;
2. against a C program: python/bench_lap.c, built against the installed library (pkg-config, as the
   package is built), REPS laps per round in its own process, through one session (the same work), each
   result destroyed before the next lap (Python drops its result before the call) or held during it (as
   'res = ribbonlap.lap(...)' in a loop does: two results of ~1.2 MB alternate, which costs both languages
   the same cache misses), and, for comparison, the one-shot ribbonlap_lap (a new workspace per lap).

Every call is timed in wall-clock time, or with --clock cpu in the calling thread's CPU time (the same
calls, without the time other processes of a loaded machine take from them). The load average is printed
before and after (the figures are medians on a shared machine).
"""
import argparse
import ctypes
import os
import shlex
import statistics
import subprocess
import sys
import tempfile
import time

CLOCK = time.perf_counter  # or time.thread_time (--clock cpu)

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


class _LapOptions(ctypes.Structure):
    """ribbonlap_lap_options, as <ribbonlap/ribbonlap.h> lays it out."""
    _fields_ = [("jerk", ctypes.c_int), ("integrator", ctypes.c_int), ("step", ctypes.c_double),
                ("v_start", ctypes.c_double), ("cog_terms", ctypes.c_int), ("exact_geometry", ctypes.c_int),
                ("no_wdot", ctypes.c_int), ("omega_rate_nodes", ctypes.c_int), ("off_road_warn", ctypes.c_int)]


def c_in_process(ribbon, vehicle, jerk, integrator):
    """A function running one lap through the C API of the library this process loaded (ctypes)."""
    path = next(line.split()[-1] for line in open("/proc/self/maps") if "libribbonlap.so" in line)
    lib = ctypes.CDLL(path)
    vp = ctypes.c_void_p
    for name, args in (("ribbonlap_road_read", [ctypes.c_char_p, ctypes.POINTER(vp), ctypes.c_char_p]),
                       ("ribbonlap_vehicle_load", [ctypes.c_char_p, vp, ctypes.c_size_t, ctypes.POINTER(vp), ctypes.c_char_p]),
                       ("ribbonlap_session_create", [vp, vp, ctypes.POINTER(_LapOptions), ctypes.POINTER(vp), ctypes.c_char_p]),
                       ("ribbonlap_session_lap", [vp, vp, ctypes.POINTER(vp), ctypes.c_char_p]),
                       ("ribbonlap_result_destroy", [vp])):
        getattr(lib, name).argtypes = args
    err = ctypes.create_string_buffer(1500)
    road, veh, ses, res = vp(), vp(), vp(), vp()
    opts = _LapOptions(jerk, integrator, 1.0, -1.0, 0, 0, 0, 0, 0)
    if lib.ribbonlap_road_read(ribbon.encode(), ctypes.byref(road), err) or \
            lib.ribbonlap_vehicle_load(vehicle.encode(), None, 0, ctypes.byref(veh), err) or \
            lib.ribbonlap_session_create(road, veh, ctypes.byref(opts), ctypes.byref(ses), err):
        sys.exit("bench: the C API refused the inputs")

    def one():
        if lib.ribbonlap_session_lap(ses, None, ctypes.byref(res), err):
            sys.exit("bench: ribbonlap_session_lap failed")
        lib.ribbonlap_result_destroy(res)

    return one


def in_process_rounds(road, bike, a, jerk_code, integ_code):
    """Comparison 1: call for call in this process."""
    c_lap = c_in_process(a.ribbon, a.vehicle, jerk_code, integ_code)
    ratios = []
    print(f"in this process, call for call with ribbonlap_session_lap ({a.reps} of each per round):")
    for k in range(a.rounds):
        tc, tp = [], []
        for i in range(a.reps):
            # C then Python, Python then C: neither gains from going second
            for which in ((0, 1) if i % 2 == 0 else (1, 0)):
                t0 = CLOCK()
                if which == 0:
                    c_lap()
                else:
                    rl.lap(road, bike, jerk=a.jerk, integrator=a.integrator)
                (tc if which == 0 else tp).append(CLOCK() - t0)
        c, p = statistics.median(tc), statistics.median(tp)
        ratios.append(p / c)
        print(f"  round {k + 1}: C {1e3 * c:8.3f} ms  Python {1e3 * p:8.3f} ms  ratio {p / c:.4f}")
    print(f"  median ratio Python/C {statistics.median(ratios):.4f}")


def python_median(road, bike, jerk, integrator, reps, hold):
    """The median seconds of REPS calls; hold: each result kept while the next call runs (a loop's
    'res = ribbonlap.lap(...)'), else dropped before it (as the C program destroys its result)."""
    times, lap_time, res = [], 0.0, None
    for _ in range(reps):
        if not hold:
            res = None
        t0 = CLOCK()
        res = rl.lap(road, bike, jerk=jerk, integrator=integrator)
        times.append(CLOCK() - t0)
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
    ap.add_argument("--clock", default="wall", choices=["wall", "cpu"])
    a = ap.parse_args()
    global CLOCK
    CLOCK = time.thread_time if a.clock == "cpu" else time.perf_counter
    exe = build_c(os.path.dirname(os.path.abspath(__file__)))
    road, bike = rl.Road.read(a.ribbon), rl.Vehicle.load(a.vehicle)
    jerk_code, integ_code = {"none": 0, "long": 1, "full": 2}[a.jerk], {"cvode": 0, "grid": 1}[a.integrator]
    print(f"ribbonlap {rl.version()}: {a.jerk} / {a.integrator}, median per call, {a.clock} clock; load average "
          "%.2f %.2f %.2f" % os.getloadavg())
    in_process_rounds(road, bike, a, jerk_code, integ_code)
    program_rounds(road, bike, a, exe, jerk_code, integ_code)
    print("load average after: %.2f %.2f %.2f" % os.getloadavg())


def program_rounds(road, bike, a, exe, jerk_code, integ_code):
    """Comparison 2: rounds of the C program and of Python, alternating: through a session with each result
    destroyed before the next lap (C 'session', Python dropping its result), with the previous result held
    during the next lap (C 'session-hold', Python 'res = ribbonlap.lap(...)'), and C's one-shot ribbonlap_lap."""
    cases = (("session", False), ("session-hold", True), ("lap", None))
    t = {m: [] for m, _ in cases}
    py = {False: [], True: []}
    ratio = {m: [] for m, _ in cases}
    print(f"against the C program ({a.reps} laps per round in each process):")
    for k in range(a.rounds):
        line = []
        for mode, hold in cases:
            out = subprocess.run([exe, a.ribbon, a.vehicle, str(jerk_code), str(integ_code), str(a.reps), mode, a.clock],
                                 check=True, capture_output=True, text=True).stdout.split()
            t_c, lap_c = float(out[0]), float(out[1])
            t[mode].append(t_c)
            if hold is not None:
                t_py, lap_py = python_median(road, bike, a.jerk, a.integrator, a.reps, hold)
                py[hold].append(t_py)
            else:
                t_py = py[False][-1]
            if abs(lap_c - lap_py) > 1e-9 * lap_c:
                sys.exit(f"bench: the laps differ: C ({mode}) {lap_c!r} s, Python {lap_py!r} s")
            ratio[mode].append(t_py / t_c)
            line.append(f"{mode} C {1e3 * t_c:6.3f} Py {1e3 * t_py:6.3f} ms {t_py / t_c:.3f}")
        print(f"  round {k + 1}: " + "; ".join(line))
    med = statistics.median
    for mode, hold in cases:
        r = ratio[mode]
        who = "Python (result dropped)" if hold is not True else "Python (result held)"
        print(f"median {mode:12s}: C {1e3 * med(t[mode]):.3f} ms, {who} {1e3 * med(py[bool(hold)]):.3f} ms, "
              f"Python/C {med(r):.4f} ({min(r):.3f}-{max(r):.3f})")
    print(f"(lap {lap_py:.6f} s in every process)")


if __name__ == "__main__":
    main()
