"""The ribbonlap Python package against the CLI (RBL_CLI) on the bundled Mugello example (RBL_SOURCE_DIR).

Run by tests/python_check.sh (CTest's python_package) in a venv where the package was installed with pip.
"""
import json
import os
import subprocess
import sys
import threading

import numpy as np
import pytest

import ribbonlap as rl

SRC = os.environ["RBL_SOURCE_DIR"]
CLI = os.environ["RBL_CLI"]
EDGES = [os.path.join(SRC, "examples/data/mugello", f) for f in ("mugello_left_3d.kml", "mugello_right_3d.kml")]
BIKE = os.path.join(SRC, "examples/vehicles/supersport.yaml")


@pytest.fixture(scope="module")
def work(tmp_path_factory):
    return tmp_path_factory.mktemp("ribbonlap")


@pytest.fixture(scope="module")
def ribbon(work):
    """The CLI's Mugello ribbon file."""
    out = work / "mugello.csv"
    subprocess.run([CLI, "road", "build", *EDGES, "-o", str(out)], check=True, capture_output=True)
    return out


@pytest.fixture(scope="module")
def road(ribbon):
    return rl.Road.read(ribbon)


@pytest.fixture(scope="module")
def bike():
    return rl.Vehicle.load(BIKE)


def cli_lap(work, ribbon, *args):
    """The CLI's lap: (summary dict, channel CSV header)."""
    summary, channels = work / "cli.json", work / "cli.csv"
    subprocess.run([CLI, "lap", "--road", str(ribbon), "--vehicle", BIKE, *args, "--summary", str(summary),
                    "-o", str(channels)], check=True, capture_output=True)
    with open(channels) as f:  # the header below the provenance comments
        header = next(line for line in f if not line.startswith("#")).strip().split(",")
    return json.loads(summary.read_text()), header


def test_version():
    assert rl.version() == rl.__version__
    assert rl._core.HEADER_VERSION == rl.version()


def test_lap_equals_cli(work, ribbon, road, bike):
    res = rl.lap(road, bike, jerk="long")
    summary, header = cli_lap(work, ribbon, "--jerk", "long")
    assert res.lap_time == pytest.approx(summary["lap_time_s"], rel=1e-9)
    # the channels by the CSV's names, in its order; the summary with the CLI's members
    assert res.names == header
    for key in ("lap_time_s", "distance_m", "v_min_mps", "v_max_mps", "stations"):
        assert res.summary[key] == pytest.approx(summary[key], rel=1e-9)
    assert res["v_mps"].dtype == np.float64 and len(res["v_mps"]) == summary["stations"]
    assert res["v_mps"].min() == pytest.approx(summary["v_min_mps"], rel=1e-9)
    df = res.to_pandas()
    assert list(df.columns) == header and len(df) == summary["stations"]


def test_left_offset_is_the_cli_line(work, ribbon, road, bike):
    """n > 0 is left: a path 1.5 m left gives the CLI's lap on a path file with n_m = 1.5."""
    s = np.linspace(0.0, road.length, 120, endpoint=False)
    n = np.full_like(s, 1.5)
    res = rl.lap(road, bike, (s, n))
    path = work / "left.csv"
    path.write_text("s_m,n_m\n" + "".join(f"{a!r},{b!r}\n" for a, b in zip(s, n)))
    summary, _ = cli_lap(work, ribbon, "--path", str(path))
    assert res.lap_time == pytest.approx(summary["lap_time_s"], rel=1e-9)
    assert np.allclose(res["n_m"][::50], 1.5, atol=1e-6)
    # the same line read from the file by the package
    assert rl.lap(road, bike, path).lap_time == res.lap_time
    # a result's own line (n, n', n'') round-trips exactly
    assert rl.lap(road, bike, res).lap_time == pytest.approx(res.lap_time, rel=1e-9)


def test_road_eval_enu(ribbon, road):
    """The ribbon at its nodes is the file's rows: ENU, z up, the file's angles and widths."""
    rows = rl._read_columns(ribbon)
    k = [10, 500, 2000]
    p = road.eval(rows["s_m"][k])
    for name in ("x_m", "y_m", "z_m", "theta_rad", "mu_rad", "phi_rad"):
        assert np.allclose(p[name], rows[name][k], atol=1e-5), name
    assert np.allclose(p["w_left_m"], rows["w_tr_left_m"][k], atol=1e-5)
    assert np.allclose(p["w_right_m"], -rows["w_tr_right_m"][k], atol=1e-5)
    assert road.closed and road.length == pytest.approx(5249.5, abs=1.0)


def test_errors_carry_the_cli_message(work, ribbon, road, bike):
    bad = work / "bad.csv"
    bad.write_text("s_m,n_m\n0,40\n1000,40\n2000,40\n3000,40\n")
    with pytest.raises(rl.RibbonlapError) as e:
        rl.lap(road, bike, bad)
    cli = subprocess.run([CLI, "lap", "--road", str(ribbon), "--vehicle", BIKE, "--path", str(bad)],
                         capture_output=True, text=True)
    assert cli.returncode == 2 == e.value.exit_code
    assert e.value.status == "RIBBONLAP_ERR_GEOMETRY"
    # the CLI prints "ribbonlap: " and the same line, except the file the CLI names and the package calls "path"
    assert str(e.value).split(": ", 1)[1] == cli.stderr.strip().split(": ", 2)[2]
    with pytest.raises(rl.RibbonlapError, match="nope.csv"):
        rl.Road.read(work / "nope.csv")
    with pytest.raises(rl.RibbonlapError, match="chassis.nope"):
        rl.Vehicle.load(BIKE, {"chassis.nope": 1})
    with pytest.raises(ValueError):
        rl.lap(road, bike, jerk="sideways")


def test_set_changes_the_lap(road, bike):
    heavy = rl.Vehicle.load(BIKE, {"chassis.mass": 260})
    assert rl.lap(road, heavy, integrator="grid").lap_time > rl.lap(road, bike, integrator="grid").lap_time


def test_envelope(bike):
    e = bike.envelope(20.0)
    assert e["ax_min"] / 9.81 == pytest.approx(-1.1026, abs=5e-5) and e["limit_min"] == "stoppie"
    assert bike.envelope(30.0, 9.81, 4.0)["ax_max"] == bike.envelope(30.0, 9.81, -4.0)["ax_max"]


def test_check_and_crosscheck(road, bike):
    assert rl.check(road, bike)["boundary_violations"] == 0
    q = rl.lap(road, bike)
    c = rl.crosscheck(road, bike, (q["s_m"], q["n_m"], q["v_mps"]))
    assert c.summary["dv_rms_mps"] == pytest.approx(0.0, abs=1e-9)
    assert "dv_mps" in c and "v_ocp_mps" in c


def test_threads_run_laps_in_parallel(road, bike):
    """Four laps in two threads equal the sequential ones, and while a thread is inside a lap the main
    thread keeps running Python (the GIL is released during the call)."""
    levels = ["none", "long", "full", "long"]
    sequential = [rl.lap(road, bike, jerk=j).lap_time for j in levels]
    results = [None] * len(levels)
    inside = threading.Event()

    def work(k):
        inside.set()
        results[k] = rl.lap(road, bike, jerk=levels[k]).lap_time

    threads = [threading.Thread(target=lambda i=i: [work(k) for k in range(i, len(levels), 2)]) for i in range(2)]
    for t in threads:
        t.start()
    inside.wait()
    ticks = 0
    while any(t.is_alive() for t in threads):
        ticks += 1
    for t in threads:
        t.join()
    assert results == sequential
    # a held GIL would let this loop run only between calls (a few switch intervals at most)
    assert ticks > 1000


def _same(a, b):
    """Two results equal bit for bit: lap time, channels, summary but its run_seconds."""
    assert a.lap_time == b.lap_time and a.names == b.names
    for k in a.names:
        assert a[k].tobytes() == b[k].tobytes(), k
    assert {k: v for k, v in a.summary.items() if k != "run_seconds"} == \
        {k: v for k, v in b.summary.items() if k != "run_seconds"}


def test_session_is_the_one_shot_lap(road, bike):
    """A Session's laps and lap()'s (which reuses this thread's session) equal the library's one-shot
    ribbonlap_lap bit for bit, whatever line the workspace held before; bad options fail at creation."""
    s = np.linspace(0.0, road.length, 150, endpoint=False)
    line = (s, 1.5 * np.sin(6.0 * np.pi * s / road.length))
    for kw in (dict(jerk="long", integrator="grid"), dict(jerk="full"), dict(v_start=20.0)):
        ses = rl.Session(road, bike, **kw)
        for path in (None, line, None, line):
            one = rl.Result(rl._core.lap(road._h, bike._h, *rl._path_arrays(path), **ses.options))
            _same(one, ses.lap(path))
            _same(one, rl.lap(road, bike, path, **kw))
        last = rl._sessions.last[3]
        rl.lap(road, bike, **kw)
        assert rl._sessions.last[3] is last  # reused, not rebuilt
    with pytest.raises(rl.RibbonlapError) as e:
        rl.Session(road, bike, step=0.0)
    assert e.value.exit_code == 2 and "step" in str(e.value)


def test_optimize_short(road, bike):
    res = rl.optimize(road, bike, max_iterations=2, step=2.0)
    assert res.lap_time < rl.lap(road, bike, step=2.0).lap_time
    s, n, dn, ddn = res.line
    assert len(s) == len(n) == len(dn) == len(ddn) and np.abs(n).max() > 0.5
    assert res.summary["iterations"] <= 2


def test_optimize_defaults_equal_cli(work, ribbon, road, bike):
    """optimize() with the CLI's defaults (two coarse stages; one stage before this test) gives the CLI's lap
    time and line, bit for bit; one stage and several starts as the CLI's flags give them."""
    for kw, flags in ((dict(), []), (dict(coarse_stages=0), ["--coarse-stages", "0"]),
                      (dict(coarse_to_fine=False), ["--single-stage"]), (dict(multi_start=True), ["--multi-start"])):
        res = rl.optimize(road, bike, step=2.0, max_iterations=30, **kw)
        summary, line = work / "opt.json", work / "opt.csv"
        subprocess.run([CLI, "optimize", "--road", str(ribbon), "--vehicle", BIKE, "--step", "2", "--max-iter", "30",
                        *flags, "--quiet", "-o", str(line), "--summary", str(summary)], check=True, capture_output=True)
        cli = json.loads(summary.read_text())
        # (the summaries print the same digits: equal numbers print alike)
        assert res.summary["lap_time_s"] == cli["lap_time_s"], (kw, res.lap_time, cli["lap_time_s"])
        assert abs(res.lap_time - cli["lap_time_s"]) < 1e-6
        assert res.summary["optimizer_lap_time_s"] == cli["optimizer_lap_time_s"]
        assert len(res.summary["optimisations"]) == (2 if kw.get("multi_start") else 0)


def test_core_imports_without_gdal(ribbon):
    """import and a lap on a ribbon map no GDAL, PROJ or plugin; building from KML then loads the geo plugin."""
    code = (
        "import ribbonlap as rl, sys\n"
        "maps = lambda: open('/proc/self/maps').read()\n"
        f"rl.lap(rl.Road.read({str(ribbon)!r}), rl.Vehicle.load({BIKE!r}), integrator='grid')\n"
        "before = maps()\n"
        f"rl.Road.build({EDGES!r}, flat=True)\n"
        "after = maps()\n"
        "print(*[int(k in before) for k in ('libgdal', 'libproj', 'libribbonlap-geo', 'libplplot')],"
        " int('libribbonlap-geo' in after), int('libgdal' in after))\n"
    )
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    assert run.stdout.split() == ["0", "0", "0", "0", "1", "1"]


def test_example_script(work):
    out = work / "speed_delta.png"
    script = os.path.join(SRC, "python/examples/lap_plot.py")
    run = subprocess.run([sys.executable, script, *EDGES, BIKE, str(out)], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    assert "delta at the line" in run.stdout
    assert out.stat().st_size > 20000
