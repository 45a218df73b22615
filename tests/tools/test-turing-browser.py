#!/usr/bin/python3
# SPDX-License-Identifier: LGPL-2.1-or-later
"""th-serve's Turing test in a real browser (headless Chromium through Selenium):
open /turing, press Start, watch 10 clips to their end (so Chromium decoded each:
duration, frame size) and answer each, then read the 10 answers back from
/turing/results.json with the token; a wrong token gets 403.

  test-turing-browser.py BUILD_ROOT
Exit 77 (skipped) only when Chromium, its driver or Selenium are not installed."""
import os
import shutil
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from turing_test import TuringServer, Viewer, clip_set, fail, manifest, ok  # noqa: E402

SKIP = 77
CHROMIUM = "/usr/bin/chromium"
DRIVER = "/usr/bin/chromedriver"
ANSWERS = 10

try:
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service
    from selenium.webdriver.common.by import By
except ImportError:
    print("SKIP: python3-selenium is not installed (scripts/debian-packages.txt)")
    sys.exit(SKIP)
for path in (CHROMIUM, DRIVER):
    if not os.access(path, os.X_OK):
        print("SKIP: %s is not installed (chromium, chromium-driver: "
              "scripts/debian-packages.txt)" % path)
        sys.exit(SKIP)


def browser():
    opts = webdriver.ChromeOptions()
    opts.binary_location = CHROMIUM
    for flag in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                 "--autoplay-policy=no-user-gesture-required", "--mute-audio"):
        opts.add_argument(flag)
    return webdriver.Chrome(service=Service(DRIVER), options=opts)


def wait_for(what, predicate, timeout=30):
    deadline = time.time() + timeout
    while time.time() < deadline:
        value = predicate()
        if value:
            return value
        time.sleep(0.05)
    fail("timed out after %d s waiting for %s" % (timeout, what))


def run(drv, server, clips):
    drv.get(server.url + "turing")
    state = lambda: drv.execute_script("return document.body.dataset.state")  # noqa: E731
    wait_for("the page", lambda: state() == "ready")
    drv.find_element(By.ID, "start").click()
    given = {}
    for i in range(ANSWERS):
        s = wait_for("clip %d to end" % (i + 1),
                     lambda: state() if state() in ("answer", "error", "done") else None,
                     timeout=60)
        if s != "answer":
            fail("clip %d: page state %s: %s" % (i + 1, s, drv.find_element(By.ID, "status").text))
        clip, duration, width, height = drv.execute_script(
            "const v = document.getElementById('clip');"
            "return [v.dataset.clip, v.duration, v.videoWidth, v.videoHeight];")
        if clip not in clips or clip in given:
            fail("clip %d: %r is no new clip of the set" % (i + 1, clip))
        if not (duration > 1.0 and width >= 100 and height >= 100):
            fail("clip %s did not play in Chromium: %.2f s, %dx%d" % (clip, duration, width, height))
        choice = "real" if i % 3 else "synthetic"
        given[clip] = choice
        drv.find_element(By.ID, choice).click()
        wait_for("the answer of clip %d to be stored" % (i + 1),
                 lambda: state() in ("playing", "done", "error"))
    wait_for("the end", lambda: state() == "done")
    ok("%d clips played to their end in Chromium and were answered" % ANSWERS)
    session = drv.get_cookie("th_turing")["value"]
    reader = Viewer(server.url)
    status, res = reader.json("/turing/results.json?token=" + server.token)
    if status != 200:
        fail("results.json: %d" % status)
    mine = {a["clip"]: a for a in res["answer_list"] if a["session"] == session}
    if set(mine) != set(given):
        fail("the results hold %d answers of this viewer, the page gave %d" % (len(mine), len(given)))
    for clip, choice in given.items():
        if mine[clip]["answer"] != choice or mine[clip]["truth"] != clips[clip]["truth"]:
            fail("clip %s: stored %r, given %s" % (clip, mine[clip], choice))
    viewer = [v for v in res["viewers"] if v["session"] == session][0]
    for cls in ("real", "synthetic"):
        shown = sum(clips[c]["truth"] == cls for c in given)
        if viewer[cls]["shown"] != shown:
            fail("per viewer %s shown %d, expected %d" % (cls, viewer[cls]["shown"], shown))
    ok("the %d answers read back from /turing/results.json, per viewer too" % ANSWERS)
    # the results page in the browser: 403 without the token, the table with it
    status, _ = reader.json("/turing/results.json?token=" + "f" * len(server.token))
    if status != 403:
        fail("a wrong token: %d" % status)
    drv.get(server.url + "turing/results?token=" + server.token)
    rows = drv.find_elements(By.CSS_SELECTOR, "#classes tr")
    if len(rows) != 3 or "synthetic" not in rows[1].text:
        fail("the results page has no table: %r" % [r.text for r in rows])
    ok("a wrong token gets 403; the results page shows the table")


def main():
    build = sys.argv[1]
    set_dir = clip_set(build)
    clips = manifest(set_dir)
    if len(clips) < ANSWERS:
        fail("the set has %d clips, the test answers %d" % (len(clips), ANSWERS))
    state = tempfile.mkdtemp(prefix="th-turing-state-")
    try:
        with TuringServer(build, set_dir, state) as server:
            drv = browser()
            drv.set_script_timeout(20)
            try:
                run(drv, server, clips)
            finally:
                drv.quit()
    finally:
        shutil.rmtree(state, ignore_errors=True)


main()
