#!/usr/bin/python3
# SPDX-License-Identifier: LGPL-2.1-or-later
# Plays media files in headless Chromium (Selenium + chromedriver) as a web page
# does: a <video> element served by a local HTTP server, played to its end, and
# the file's audio decoded by the page (Web Audio's decodeAudioData, Chromium's
# own demuxer and decoders). Prints one JSON line per file:
#   {"file": ..., "ended": true, "played_s": currentTime at 'ended',
#    "duration_s": video.duration, "frames": decoded video frames,
#    "audio_bytes": audio bytes decoded while playing, "decoded_audio_s": ...}
# or {"file": ..., "error": "..."}.
#   chromium-play.py FILE...
# Exit status 77 when Chromium, chromedriver or Selenium is missing (a skip).
import functools
import http.server
import json
import os
import sys
import threading

CHROMIUM = "/usr/bin/chromium"
DRIVER = "/usr/bin/chromedriver"

try:
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service
except ImportError:
    print("skip: python3-selenium is missing (scripts/debian-packages.txt)", file=sys.stderr)
    sys.exit(77)
for path in (CHROMIUM, DRIVER):
    if not os.access(path, os.X_OK):
        print("skip: %s is missing (chromium, chromium-driver)" % path, file=sys.stderr)
        sys.exit(77)

PAGE = """<!doctype html>
<html><body><video id="v" muted playsinline preload="auto"></video></body></html>
"""

# Plays SRC at RATE to its end; then decodes the whole file's audio with Web Audio.
PLAY = """
const [src, rate, done] = [arguments[0], arguments[1], arguments[arguments.length - 1]];
const v = document.getElementById('v');
const out = { file: src };
const fail = (what) => { out.error = what; done(out); };
const timer = setTimeout(() => fail('no end after 60 s, at ' + v.currentTime + ' s'), 60000);
v.onerror = () => { clearTimeout(timer); fail('media error ' + (v.error && v.error.code)
                                                + ': ' + (v.error && v.error.message)); };
v.onended = async () => {
  clearTimeout(timer);
  out.ended = true;
  out.played_s = v.currentTime;
  out.duration_s = v.duration;
  out.frames = v.getVideoPlaybackQuality().totalVideoFrames;
  out.audio_bytes = v.webkitAudioDecodedByteCount;
  try {
    const data = await (await fetch(src)).arrayBuffer();
    const ctx = new OfflineAudioContext(1, 48000, 48000);
    const audio = await ctx.decodeAudioData(data);
    out.decoded_audio_s = audio.duration;
  } catch (e) {
    out.error = 'decodeAudioData: ' + e;
  }
  done(out);
};
v.playbackRate = rate;
v.src = src;
v.play().catch((e) => fail('play(): ' + e));
"""


class QuietHandler(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args):
        pass


def main(files):
    root = os.path.commonpath([os.path.dirname(os.path.abspath(f)) for f in files])
    handler = functools.partial(QuietHandler, directory=root)
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    with open(os.path.join(root, "play.html"), "w") as f:
        f.write(PAGE)

    opts = webdriver.ChromeOptions()
    opts.binary_location = CHROMIUM
    for arg in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                "--autoplay-policy=no-user-gesture-required", "--mute-audio"):
        opts.add_argument(arg)
    driver = webdriver.Chrome(service=Service(DRIVER), options=opts)
    status = 0
    try:
        driver.set_script_timeout(90)
        driver.get("http://127.0.0.1:%d/play.html" % server.server_address[1])
        for f in files:
            rel = os.path.relpath(os.path.abspath(f), root)
            # twice the speed: the end is the same, the test half as long
            result = driver.execute_async_script(PLAY, rel, 2.0)
            print(json.dumps(result))
            if "error" in result:
                status = 1
    finally:
        driver.quit()
        server.shutdown()
    return status


if __name__ == "__main__":
    if len(sys.argv) < 2:
        print(__doc__ or "usage: chromium-play.py FILE...", file=sys.stderr)
        sys.exit(2)
    sys.exit(main(sys.argv[1:]))
