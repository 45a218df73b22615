#!/usr/bin/python3
# SPDX-License-Identifier: LGPL-2.1-or-later
"""th-serve's live page in a real browser (headless Chromium through Selenium):
open /, connect over WebRTC, say a sentence and check from the page's
RTCPeerConnection getStats() that its frames were decoded and its audio arrived,
interrupt a long one and see the audio stop, a second tab beyond --max-sessions
gets the busy page, leaving ends the session.

  test-serve-live.py BUILD_ROOT
Exit 77 (skipped) only when Chromium, its driver or Selenium are not installed."""
import os
import shutil
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from th_serve_test import SKIP, Server, fail, ok  # noqa: E402

CHROMIUM = "/usr/bin/chromium"
DRIVER = "/usr/bin/chromedriver"
SENTENCE = "The quick brown fox jumps over the lazy dog."
LONG = ("This is a long sentence that goes on and on, so that there is time to stop it "
        "in the middle, well before it would have ended by itself, many words later.")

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

# inbound video frames decoded and audio energy, summed over the page's streams
STATS_JS = """
const done = arguments[arguments.length - 1];
const pc = window.thServe && window.thServe.pc;
if (!pc) { done(null); return; }
pc.getStats().then((report) => {
  const out = { framesDecoded: 0, totalAudioEnergy: 0, frameWidth: 0 };
  report.forEach((s) => {
    if (s.type !== 'inbound-rtp') return;
    if (s.kind === 'video') { out.framesDecoded += s.framesDecoded || 0; out.frameWidth = s.frameWidth || 0; }
    if (s.kind === 'audio') out.totalAudioEnergy += s.totalAudioEnergy || 0;
  });
  done(out);
});
"""


def browser():
    opts = webdriver.ChromeOptions()
    opts.binary_location = CHROMIUM
    for flag in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                 "--use-fake-ui-for-media-stream", "--autoplay-policy=no-user-gesture-required"):
        opts.add_argument(flag)
    return webdriver.Chrome(service=Service(DRIVER), options=opts)


def wait_for(what, predicate, timeout=30):
    deadline = time.time() + timeout
    while time.time() < deadline:
        value = predicate()
        if value:
            return value
        time.sleep(0.1)
    fail("timed out after %d s waiting for %s" % (timeout, what))


def main():
    build = sys.argv[1]
    with Server(build, "--max-sessions", "1") as server:
        drv = browser()
        drv.set_script_timeout(20)
        try:
            run(drv, server)
        finally:
            drv.quit()


def events(drv, kind):
    return drv.execute_script(
        "return window.thServe.events.filter((m) => m.type === arguments[0]);", kind)


def stats(drv):
    return drv.execute_async_script(STATS_JS)


def say(drv, text):
    box = drv.find_element(By.ID, "text")
    box.clear()
    box.send_keys(text)
    drv.find_element(By.ID, "say").click()


def run(drv, server):
    drv.get(server.url)
    wait_for("the WebRTC connection",
             lambda: drv.execute_script(
                 "return window.thServe.pc && window.thServe.pc.connectionState") == "connected")
    s0 = wait_for("the first decoded frames", lambda: (st := stats(drv)) and
                  st["framesDecoded"] > 10 and st)
    ok("connected: %d frames decoded at rest, %d px wide" % (s0["framesDecoded"], s0["frameWidth"]))

    # the idle loop: frames keep coming between utterances, the audio is silence
    time.sleep(1.0)
    s1 = stats(drv)
    if s1["framesDecoded"] - s0["framesDecoded"] < 10:
        fail("the idle loop sent %d frames in 1 s" % (s1["framesDecoded"] - s0["framesDecoded"]))
    idle_energy = s1["totalAudioEnergy"] - s0["totalAudioEnergy"]

    # a sentence: all its frames decoded, audio energy arrives
    say(drv, SENTENCE)
    done = wait_for("the sentence's end", lambda: events(drv, "done"))[0]
    time.sleep(1.0)   # what is in flight (jitter buffer) arrives
    s2 = stats(drv)
    decoded = s2["framesDecoded"] - s1["framesDecoded"]
    energy = s2["totalAudioEnergy"] - s1["totalAudioEnergy"]
    if done["interrupted"] or done["frames"] < 25:
        fail("the sentence ended after %d frames (interrupted: %s)" % (done["frames"], done["interrupted"]))
    if decoded < done["frames"]:
        fail("%d video frames decoded while the sentence had %d" % (decoded, done["frames"]))
    if not energy > 0 or not energy > 10 * idle_energy:
        fail("the sentence's audio energy %g (at rest: %g)" % (energy, idle_energy))
    ok("“%s”: %d frames on the grid, %d decoded, audio energy %.4g (at rest %.2g)"
       % (SENTENCE, done["frames"], decoded, energy, idle_energy))
    lat = drv.execute_script("return window.thServe.latencies;")
    if not lat:
        fail("the page saw no speaking frame (no latency measured)")
    ok("text submitted -> first speaking frame on screen: %.0f ms" % lat[0])

    # barge-in: the audio stops rising once stopped
    say(drv, LONG)
    wait_for("the long sentence speaking", lambda: events(drv, "speaking")[1:])
    a = stats(drv)
    time.sleep(0.8)
    b = stats(drv)
    speaking_rise = b["totalAudioEnergy"] - a["totalAudioEnergy"]
    drv.find_element(By.ID, "stop").click()
    stopped = wait_for("the interrupted end", lambda: [d for d in events(drv, "done")
                                                        if d["interrupted"]], timeout=10)[0]
    # what is in flight (queues, jitter buffer) still arrives; then the energy must
    # stand still, seconds before the long sentence (~10 s) would have ended
    t_stop = time.time()
    c = stats(drv)
    while True:
        time.sleep(1.0)
        d = stats(drv)
        after_rise = d["totalAudioEnergy"] - c["totalAudioEnergy"]
        if after_rise <= 0.01 * speaking_rise:
            break
        if time.time() - t_stop > 4:
            fail("the audio energy still rose by %g in 1 s, %.1f s after stop (%g in 0.8 s "
                 "while speaking)" % (after_rise, time.time() - t_stop, speaking_rise))
        c = d
    if not speaking_rise > 0:
        fail("no audio energy while the long sentence was spoken")
    if d["framesDecoded"] - c["framesDecoded"] < 12:
        fail("the video stopped with the speech (%d frames in 1 s)"
             % (d["framesDecoded"] - c["framesDecoded"]))
    ok("stop: audio energy rose %.4g in 0.8 s speaking, %.2g in 1 s once stopped, "
       "%.1f s after the stop (utterance %d interrupted); the video goes on at rest"
       % (speaking_rise, after_rise, time.time() - t_stop - 1, stopped["utterance"]))

    # --max-sessions 1: a second tab gets the busy page
    drv.switch_to.new_window("tab")
    drv.get(server.url)
    body = drv.find_element(By.TAG_NAME, "body").text
    if "in use" not in body:
        fail("a second tab beyond --max-sessions 1 got: %r" % body[:200])
    drv.close()
    drv.switch_to.window(drv.window_handles[0])
    ok("a second tab: “%s”" % body.replace("\n", " ")[:80])

    # leaving ends the session and its pipeline
    drv.find_element(By.ID, "connect").click()
    server.wait_sessions(0)
    ok("leave: no session left")


if __name__ == "__main__":
    main()
