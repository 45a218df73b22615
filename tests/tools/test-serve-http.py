#!/usr/bin/python3
# SPDX-License-Identifier: LGPL-2.1-or-later
"""th-serve without a browser: its command line, the HTTP rules (nothing outside
the served folder, 413/411 before a body is read, WebSocket Origin), the
signalling protocol and its errors, --max-sessions, one mapped database for all
sessions, and 100 connect/leave cycles without growth (sessions, RSS).

  test-serve-http.py BUILD_ROOT"""
import http.client
import os
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from th_serve_test import Server, WebSocket, fail, ok  # noqa: E402

CYCLES = 100


def get(port, path, method="GET", headers=None, body=None):
    c = http.client.HTTPConnection("127.0.0.1", port, timeout=20)
    c.putrequest(method, path, skip_accept_encoding=True)   # the path exactly as given
    for k, v in (headers or {}).items():
        c.putheader(k, v)
    c.endheaders(body)
    r = c.getresponse()
    data = r.read()
    c.close()
    return r.status, data


def command_line(build, database):
    serve = os.path.join(build, "tools", "th-serve")
    for args, want, text in (
            (["--listen", "nonsense"], 2, "is not ADDRESS:PORT"),
            (["--listen", "127.0.0.1:99999"], 2, "is not ADDRESS:PORT"),
            (["--max-sessions", "-1"], 2, "--max-sessions must be"),
            (["--video-codec", "mpeg2"], 2, "use h264 or vp8"),
            (["--stun", "http://x"], 2, "no stun://"),
            (["--database", "/nonexistent/speaker.thdb"], 1, "/nonexistent/speaker.thdb")):
        full = args if "--database" in args else args + ["--database", database]
        r = subprocess.run([serve, *full], capture_output=True, text=True, timeout=30)
        if r.returncode != want or text not in r.stderr:
            fail("th-serve %s: exit %d, %r (expected %d and %r)" % (
                " ".join(args), r.returncode, r.stderr, want, text))
        ok("th-serve %s -> %d: %s" % (" ".join(args), want, r.stderr.strip().splitlines()[0]))


def http_rules(server):
    port = server.port
    status, page = get(port, "/")
    if status != 200 or b"th-serve.js" not in page:
        fail("/ answered %d" % status)
    for path in ("/th-serve.js", "/th-serve.css"):
        status, _ = get(port, path)
        if status != 200:
            fail("%s answered %d" % (path, status))
    for path in ("/../../../../etc/passwd", "/%2e%2e/%2e%2e/%2e%2e/etc/passwd",
                 "/..%2f..%2f..%2fetc%2fpasswd", "/serve/../../th-serve", "/.hidden",
                 "/..\\..\\etc\\passwd", "/index.html%00.js",
                 "//etc/passwd", "/nonexistent.html"):
        status, data = get(port, path)
        # libsoup itself refuses some (400) before a handler sees them
        if status not in (400, 404) or b"root:" in data:
            fail("GET %s answered %d" % (path, status))
    ok("nothing outside the served folder: traversal, encoded dots and slashes, hidden, "
       "NUL, backslashes -> 404 (or libsoup's 400)")
    status, _ = get(port, "/", method="DELETE")
    if status != 405:
        fail("DELETE / answered %d" % status)

    # 413 before the body is read: the server answers after the headers alone
    c = http.client.HTTPConnection("127.0.0.1", port, timeout=10)
    c.putrequest("POST", "/turing/answer")
    c.putheader("Content-Length", str(100 * 1024 * 1024))
    c.endheaders()
    r = c.getresponse()
    text = r.read()
    c.close()
    if r.status != 413 or b"at most 65536 bytes" not in text:
        fail("a 100 MiB body announced: %d %r" % (r.status, text[:200]))
    ok("a 100 MiB body is refused from its headers: 413 “%s”"
       % text.decode().split("<p>")[1].split("</p>")[0])
    status, _ = get(port, "/x", method="POST", headers={"Transfer-Encoding": "chunked"},
                    body=b"5\r\nhello\r\n0\r\n\r\n")
    if status != 411:
        fail("a chunked body answered %d" % status)
    ok("a body of unknown length (chunked) -> 411")

    # WebSocket peers from our own pages only
    bad = WebSocket(port, origin="http://evil.example")
    if bad.status != 403:
        fail("a WebSocket from http://evil.example answered %d" % bad.status)
    bad.close()
    good = WebSocket(port, origin="http://127.0.0.1:%d" % port)
    if good.status != 101:
        fail("a WebSocket from our own origin answered %d" % good.status)
    good.recv_type("hello")
    good.close()
    # an IPv6 page: GUri drops the brackets that Host keeps
    v6 = WebSocket(port, origin="http://[::1]:%d" % port, host="[::1]:%d" % port)
    v6_other = WebSocket(port, origin="http://[::2]:%d" % port, host="[::1]:%d" % port)
    if v6.status != 101 or v6_other.status != 403:
        fail("IPv6 origins: our page %d, another %d" % (v6.status, v6_other.status))
    v6.close()
    v6_other.close()
    ok("WebSocket Origin: another site 403, our page 101 (IPv6 too)")
    server.wait_sessions(0)


def protocol(server):
    ws = WebSocket(server.port)
    hello = ws.recv_type("hello")
    if hello.get("iceServers") != []:
        fail("hello without --stun names ICE servers: %r" % hello)
    offer = ws.recv_type("offer")
    sdp = offer["sdp"]
    for want in ("m=video", "m=audio", "H264", "OPUS", "a=group:BUNDLE", "a=sendonly"):
        if want not in sdp:
            fail("the offer lacks %r" % want)
    ok("hello, then an offer: H.264 + Opus, bundled, send-only")

    def expect_error(message, text, raw=None):
        if raw is not None:
            ws.send(raw=raw)
        else:
            ws.send(message)
        err = ws.recv_type("error")
        if text not in err["message"]:
            fail("%r: error %r lacks %r" % (message or raw, err["message"], text))
        ok("%s -> error “%s”" % (str(message or raw)[:40], err["message"]))

    expect_error(None, "JSON objects", raw=b"not json {")
    expect_error(None, "JSON objects", raw=b"[1, 2]")
    expect_error({"type": "fly"}, "unknown message type")
    expect_error({"type": "say", "text": 5}, "needs a \"text\" string")
    expect_error({"type": "say", "text": "x" * 2001}, "at most 2000")
    expect_error({"type": "say", "text": "  "}, "nothing to say")
    expect_error({"type": "voice", "language": "xx"}, "xx")
    expect_error({"type": "voice", "rate": 5000}, "5000")
    expect_error({"type": "ice", "candidate": "candidate:1 1 UDP 1 127.0.0.1 9 typ host",
                  "sdpMLineIndex": 99}, "0..16")
    ws.send({"type": "voice", "language": "de", "voice": "f2", "rate": 160})
    v = ws.recv_type("voice")
    if v["voice"] != "de+f2" or v["rate"] != 160:
        fail("voice de f2 160: %r" % v)
    ok("voice de f2 at 160 wpm -> %s" % v["voice"])
    # the head speaks without a browser's answer too (the pipeline runs)
    ws.send({"type": "say", "text": "Guten Tag."})
    saying = ws.recv_type("saying")
    done = ws.recv_type("done", timeout=30)
    if saying["text"] != "Guten Tag." or done["interrupted"] or done["frames"] < 5:
        fail("say: %r then %r" % (saying, done))
    ok("say “Guten Tag.”: %d frames, done" % done["frames"])
    # the rate reaches the speech: slow speech has more frames than fast
    frames = {}
    for rate in (450, 80):
        ws.send({"type": "voice", "language": "en", "rate": rate})
        ws.recv_type("voice")
        ws.send({"type": "say", "text": "Good morning, everyone."})
        frames[rate] = ws.recv_type("done", timeout=30)["frames"]
    if not frames[80] > 2 * frames[450] > 0:
        fail("“Good morning, everyone.” at 80 wpm: %d frames, at 450: %d" % (frames[80], frames[450]))
    ok("the rate is spoken: %d frames at 80 wpm, %d at 450" % (frames[80], frames[450]))
    # a message above the WebSocket limit ends the connection, not the server
    ws.send(raw=b'{"type":"say","text":"' + b"a" * 100000 + b'"}')
    ws.sock.settimeout(10)
    try:
        while True:
            m = ws.recv()
            if isinstance(m, tuple):
                break
    except (EOFError, OSError):
        m = ("close", 0, "")
    ws.close()
    server.wait_sessions(0)
    ok("a 100 kB message closes that WebSocket (%d %s); the session ends" % (m[1], m[2]))


def busy_and_shared_database(server):
    a, b = WebSocket(server.port), WebSocket(server.port)
    a.recv_type("offer")
    b.recv_type("offer")
    c = WebSocket(server.port)
    busy = c.recv_type("busy")
    closed = c.recv()
    if "in use" not in busy["message"] or closed[:3] != ("close", 1008, "busy"):
        fail("a third session beyond --max-sessions 2: %r, %r" % (busy, closed))
    c.close()
    status, page = get(server.port, "/")
    if status != 503 or b"in use" not in page:
        fail("/ while full answered %d" % status)
    ok("beyond --max-sessions 2: busy (WebSocket close 1008 “busy”, / 503): “%s”" % busy["message"])
    real = os.path.realpath(server.database)
    with open("/proc/%d/maps" % server.proc.pid) as f:
        maps = [line for line in f if line.rstrip().endswith(real)]
    if len(maps) != 1:
        fail("two sessions map the database %d times:\n%s" % (len(maps), "".join(maps)))
    ok("two sessions, one mapping of the database")
    a.close()
    b.close()
    server.wait_sessions(0)


def cycles(server):
    def cycle():
        ws = WebSocket(server.port)
        ws.recv_type("offer")
        ws.close()

    for _ in range(10):
        cycle()
    server.wait_sessions(0)
    time.sleep(0.5)
    rss0 = server.rss_kib()
    started0 = server.status()["started"]
    t0 = time.time()
    for _ in range(CYCLES):
        cycle()
    server.wait_sessions(0)
    time.sleep(0.5)
    rss1 = server.rss_kib()
    st = server.status()
    if st["started"] - started0 != CYCLES:
        fail("%d sessions started in %d cycles" % (st["started"] - started0, CYCLES))
    # every pipeline finalized (its pads' probes hold the session)
    if st["allocated"] != 0:
        fail("%d sessions never freed after %d cycles" % (st["allocated"], CYCLES))
    grown = rss1 - rss0
    # AddressSanitizer keeps freed memory in its quarantine (256 MiB): RSS tells
    # nothing there, the freed sessions still do
    if grown > 8 * 1024 and not server.sanitized:
        fail("RSS grew by %d KiB over %d connect/leave cycles (%d -> %d KiB)"
             % (grown, CYCLES, rss0, rss1))
    ok("%d connect/leave cycles in %.1f s: no session left, all freed, RSS %d -> %d KiB (%+d KiB)"
       % (CYCLES, time.time() - t0, rss0, rss1, grown))


def main():
    build = sys.argv[1]
    with Server(build, "--max-sessions", "2") as server:
        command_line(build, server.database)
        http_rules(server)
        protocol(server)
        busy_and_shared_database(server)
        cycles(server)
    ok("th-serve stopped on SIGTERM with exit 0")


if __name__ == "__main__":
    main()
