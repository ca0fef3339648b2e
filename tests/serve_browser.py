"""`ribbonlap serve` in a real browser (Debian's headless Chromium, driven by Selenium through chromedriver):
the page loads and shows the CLI's lap time; changing the mass in the page changes the lap time shown by the
amount `ribbonlap lap --integrator grid` gives with the vehicle file edited; dragging the line on the map
changes it, and the line the page exports gives the CLI the same lap; the optimiser button runs in the
background and loads its line; a screenshot is taken and its plot areas are checked for content; no console
errors. Skips (exit 77) without the browser outside CI.

usage: serve_browser.py RIBBONLAP SOURCE_DIR WORK_DIR [--screenshot PNG]"""
import json
import os
import sys
import urllib.request

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from serve_common import (Checks, Server, cli_lap, edited_vehicle, mugello_ribbon,  # noqa: E402
                          skip_or_fail_without_browser, start_browser, wait_for)

WAIT_IDLE = "window.rbl && !window.rbl.S.busy && window.rbl.S.queue.length === 0"


def lap_shown(driver):
    """(text, full-precision value, delta text) of the lap time on the page"""
    return driver.execute_script(
        "const e = document.getElementById('lap-time'), d = document.getElementById('lap-delta');"
        "return [e.textContent, Number(e.dataset.lapTime), d.textContent, d.dataset.delta];")


def revision(driver):
    return driver.execute_script("return window.rbl.S.lap.revision")


def wait_revision(driver, rev, timeout=300):
    return wait_for(driver, f"window.rbl.S.lap.revision > {rev} && {WAIT_IDLE}", timeout)


def set_mass(driver, value):
    from selenium.webdriver.common.by import By
    from selenium.webdriver.common.keys import Keys
    box = driver.find_element(By.ID, "param-chassis.mass")
    box.send_keys(Keys.CONTROL, "a")
    box.send_keys(str(value), Keys.ENTER)


def drag_line(driver, station, pixels):
    """Drag the line on the map at a station, pixels across the track (screen units)."""
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.by import By
    canvas = driver.find_element(By.ID, "map")
    px, py, ux, uy, w, h = driver.execute_script(
        "const S = window.rbl.S, V = S.view, c = S.lap.channels, t = S.track, i = arguments[0];"
        "const c0 = document.getElementById('map');"
        "const nx = t.nx[i], ny = -t.ny[i], l = Math.hypot(nx, ny);"
        "return [V.px(c.x[i]), V.py(c.y[i]), nx / l, ny / l, c0.clientWidth, c0.clientHeight];", station)
    chain = ActionChains(driver)
    # (Selenium's offsets are from the element's centre)
    chain.move_to_element_with_offset(canvas, int(px - w / 2), int(py - h / 2)).click_and_hold()
    for k in range(1, 6):
        chain.move_by_offset(int(round(ux * pixels / 5)), int(round(uy * pixels / 5)))
    chain.release().perform()


def plot_areas(driver, png, t):
    """Each canvas's area of the screenshot has drawing in it: enough non-white pixels and colours."""
    from io import BytesIO
    from PIL import Image
    img = Image.open(BytesIO(png)).convert("RGB")
    rects = driver.execute_script(
        "return ['map', 'speed', 'gg', 'delta'].map(id => { const r = document.getElementById(id)"
        ".getBoundingClientRect(); return [id, r.left, r.top, r.width, r.height]; })")
    for name, x, y, w, h in rects:
        t.check(w > 200 and h > 150 and y + h <= img.height, f"{name}: on screen ({x}, {y}, {w} x {h})")
        crop = img.crop((int(x), int(y), int(x + w), int(min(y + h, img.height))))
        pixels = list(crop.getdata())
        ink = sum(1 for p in pixels if min(p) < 235) / max(len(pixels), 1)
        colours = len(set(pixels))
        print(f"  {name}: {100 * ink:.1f} % drawn, {colours} colours", flush=True)
        t.check(ink > 0.015 and colours > 20, f"{name}: plot area not blank ({100 * ink:.2f} % drawn, {colours} colours)")
        if name == "map":
            # the line coloured by speed: both ends of the colour map are there
            blue = sum(1 for r, g, b in pixels if b > 120 and r < 90 and g < 130)
            red = sum(1 for r, g, b in pixels if r > 200 and g < 80 and b < 60)
            t.check(blue > 30 and red > 30, f"map: slow (blue, {blue} px) and fast (red, {red} px) parts")


def main():
    rbl, source_dir, work = sys.argv[1:4]
    shot_path = sys.argv[sys.argv.index("--screenshot") + 1] if "--screenshot" in sys.argv else None
    skip_or_fail_without_browser()
    os.makedirs(work, exist_ok=True)
    road3d, road2d = mugello_ribbon(rbl, source_dir, work)
    vehicle = os.path.join(source_dir, "examples", "vehicles", "supersport.yaml")
    heavy = os.path.join(work, "supersport_265kg.yaml")
    edited_vehicle(vehicle, heavy, "chassis.mass", 265)
    summary = os.path.join(work, "cli_lap.json")
    t = Checks()
    srv = Server(rbl, ["--road", road3d, "--label", "3D (fastest-lap KML)", "--road", road2d, "--label", "2D",
                       "--vehicle", vehicle, "--jerk", "long"], os.path.join(work, "serve_browser.log"))
    driver = None
    try:
        driver = start_browser(work)
        driver.get(srv.url + "/")
        t.check(wait_for(driver, "document.body.dataset.ready === '1'", 120), "the page loaded")
        # the first lap: the CLI's, on the centreline
        t_base = cli_lap(rbl, road3d, vehicle, summary=summary)
        text, value, _, _ = lap_shown(driver)
        print(f"page {text} ({value!r}); CLI {t_base!r}", flush=True)
        t.check(text == f"{t_base:.3f} s", f"first lap shown {text!r}, CLI {t_base:.3f} s")
        t.check(abs(value - t_base) <= 1e-9 * t_base, f"first lap {value!r} = CLI {t_base!r}")
        method = driver.find_element("id", "method").text
        t.check("station-grid" in method and "Level 1" in method, f"the page says where numbers come from: {method!r}")

        # the mass: 255 -> 265 kg in the page, against the CLI with the file edited
        rev = revision(driver)
        set_mass(driver, 265)
        t.check(wait_revision(driver, rev), "a lap after the mass change")
        t_heavy = cli_lap(rbl, road3d, heavy, summary=summary)
        text, value, delta_text, delta = lap_shown(driver)
        want = t_heavy - t_base
        print(f"mass 265 kg: page {text} {delta_text!r}; CLI {t_heavy:.6f} s, difference {want:+.6f} s", flush=True)
        t.check(text == f"{t_heavy:.3f} s", f"lap shown {text!r}, CLI {t_heavy:.3f} s")
        t.check(abs(value - t_heavy) <= 1e-9 * t_heavy, f"lap {value!r} = CLI {t_heavy!r}")
        t.check(abs(float(delta) - want) <= 2e-9 * t_heavy, f"difference {delta} = CLI {want!r}")
        t.check(delta_text == f"{want:+.3f} s vs previous", f"difference shown {delta_text!r}, CLI {want:+.3f} s")
        t.check(want > 0.05, f"a heavier bike is slower: {want:+.4f} s")

        # drag the line 25 px across the track at s = 1200 m
        rev = revision(driver)
        before = value
        drag_line(driver, 1200, 25)
        t.check(wait_revision(driver, rev), "a lap after the drag")
        text, value, delta_text, delta = lap_shown(driver)
        source = driver.find_element("id", "line-source").text
        print(f"drag: page {text} {delta_text!r} ({source})", flush=True)
        t.check(value != before, f"the drag changed the lap time ({before!r} -> {value!r})")
        t.check("edited" in source, f"the line is marked edited: {source!r}")
        t.check(abs(float(delta) - (value - driver.execute_script("return window.rbl.S.ghost.lap_time_s"))) < 1e-12,
                "the difference is against the previous lap")
        moved = driver.execute_script("const n = window.rbl.S.lap.channels.n; return Math.max(...n.map(Math.abs));")
        t.check(moved > 0.3, f"the line moved off the centreline: max |n| = {moved} m")
        # the exported line reproduces the page's lap with the CLI
        line_csv = os.path.join(work, "line.csv")
        with urllib.request.urlopen(srv.url + "/api/line.csv") as r, open(line_csv, "wb") as f:
            f.write(r.read())
        t_line = cli_lap(rbl, road3d, heavy, path=line_csv, summary=summary)
        t.check(abs(t_line - value) <= 1e-9 * value, f"CLI on the exported line {t_line!r} = page {value!r}")

        # the optimiser from the page: two iterations from the current line, loaded when done
        rev = revision(driver)
        driver.execute_script("document.getElementById('opt-iter').value = '2'")
        driver.find_element("id", "opt-init").send_keys("the current line")
        driver.find_element("id", "opt-run").click()
        loaded = wait_for(driver, "document.getElementById('opt-status').textContent.includes('(loaded)')", 600, 0.2)
        t.check(loaded, "the optimised line was loaded: " + driver.find_element("id", "opt-status").text)
        wait_for(driver, WAIT_IDLE, 60)
        text, value_opt, delta_text, _ = lap_shown(driver)
        print(f"optimiser: {driver.find_element('id', 'opt-status').text}; page {text} {delta_text!r}", flush=True)
        t.check(revision(driver) > rev and value_opt < value, f"the optimised lap {value_opt!r} < {value!r}")
        with urllib.request.urlopen(srv.url + "/api/line.csv") as r, open(line_csv, "wb") as f:
            f.write(r.read())
        t_line = cli_lap(rbl, road3d, heavy, path=line_csv, summary=summary)
        t.check(abs(t_line - value_opt) <= 1e-9 * value_opt, f"CLI on the optimised line {t_line!r} = page {value_opt!r}")

        # one more change so that the ghost and the time difference are on the picture, then the screenshot
        rev = revision(driver)
        set_mass(driver, 255)
        t.check(wait_revision(driver, rev), "a lap after the mass change back")
        driver.execute_script("document.activeElement.blur()")
        driver.execute_script("return new Promise(r => requestAnimationFrame(() => r()))")
        png = driver.get_screenshot_as_png()
        with open(os.path.join(work, "serve_page.png"), "wb") as f:
            f.write(png)
        if shot_path:
            with open(shot_path, "wb") as f:
                f.write(png)
        plot_areas(driver, png, t)
        # no errors in the browser's console
        logs = driver.get_log("browser")
        severe = [e["message"] for e in logs if e.get("level") == "SEVERE"]
        t.check(not severe, f"console errors: {severe[:3]}")
        err = driver.find_element("id", "error").text
        t.check(err == "", f"no error shown on the page: {err!r}")
    finally:
        if driver:
            driver.quit()
        t.check(srv.alive(), "the server is alive")
        rc = srv.stop()
        t.check(rc == 0, f"the server's exit code on SIGTERM: {rc}")
    return t.finish()


if __name__ == "__main__":
    sys.exit(main())
