#!/usr/bin/env python3
"""The plan viewer (obspace plan --html) in headless Chromium: it opens without a script error,
its slider and play button move the time, and screenshots at three times differ and show the ego.

Usage: html_viewer.py OBSPACE SCENE WORKDIR
The scene is planned with a small budget (two methods, one run each); the test fails unless a
method solved, since an unsolved scene has no ego to show.
"""
import io
import json
import os
import re
import shutil
import subprocess
import sys

EGO = (255, 0, 255)  # the planned ego's fill (html.cpp)


def fail(message):
    print("html_viewer: " + message, file=sys.stderr)
    sys.exit(1)


def plan(obspace, scene, workdir):
    html = os.path.join(workdir, "viewer.html")
    report = os.path.join(workdir, "viewer.json")
    cmd = [obspace, "plan", "--scene", scene, "--methods", "bb,gauss", "--repetitions", "1",
           "--episodes", "3", "--iterations", "20000", "--seed", "3", "--html", html,
           "--json", report]
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    rows = json.load(open(report))["rows"]
    if not any(r["solved_runs"] > 0 for r in rows):
        fail("no method solved the scene: nothing to show (" + " ".join(cmd) + ")")
    return html, rows


def browser():
    try:
        from selenium import webdriver
        from selenium.webdriver.chrome.service import Service
    except ImportError:
        fail("python3-selenium is missing: run scripts/deps.sh")
    driver_path = shutil.which("chromedriver") or "/usr/bin/chromedriver"
    if not os.path.exists(driver_path):
        fail("chromedriver is missing (Debian's chromium-driver): run scripts/deps.sh")
    options = webdriver.ChromeOptions()
    for arg in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                "--window-size=1500,1300", "--force-device-scale-factor=1"):
        options.add_argument(arg)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    return webdriver.Chrome(service=Service(executable_path=driver_path), options=options)


def ego_pixels(png):
    from PIL import Image
    image = Image.open(io.BytesIO(png)).convert("RGB")
    w, h = image.size
    data = image.load()
    xs, ys = [], []
    for y in range(h):
        for x in range(w):
            if data[x, y] == EGO:
                xs.append(x)
                ys.append(y)
    centre = (sum(xs) / len(xs), sum(ys) / len(ys)) if xs else None
    return len(xs), centre, image


def main():
    if len(sys.argv) != 4:
        fail("usage: html_viewer.py OBSPACE SCENE WORKDIR")
    obspace, scene, workdir = sys.argv[1:]
    os.makedirs(workdir, exist_ok=True)
    html, rows = plan(obspace, scene, workdir)
    text = open(html).read()
    external = re.search(r"""(src|href)\s*=|url\((?!#)|fetch\(|XMLHttpRequest|import\s|https?://(?!www\.w3\.org/2000/svg)""", text)
    if external:
        fail("the viewer is not self-contained: it holds '%s'" % external.group(0))
    driver = browser()
    try:
        driver.get("file://" + os.path.abspath(html) + "#t=0")
        errors = [e for e in driver.get_log("browser") if e["level"] == "SEVERE"]
        if errors:
            fail("script errors: %s" % errors)
        times = driver.execute_script("return window.obspaceViewer.times;")
        if len(times) < 10:
            fail("only %d frames" % len(times))
        # Three times through the slider, as a user drags it.
        shots = []
        for share in (0.1, 0.45, 0.8):
            frame = int(share * (len(times) - 1))
            driver.execute_script(
                "var s = document.getElementById('time'); s.value = arguments[0];"
                "s.dispatchEvent(new Event('input'));", frame)
            got = driver.execute_script("return window.obspaceViewer.frame();")
            clock = driver.find_element("id", "clock").text
            if got != frame or clock != "t = %.1f s" % times[frame]:
                fail("slider to frame %d shows frame %s, clock '%s'" % (frame, got, clock))
            png = driver.get_screenshot_as_png()
            count, centre, image = ego_pixels(png)
            image.save(os.path.join(workdir, "viewer_%02d.png" % int(100 * share)))
            if count < 20:
                fail("at t = %.1f s the ego shows %d pixels" % (times[frame], count))
            shots.append((image.tobytes(), centre, times[frame]))
        for a in range(3):
            for b in range(a + 1, 3):
                if shots[a][0] == shots[b][0]:
                    fail("screenshots at t = %.1f s and %.1f s are the same" %
                         (shots[a][2], shots[b][2]))
                da = shots[a][1]
                db = shots[b][1]
                if abs(da[0] - db[0]) + abs(da[1] - db[1]) < 5:
                    fail("the ego did not move between t = %.1f s and %.1f s" %
                         (shots[a][2], shots[b][2]))
        # The play button moves the time forward and pauses.
        driver.execute_script("window.obspaceViewer.show(0);")
        driver.find_element("id", "play").click()
        driver.implicitly_wait(0)
        import time
        time.sleep(1.0)
        played = driver.execute_script("return window.obspaceViewer.frame();")
        driver.find_element("id", "play").click()
        if played < 3:
            fail("after 1 s of play the viewer is at frame %d" % played)
        if driver.execute_script("return window.obspaceViewer.playing();"):
            fail("the second click did not pause")
        errors = [e for e in driver.get_log("browser") if e["level"] == "SEVERE"]
        if errors:
            fail("script errors: %s" % errors)
    finally:
        driver.quit()
    solved = ", ".join("%s %d/%d" % (r["method"], r["solved_runs"], r["runs"]) for r in rows)
    print("html_viewer: %d frames, three times differ and show the ego, play works (%s)" %
          (len(times), solved))


if __name__ == "__main__":
    main()
