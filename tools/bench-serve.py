#!/usr/bin/python3
# SPDX-License-Identifier: LGPL-2.1-or-later
"""th-serve's figures (a benchmark, not a timed test):

1. latency: text submitted in the page -> the utterance's first speaking frame on
   screen in headless Chromium (requestVideoFrameCallback, matched by RTP
   timestamp), median over 10 sentences, loopback;
2. capacity: concurrent sessions, each speaking all the time, until a session sends
   fewer than 24 of its 25 frames per second (the peers: webrtcbin in this process,
   receiving to fakesink without decoding, as a browser elsewhere would);
3. memory: th-serve's RSS per running session.

  tools/bench-serve.py BUILD_ROOT [--database speaker.thdb] [--max 8]
Default database: the default speaker (640x480, 25 fps)."""
import argparse
import os
import statistics
import sys
import threading
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests", "tools"))
from th_serve_test import Server, WebSocket  # noqa: E402

SENTENCES = [
    "Hello, how are you today?",
    "The weather is fine this morning.",
    "Please take a seat and wait a moment.",
    "Your appointment is at ten o'clock.",
    "Thank you for your patience.",
    "The train leaves from platform four.",
    "Could you spell your name, please?",
    "We are open from nine to five.",
    "Have a nice day and see you soon.",
    "Is there anything else I can do for you?",
]


def default_database():
    cache = os.environ.get("TH_CACHE_DIR") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.expanduser("~/.cache"), "talkinghead")
    found = sorted(f for f in os.listdir(cache) if f.startswith("default-speaker") and
                   f.endswith(".thdb")) if os.path.isdir(cache) else []
    if not found:
        sys.exit("no default speaker in %s: run bash scripts/say.sh Hello -o /tmp/x.mp4 once, "
                 "or give --database" % cache)
    return os.path.join(cache, found[-1])


def latency(build, database):
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service
    from selenium.webdriver.common.by import By
    opts = webdriver.ChromeOptions()
    opts.binary_location = "/usr/bin/chromium"
    for flag in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                 "--autoplay-policy=no-user-gesture-required"):
        opts.add_argument(flag)
    with Server(build, "--max-sessions", "1", database=database) as server:
        drv = webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=opts)
        try:
            drv.get(server.url)
            deadline = time.time() + 30
            while drv.execute_script("return window.thServe.pc && "
                                     "window.thServe.pc.connectionState") != "connected":
                if time.time() > deadline:
                    sys.exit("no WebRTC connection")
                time.sleep(0.1)
            time.sleep(2)
            for i, text in enumerate(SENTENCES):
                box = drv.find_element(By.ID, "text")
                box.send_keys(text)
                drv.find_element(By.ID, "say").click()
                deadline = time.time() + 30
                while drv.execute_script(
                        "return window.thServe.events.filter((m) => m.type === 'done').length") <= i:
                    if time.time() > deadline:
                        sys.exit("sentence %d never ended" % i)
                    time.sleep(0.05)
                time.sleep(0.5)
            lat = drv.execute_script("return window.thServe.latencies;")
        finally:
            drv.quit()
    return lat


class GstPeer:
    """A WebRTC peer of th-serve: webrtcbin receiving to fakesink (no decoding)."""

    def __init__(self, port):
        import gi
        gi.require_version("Gst", "1.0")
        gi.require_version("GstWebRTC", "1.0")
        gi.require_version("GstSdp", "1.0")
        from gi.repository import Gst, GstSdp, GstWebRTC
        self.Gst, self.GstSdp, self.GstWebRTC = Gst, GstSdp, GstWebRTC
        Gst.init(None)
        self.lock = threading.Lock()
        self.ws = WebSocket(port)
        self.pipe = Gst.Pipeline()
        self.webrtc = Gst.ElementFactory.make("webrtcbin")
        self.webrtc.set_property("bundle-policy", "max-bundle")
        self.pipe.add(self.webrtc)
        self.webrtc.connect("on-ice-candidate", self.on_ice)
        self.webrtc.connect("pad-added", self.on_pad)
        self.pipe.set_state(Gst.State.PLAYING)
        self.thread = threading.Thread(target=self.read, daemon=True)
        self.thread.start()

    def send(self, obj):
        with self.lock:
            self.ws.send(obj)

    def on_ice(self, _, mline, candidate):
        self.send({"type": "ice", "candidate": candidate, "sdpMLineIndex": mline})

    def on_pad(self, _, pad):
        sink = self.Gst.ElementFactory.make("fakesink")
        sink.set_property("sync", False)
        self.pipe.add(sink)
        sink.sync_state_with_parent()
        pad.link(sink.get_static_pad("sink"))

    def on_answer(self, promise, _):
        reply = promise.get_reply()
        answer = reply.get_value("answer")
        self.webrtc.emit("set-local-description", answer, None)
        self.send({"type": "answer", "sdp": answer.sdp.as_text()})

    def read(self):
        Gst, GstSdp, GstWebRTC = self.Gst, self.GstSdp, self.GstWebRTC
        self.ws.sock.settimeout(None)
        try:
            while True:
                m = self.ws.recv()
                if isinstance(m, tuple):
                    return
                if m["type"] == "offer":
                    _, sdp = GstSdp.SDPMessage.new_from_text(m["sdp"])
                    offer = GstWebRTC.WebRTCSessionDescription.new(GstWebRTC.WebRTCSDPType.OFFER, sdp)
                    self.webrtc.emit("set-remote-description", offer, None)
                    self.webrtc.emit("create-answer", None,
                                     Gst.Promise.new_with_change_func(self.on_answer, None))
                elif m["type"] == "ice" and m["candidate"]:
                    self.webrtc.emit("add-ice-candidate", m["sdpMLineIndex"], m["candidate"])
        except (EOFError, OSError):
            return

    def close(self):
        with self.lock:
            self.ws.close()
        self.pipe.set_state(self.Gst.State.NULL)


def cpu_seconds(pid):
    """User + system CPU seconds of process PID so far."""
    with open("/proc/%d/stat" % pid) as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def capacity(build, database, most):
    results = []
    with Server(build, "--max-sessions", str(most), database=database) as server:
        time.sleep(1)
        rss0 = server.rss_kib()
        peers = []
        for n in range(1, most + 1):
            peers.append(GstPeer(server.port))
            for p in peers:
                p.send({"type": "say", "text": " ".join(SENTENCES * 3)})
            time.sleep(3)     # the new one settles
            a = server.status()["frames_sent"]
            c0 = cpu_seconds(server.proc.pid)
            t0 = time.time()
            time.sleep(5)
            b = server.status()["frames_sent"]
            dt = time.time() - t0
            cpu = (cpu_seconds(server.proc.pid) - c0) / dt / n
            fps = [(b[k] - a[k]) / dt for k in b if k in a]
            rss = server.rss_kib()
            results.append((n, min(fps), statistics.mean(fps), (rss - rss0) / n / 1024,
                            100 * cpu, os.getloadavg()[0]))
            print("  %d sessions: %.1f fps the slowest, %.1f on average; RSS %.1f MiB and "
                  "%.0f %% of a core per session; load average %.1f" % results[-1], flush=True)
            if min(fps) < 24:
                break
        for p in peers:
            p.close()
    return results


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("build")
    ap.add_argument("--database")
    ap.add_argument("--max", type=int, default=8)
    ap.add_argument("--skip-browser", action="store_true")
    args = ap.parse_args()
    database = args.database or default_database()
    print("th-serve benchmark: %s, %d cores" % (database, os.cpu_count()), flush=True)
    if not args.skip_browser:
        lat = latency(args.build, database)
        print("latency, text submitted -> first speaking frame on screen (Chromium, loopback): "
              "median %.0f ms over %d sentences (min %.0f, max %.0f; goal <= 300 ms)"
              % (statistics.median(lat), len(lat), min(lat), max(lat)), flush=True)
    print("capacity (every session speaking all the time):", flush=True)
    res = capacity(args.build, database, args.max)
    full = [r for r in res if r[1] >= 24]
    # the first session carries what is loaded once (plugins, codecs, the mapping)
    last = res[-1]
    extra = ((last[3] * last[0] - res[0][3]) / (last[0] - 1)) if last[0] > 1 else res[0][3]
    print("sessions at 25 fps before frames drop: %d (on this machine, load average %.1f); "
          "memory: %.1f MiB for the first session, %.1f MiB for each further one; CPU per "
          "speaking session %.0f %% of a core (%d cores: about %.1f sessions if nothing else ran)"
          % (full[-1][0] if full else 0, last[5], res[0][3], extra, res[0][4], os.cpu_count(),
             os.cpu_count() * 100 / res[0][4] if res[0][4] > 0 else 0))


if __name__ == "__main__":
    main()
