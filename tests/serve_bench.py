"""Benchmark of `ribbonlap serve`: from a parameter change in the page to the new lap drawn, measured in the
browser (performance.now() from the input's change event, through the request, the JSON parse and the
redraw of the four plots, to the next animation frame), on the bundled Mugello example at Level 1 on the
station grid. Prints the median and the 99th percentile.

usage: python3 tests/serve_bench.py RIBBONLAP [SOURCE_DIR [WORK_DIR]] [--changes N]
(run on a Release build; the README names the command)"""
import os
import statistics
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from serve_common import Server, browser_missing, mugello_ribbon, start_browser, wait_for, INSTALL_HINT  # noqa: E402

CHANGE = """
const [name, value, done] = arguments;
const el = document.getElementById('param-' + name), S = window.rbl.S, n = S.timings.length;
el.value = String(value);
el.dispatchEvent(new Event('change'));
const wait = () => (S.timings.length > n ? done(S.timings[n]) : setTimeout(wait, 1));
wait();
"""


def percentile(xs, q):
    """q-th percentile, linear between order statistics"""
    xs = sorted(xs)
    k = (len(xs) - 1) * q / 100.0
    i = int(k)
    return xs[i] if i + 1 >= len(xs) else xs[i] + (k - i) * (xs[i + 1] - xs[i])


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    count = int(sys.argv[sys.argv.index("--changes") + 1]) if "--changes" in sys.argv else 300
    if "--changes" in sys.argv:
        args.remove(str(count))
    rbl = args[0]
    here = os.path.dirname(os.path.abspath(__file__))
    source_dir = args[1] if len(args) > 1 else os.path.dirname(here)
    work = args[2] if len(args) > 2 else os.path.join(os.path.dirname(os.path.abspath(rbl)), "serve_bench")
    missing = browser_missing()
    if missing:
        sys.exit(f"serve_bench: missing {missing}; {INSTALL_HINT}")
    os.makedirs(work, exist_ok=True)
    road3d, _ = mugello_ribbon(rbl, source_dir, work)
    vehicle = os.path.join(source_dir, "examples", "vehicles", "supersport.yaml")
    srv = Server(rbl, ["--road", road3d, "--vehicle", vehicle, "--jerk", "long"], os.path.join(work, "serve.log"))
    driver = start_browser(work)
    try:
        driver.get(srv.url + "/")
        if not wait_for(driver, "document.body.dataset.ready === '1'", 120):
            sys.exit("serve_bench: the page did not load")
        # warm-up, then the measured changes: the mass between 250 and 260 kg, every value new
        for k in range(10):
            driver.execute_async_script(CHANGE, "chassis.mass", 250 + 0.5 * k)
        recs = [driver.execute_async_script(CHANGE, "chassis.mass", 250 + 10.0 * k / count) for k in range(count)]
    finally:
        driver.quit()
        srv.stop()
    print(f"ribbonlap serve: {count} mass changes on Mugello (5249 stations), Level 1, station grid, in headless "
          f"Chromium")
    print(f"{'ms':<44}{'median':>8}{'p99':>8}{'max':>8}")
    for key, what in [("total", "change -> lap on screen (next frame)"), ("drawn", "change -> redraw done"),
                      ("answer", "  change -> answer received"), ("server", "    of which the server's work"),
                      ("parse", "  JSON parse"), ("draw", "  redraw (drawing calls)"),
                      ("frame", "  redraw done -> next frame (raster)")]:
        xs = [r[key] for r in recs]
        print(f"{what:<44}{statistics.median(xs):8.1f}{percentile(xs, 99):8.1f}{max(xs):8.1f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
