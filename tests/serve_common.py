"""Shared helpers of the `ribbonlap serve` tests and benchmark: build the Mugello ribbon, start and stop the
server on a free loopback port, and a tiny check counter that prints file:line on failure."""
import json
import os
import select
import signal
import subprocess
import sys
import time
import traceback


class Checks:
    """Counts checks; a failing one prints its caller's line, the values and goes on."""

    def __init__(self):
        self.passed = 0
        self.failed = 0

    def check(self, cond, what):
        if cond:
            self.passed += 1
        else:
            self.failed += 1
            frame = traceback.extract_stack(limit=2)[0]
            print(f"{os.path.basename(frame.filename)}:{frame.lineno}: FAILED: {what}", flush=True)
        return cond

    def finish(self):
        print(f"{self.passed} passed, {self.failed} failed", flush=True)
        return 0 if self.failed == 0 else 1


def mugello_ribbon(rbl, source_dir, work, step=None):
    """The bundled Mugello KML edges as a ribbon (3D, and the flat 2D road), built once into work/ (at the
    road fit's default 2 m grid, or step metres)."""
    os.makedirs(work, exist_ok=True)
    out = {}
    data = os.path.join(source_dir, "examples", "data", "mugello")
    for name, extra in (("mugello.csv", []), ("mugello_2d.csv", ["--2d"])):
        path = os.path.join(work, name)
        if not os.path.exists(path):
            step_args = ["--step", str(step)] if step else []
            subprocess.run([rbl, "road", "build", os.path.join(data, "mugello_left_3d.kml"),
                            os.path.join(data, "mugello_right_3d.kml"), "-o", path, *extra, *step_args],
                           check=True, stdout=subprocess.DEVNULL)
        out[name] = path
    return out["mugello.csv"], out["mugello_2d.csv"]


class Server:
    """`ribbonlap serve ... --port 0`, its port read from the line it prints; stderr to a log file."""

    def __init__(self, rbl, args, log_path, timeout=120.0):
        self.log = open(log_path, "w")
        self.proc = subprocess.Popen([rbl, "serve", *args, "--port", "0"], stdout=subprocess.PIPE,
                                     stderr=self.log, text=True)
        deadline = time.monotonic() + timeout
        line = ""
        while time.monotonic() < deadline and self.proc.poll() is None:
            ready, _, _ = select.select([self.proc.stdout], [], [], 0.5)
            if ready:
                line = self.proc.stdout.readline()
                break
        if "http://127.0.0.1:" not in line:
            self.proc.kill()
            self.proc.wait()
            raise RuntimeError(f"the server did not start: {line!r}; see {log_path}")
        self.port = int(line.split("http://127.0.0.1:")[1].split("/")[0])
        self.url = f"http://127.0.0.1:{self.port}"

    def alive(self):
        return self.proc.poll() is None

    def stop(self, timeout=300.0):
        """SIGTERM; the exit code (0 expected: under ASan a leak or error makes it non-zero)."""
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
        try:
            rc = self.proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            rc = self.proc.wait()
        self.log.close()
        return rc


def cli_lap(rbl, road, vehicle, path=None, jerk="long", summary=None):
    """`ribbonlap lap --integrator grid`: the lap time from its --summary JSON."""
    cmd = [rbl, "lap", "--road", road, "--vehicle", vehicle, "--jerk", jerk, "--integrator", "grid",
           "--summary", summary]
    if path:
        cmd += ["--path", path]
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    with open(summary) as f:
        return json.load(f)["lap_time_s"]


def edited_vehicle(source, target, key, value):
    """A copy of a vehicle file with one `key: value` line changed (the key's last path element)."""
    leaf = key.split(".")[-1]
    out, done = [], False
    with open(source) as f:
        for line in f:
            stripped = line.lstrip()
            if not done and stripped.startswith(leaf + ":"):
                indent = line[: len(line) - len(stripped)]
                line = f"{indent}{leaf}: {value}\n"
                done = True
            out.append(line)
    if not done:
        sys.exit(f"{source}: no '{leaf}:' line to edit")
    with open(target, "w") as f:
        f.writelines(out)


CHROMIUM = "/usr/bin/chromium"
CHROMEDRIVER = "/usr/bin/chromedriver"
INSTALL_HINT = ("install Debian's browser and driver with `bash .ci/setup-deps` (or: apt-get install -y "
                "--no-install-recommends chromium chromium-driver python3-selenium python3-pil)")


def browser_missing():
    """None when headless Chromium, its driver, Selenium and PIL are all here, else what is missing."""
    missing = [p for p in (CHROMIUM, CHROMEDRIVER) if not os.path.exists(p)]
    for module in ("selenium", "PIL"):
        try:
            __import__(module)
        except ImportError:
            missing.append(f"python3 module {module}")
    return ", ".join(missing) or None


def skip_or_fail_without_browser():
    """Exit 77 (skip) when the browser is absent on a developer's machine; fail in CI, which installs it."""
    missing = browser_missing()
    if not missing:
        return
    if os.environ.get("CI"):
        print(f"FAILED: CI must have the browser: missing {missing}; {INSTALL_HINT}", flush=True)
        sys.exit(1)
    print(f"SKIP: missing {missing}; {INSTALL_HINT}", flush=True)
    sys.exit(77)


def start_browser(work, width=1500, height=1210):
    """Headless Debian Chromium through chromedriver, with the flags this machine needs as root and a fresh
    profile folder; browser console messages are kept for the checks."""
    import tempfile
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service
    opts = webdriver.ChromeOptions()
    opts.binary_location = CHROMIUM
    profile = tempfile.mkdtemp(prefix="chromium-profile-", dir=work)
    for flag in ("--no-sandbox", "--headless", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync",
                 "--disable-dev-shm-usage", "--hide-scrollbars", "--force-device-scale-factor=1",
                 f"--window-size={width},{height}", f"--user-data-dir={profile}"):
        opts.add_argument(flag)
    opts.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    try:
        service = Service(CHROMEDRIVER, log_path=os.path.join(work, "chromedriver.log"))  # Debian's Selenium 4.8
    except TypeError:
        service = Service(CHROMEDRIVER)
    driver = webdriver.Chrome(service=service, options=opts)
    # the viewport itself at width x height (the window size includes the browser's own frame)
    driver.execute_cdp_cmd("Emulation.setDeviceMetricsOverride",
                           {"width": width, "height": height, "deviceScaleFactor": 1, "mobile": False})
    driver.set_script_timeout(600)
    return driver


def wait_for(driver, script, timeout=120.0, poll=0.05):
    """Poll a JavaScript expression until it is truthy; its value, or None after timeout."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        v = driver.execute_script("return " + script)
        if v:
            return v
        time.sleep(poll)
    return None


if __name__ == "__main__":
    # serve_common.py ribbons RIBBONLAP SOURCE_DIR WORK_DIR [STEP]: (re)build the Mugello ribbons the serve
    # tests share (the sanitizer build fits them on a coarser grid: 4 m, a quarter of the time; the laps
    # still have a station every metre)
    if len(sys.argv) not in (5, 6) or sys.argv[1] != "ribbons":
        sys.exit("usage: serve_common.py ribbons RIBBONLAP SOURCE_DIR WORK_DIR [STEP]")
    for name in ("mugello.csv", "mugello_2d.csv"):
        try:
            os.remove(os.path.join(sys.argv[4], name))
        except FileNotFoundError:
            pass
    print("\n".join(mugello_ribbon(*sys.argv[2:5], step=sys.argv[5] if len(sys.argv) == 6 else None)))
