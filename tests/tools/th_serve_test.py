# SPDX-License-Identifier: LGPL-2.1-or-later
"""What th-serve's tests share: starting the server on a free port, a minimal
WebSocket client (the standard library has none), /status and RSS."""
import base64
import json
import os
import re
import socket
import struct
import subprocess
import sys
import tempfile
import time
import urllib.request

SKIP = 77


def fail(message):
    print("FAIL: " + message, file=sys.stderr)
    sys.exit(1)


def ok(message):
    print("ok: " + message, flush=True)


class Server:
    """th-serve on 127.0.0.1 and a free port, stopped (SIGTERM) on exit."""

    def __init__(self, build, *args, database=None):
        self.build = build
        self.tmp = tempfile.TemporaryDirectory(prefix="th-serve-test-")
        self.database = database or os.environ.get("TH_DATABASE")
        if not self.database:
            self.database = os.path.join(self.tmp.name, "random.thdb")
            subprocess.run([os.path.join(build, "tools", "th-db"), "make-random",
                            self.database, "--units", "300"], check=True,
                           stdout=subprocess.DEVNULL)
        env = dict(os.environ)
        env.setdefault("GST_PLUGIN_PATH_1_0", os.path.join(build, "plugins"))
        env.setdefault("GST_REGISTRY_1_0", os.path.join(self.tmp.name, "registry.bin"))
        # a sanitizer build's plugin cannot load into the (uninstrumented) plugin
        # scanner: scan in process, as the shell tests do
        ldd = subprocess.run(["ldd", os.path.join(build, "tools", "th-serve")],
                             capture_output=True, text=True).stdout
        # a GLib critical (a reference dropped twice ...) ends th-serve: the test fails
        env["G_DEBUG"] = "fatal-criticals"
        self.sanitized = "libasan" in ldd
        if self.sanitized:
            env["GST_REGISTRY_FORK"] = "no"
        self.log = open(os.path.join(self.tmp.name, "server.log"), "w+")
        self.proc = subprocess.Popen(
            [os.path.join(build, "tools", "th-serve"), "--listen", "127.0.0.1:0",
             "--database", self.database, *args],
            stdout=subprocess.PIPE, stderr=self.log, text=True, env=env)
        line = self.proc.stdout.readline()
        m = re.search(r"http://127\.0\.0\.1:(\d+)/", line)
        if not m:
            self.stop()
            fail("th-serve printed no address: %r; its log: %s" % (line, self.log_text()))
        self.port = int(m.group(1))
        self.url = "http://127.0.0.1:%d/" % self.port

    def log_text(self):
        self.log.flush()
        self.log.seek(0)
        return self.log.read()

    def status(self):
        with urllib.request.urlopen(self.url + "status", timeout=10) as r:
            return json.load(r)

    def rss_kib(self):
        with open("/proc/%d/status" % self.proc.pid) as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1])
        return 0

    def wait_sessions(self, n, timeout=20):
        deadline = time.time() + timeout
        while time.time() < deadline:
            if self.status()["sessions"] == n:
                return
            time.sleep(0.05)
        fail("th-serve still has %d sessions, expected %d" % (self.status()["sessions"], n))

    def stop(self):
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                rc = self.proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                fail("th-serve did not stop within 20 s of SIGTERM")
            if rc != 0:
                fail("th-serve exited %d on SIGTERM; log: %s" % (rc, self.log_text()))

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.stop()
        self.tmp.cleanup()


class WebSocket:
    """Just enough of RFC 6455 for text messages: client frames masked."""

    def __init__(self, port, path="/ws", origin=None, timeout=20, host=None):
        self.sock = socket.create_connection(("127.0.0.1", port), timeout=timeout)
        key = base64.b64encode(os.urandom(16)).decode()
        head = ("GET %s HTTP/1.1\r\nHost: %s\r\nUpgrade: websocket\r\n"
                "Connection: Upgrade\r\nSec-WebSocket-Key: %s\r\n"
                "Sec-WebSocket-Version: 13\r\n" % (path, host or "127.0.0.1:%d" % port, key))
        if origin:
            head += "Origin: %s\r\n" % origin
        self.sock.sendall((head + "\r\n").encode())
        self.buf = b""
        while b"\r\n\r\n" not in self.buf:
            chunk = self.sock.recv(4096)
            if not chunk:
                break
            self.buf += chunk
        header, _, self.buf = self.buf.partition(b"\r\n\r\n")
        self.status = int(header.split()[1]) if header else 0

    def send(self, obj=None, raw=None, opcode=1):
        data = raw if raw is not None else json.dumps(obj).encode()
        mask = os.urandom(4)
        n = len(data)
        if n < 126:
            head = struct.pack("!BB", 0x80 | opcode, 0x80 | n)
        elif n < 65536:
            head = struct.pack("!BBH", 0x80 | opcode, 0x80 | 126, n)
        else:
            head = struct.pack("!BBQ", 0x80 | opcode, 0x80 | 127, n)
        body = bytes(b ^ mask[i % 4] for i, b in enumerate(data))
        self.sock.sendall(head + mask + body)

    def _read(self, n):
        while len(self.buf) < n:
            chunk = self.sock.recv(65536)
            if not chunk:
                raise EOFError("closed")
            self.buf += chunk
        out, self.buf = self.buf[:n], self.buf[n:]
        return out

    def recv(self, deadline=None):
        """The next message: a dict (text), ("close", code, reason), or raises EOFError
        (closed) or TimeoutError (past DEADLINE, a time.time(); pings do not count)."""
        while True:
            if deadline is not None:
                left = deadline - time.time()
                if left <= 0:
                    raise TimeoutError("no message in time")
                self.sock.settimeout(left)
            b0, b1 = self._read(2)
            n = b1 & 0x7F
            if n == 126:
                n = struct.unpack("!H", self._read(2))[0]
            elif n == 127:
                n = struct.unpack("!Q", self._read(8))[0]
            data = self._read(n)
            op = b0 & 0x0F
            if op == 1:
                return json.loads(data)
            if op == 8:
                code = struct.unpack("!H", data[:2])[0] if len(data) >= 2 else 0
                return ("close", code, data[2:].decode(errors="replace"))
            if op == 9:   # ping: pong
                self.send(raw=data, opcode=10)

    def recv_type(self, kind, timeout=20):
        """Messages until one of type KIND (returned); the others are kept in .seen."""
        deadline = time.time() + timeout
        self.seen = getattr(self, "seen", [])
        while True:
            try:
                m = self.recv(deadline)
            except TimeoutError:
                fail("no %r message within %d s (got %r)" % (kind, timeout, self.seen[-3:]))
            if isinstance(m, tuple):
                fail("the WebSocket closed (%d %s) waiting for %r" % (m[1], m[2], kind))
            self.seen.append(m)
            if m.get("type") == kind:
                return m

    def close(self):
        try:
            self.send(raw=struct.pack("!H", 1000), opcode=8)
        except OSError:
            pass
        self.sock.close()
