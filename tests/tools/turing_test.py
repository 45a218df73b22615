# SPDX-License-Identifier: LGPL-2.1-or-later
"""What the Turing test's tests share: the clip set (made once per build by
th-serve --make-turing-set from GRID, or from the synthetic default speaker's
recordings where GRID is absent), th-serve with --turing-dir and its token, and a
viewer with its own cookie."""
import fcntl
import json
import os
import re
import subprocess
import urllib.error
import urllib.request
import http.cookiejar

from th_serve_test import Server, fail, ok  # noqa: F401

SENTENCES = 5  # 10 clips


def grid_dir():
    d = os.environ.get("TH_GRID_DIR") or os.path.join(
        os.environ.get("TH_SOURCE_DIR", "."), "..", "shared", "grid-s1")
    return d if os.path.isfile(os.path.join(d, "transcripts.tsv")) else None


def default_speaker(build):
    say = os.path.join(build, "tools", "th-say")
    return subprocess.run([say, "--default-speaker"], check=True, capture_output=True,
                          text=True).stdout.strip()


def first_ids(recordings, n):
    ids = []
    with open(os.path.join(recordings, "transcripts.tsv")) as f:
        for line in f:
            if "\t" in line and not line.startswith(("#", "id\t")):
                ids.append(line.split("\t")[0])
    return ids[:n]


def clip_set(build):
    """The set in BUILD/tests/turing-set-grid (or -synthetic without GRID), made once;
    a lock keeps parallel tests apart."""
    out = os.path.join(build, "tests", "turing-set-" + ("grid" if grid_dir() else "synthetic"))
    with open(out + ".lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if os.path.isfile(os.path.join(out, "manifest.json")):
            return out
        subprocess.run(["rm", "-rf", out], check=True)
        db = default_speaker(build)
        recordings = grid_dir()
        if recordings:
            ok("clip set from GRID %s" % recordings)
        else:
            # no GRID: the synthetic default speaker's own recordings (made with it)
            rec = subprocess.run([os.path.join(build, "tools", "th-record-synthetic"),
                                  "--default-speaker"], check=True, capture_output=True,
                                 text=True).stdout.strip()
            recordings = rec
            ok("GRID absent: clip set from the synthetic speaker's recordings %s" % rec)
        ids = first_ids(recordings, SENTENCES)
        r = subprocess.run([os.path.join(build, "tools", "th-serve"), "--make-turing-set", out,
                            "--database", db, "--recordings", recordings,
                            "--sentences", ",".join(ids), "--seed", "7", "-q"],
                           capture_output=True, text=True)
        if r.returncode != 0:
            subprocess.run(["rm", "-rf", out])
            fail("th-serve --make-turing-set failed (%d): %s" % (r.returncode, r.stderr))
        return out


def manifest(set_dir):
    with open(os.path.join(set_dir, "manifest.json")) as f:
        return {c["id"]: c for c in json.load(f)["clips"]}


class TuringServer(Server):
    """th-serve with the Turing test; .token from its second line."""

    def __init__(self, build, set_dir, state_dir, *args):
        super().__init__(build, "--turing-dir", set_dir, "--state-dir", state_dir, *args)
        line = self.proc.stdout.readline()
        m = re.search(r"results \S+\?token=([0-9a-f]+)", line)
        if not m:
            self.stop()
            fail("th-serve printed no results token: %r; log: %s" % (line, self.log_text()))
        self.token = m.group(1)


class Viewer:
    """One browser's cookie jar."""

    def __init__(self, url):
        self.url = url.rstrip("/")
        self.jar = http.cookiejar.CookieJar()
        self.opener = urllib.request.build_opener(urllib.request.HTTPCookieProcessor(self.jar))

    def request(self, path, body=None, headers=None, method=None):
        """(status, headers, bytes); HTTP errors are answers too."""
        data = body if body is None or isinstance(body, bytes) else json.dumps(body).encode()
        h = {"Content-Type": "application/json"} if data is not None else {}
        h.update(headers or {})
        req = urllib.request.Request(self.url + path, data=data, headers=h, method=method)
        try:
            with self.opener.open(req, timeout=30) as r:
                return r.status, r.headers, r.read()
        except urllib.error.HTTPError as e:
            return e.code, e.headers, e.read()

    def json(self, path, body=None, **kw):
        status, _, data = self.request(path, body, **kw)
        try:
            return status, json.loads(data)
        except ValueError:
            return status, None

    def session(self):
        for c in self.jar:
            if c.name == "th_turing":
                return c.value
        return None
