#!/usr/bin/python3
# SPDX-License-Identifier: LGPL-2.1-or-later
"""th-serve's Turing test over HTTP, without a browser: three viewers answer at once,
the server is killed with SIGKILL in the middle and started again on the same state
folder, and every answer it had acknowledged is in the results; each viewer goes on
where it was. Also: the table against the answers, a repeated answer keeps the first,
bad answers, the token (403), path traversal under /turing, 413, Range, bad
manifests and bad --make-turing-set command lines.

  test-turing-http.py BUILD_ROOT
Skipped (77) never: without GRID the set is made from the synthetic speaker."""
import json
import os
import random
import shutil
import subprocess
import sys
import tempfile
import threading

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from turing_test import TuringServer, Viewer, clip_set, fail, manifest, ok  # noqa: E402


def answer_all(viewer, acked, stop, rng):
    """Answers clips until done or stopped; ACKED gets (session, clip, answer) of each 200."""
    viewer.request("/turing")
    while not stop.is_set():
        try:
            status, nxt = viewer.json("/turing/next")
        except OSError:
            return
        if status != 200 or nxt.get("done"):
            return
        choice = rng.choice(["real", "synthetic"])
        try:
            status, reply = viewer.json("/turing/answer", {"clip": nxt["clip"], "answer": choice})
        except OSError:
            return  # the server died with this answer in flight: not acknowledged
        if status == 200 and reply and reply.get("stored"):
            acked.append((viewer.session(), nxt["clip"], reply["answer"]))


def results(server, viewer):
    status, res = viewer.json("/turing/results.json?token=" + server.token)
    if status != 200:
        fail("results.json with the right token: %d" % status)
    return res


def check_kill(build, set_dir, clips):
    state = tempfile.mkdtemp(prefix="th-turing-state-")
    try:
        rng = random.Random(3)
        viewers, acked = [], []
        with TuringServer(build, set_dir, state) as server:
            viewers = [Viewer(server.url) for _ in range(3)]
            stop = threading.Event()
            threads = [threading.Thread(target=answer_all, args=(v, acked, stop, rng))
                       for v in viewers]
            for t in threads:
                t.start()
            # kill -9 once some answers are in and others are coming
            while len(acked) < 8 and any(t.is_alive() for t in threads):
                threading.Event().wait(0.005)
            server.proc.kill()
            server.proc.wait()
            stop.set()
            for t in threads:
                t.join()
        n_acked = len(acked)
        if n_acked < 8:
            fail("only %d answers before the kill" % n_acked)
        ok("%d answers acknowledged, then kill -9" % n_acked)
        with TuringServer(build, set_dir, state) as server:
            for v in viewers:
                v.url = server.url.rstrip("/")
            res = results(server, viewers[0])
            stored = {(a["session"], a["clip"]): a for a in res["answer_list"]}
            for session, clip, answer in acked:
                a = stored.get((session, clip))
                if not a:
                    fail("acknowledged answer %s/%s lost after kill -9" % (session[:8], clip))
                if a["answer"] != answer or a["truth"] != clips[clip]["truth"]:
                    fail("answer %s/%s changed: %r" % (session[:8], clip, a))
            ok("all %d acknowledged answers are there after the restart (%d stored)"
               % (n_acked, len(stored)))
            # each viewer goes on where the store says it was, and finishes
            for v in viewers:
                mine = [a for a in res["answer_list"] if a["session"] == v.session()]
                status, nxt = v.json("/turing/next")
                if status != 200 or nxt["answered"] != len(mine):
                    fail("after the restart the viewer has %r, the store %d" % (nxt, len(mine)))
                stop = threading.Event()
                answer_all(v, acked, stop, rng)
                status, nxt = v.json("/turing/next")
                if not nxt["done"] or nxt["answered"] != len(clips):
                    fail("a viewer did not finish after the restart: %r" % nxt)
            ok("every viewer went on and answered all %d clips" % len(clips))
            check_table(results(server, viewers[0]), clips, 3)
    finally:
        shutil.rmtree(state, ignore_errors=True)


def check_table(res, clips, n_viewers):
    """The table recomputed here from the answer list."""
    answers = res["answer_list"]
    if res["answers"] != len(answers) or len(res["viewers"]) != n_viewers:
        fail("results count %d answers and %d viewers, the list %d"
             % (res["answers"], len(res["viewers"]), len(answers)))
    for cls in ("real", "synthetic"):
        mine = [a for a in answers if a["truth"] == cls]
        k = res["classes"][cls]
        correct = sum(a["answer"] == cls for a in mine)
        real = sum(a["answer"] == "real" for a in mine)
        if (k["shown"], k["correct"], k["judged_real"]) != (len(mine), correct, real):
            fail("%s: table %r, answers give shown %d correct %d judged real %d"
                 % (cls, k, len(mine), correct, real))
        if mine and abs(k["cir"] - correct / len(mine)) > 1e-9:
            fail("%s: CIR %r" % (cls, k["cir"]))
        if mine and not (k["cir_low"] <= k["cir"] <= k["cir_high"]):
            fail("%s: CIR outside its interval: %r" % (cls, k))
        if res["clips"][cls] != sum(c["truth"] == cls for c in clips.values()):
            fail("clips per class %r" % res["clips"])
    ok("the table matches the answers (CIR within its 95% interval)")


def check_requests(build, set_dir, clips):
    state = tempfile.mkdtemp(prefix="th-turing-state-")
    try:
        with TuringServer(build, set_dir, state, "--max-body", "2000") as server:
            v = Viewer(server.url)
            status, _, page = v.request("/turing")
            if status != 200 or b"turing.js" not in page or not v.session():
                fail("/turing: %d, cookie %r" % (status, v.session()))
            for path in ("/turing.js", "/turing.css"):
                status, _, _ = v.request(path)
                if status != 200:
                    fail("%s: %d" % (path, status))
            status, nxt = v.json("/turing/next")
            clip = nxt["clip"]
            # the order is the viewer's own and survives nothing but the store
            w = Viewer(server.url)
            w.request("/turing")
            orders = []
            for viewer in (v, w):
                seen = []
                for _ in range(3):
                    _, n = viewer.json("/turing/next")
                    seen.append(n["clip"])
                orders.append(seen)
            if orders[0][0] != clip or len(set(orders[0])) != 1:
                fail("/turing/next is not stable for one viewer: %r" % orders[0])
            # a clip plays: Range as browsers ask
            status, headers, data = v.request(nxt["url"], headers={"Range": "bytes=0-99"})
            if status != 206 or len(data) != 100 or headers["Content-Type"] != "video/webm":
                fail("clip with Range: %d %d %s" % (status, len(data), headers["Content-Type"]))
            status, _, data = v.request(nxt["url"])
            if status != 200 or data[:4] != b"\x1a\x45\xdf\xa3":
                fail("the clip is no WebM: %d" % status)
            # answers: the first stands, bad ones are refused with a reason
            status, r = v.json("/turing/answer", {"clip": clip, "answer": "real"})
            if status != 200 or not r["first"] or r["answer"] != "real":
                fail("first answer: %d %r" % (status, r))
            status, r = v.json("/turing/answer", {"clip": clip, "answer": "synthetic"})
            if status != 200 or r["first"] or r["answer"] != "real":
                fail("repeated answer: %d %r" % (status, r))
            _, n = v.json("/turing/next")
            if n["answered"] != 1 or n["clip"] == clip:
                fail("after one answer: %r" % n)
            for body, why in ((b"not json", "not JSON"), ({"clip": clip}, "no answer"),
                              ({"clip": "nope", "answer": "real"}, "unknown clip"),
                              ({"clip": clip, "answer": "maybe"}, "bad answer"),
                              ({"clip": 3, "answer": "real"}, "clip not a string")):
                status, r = v.json("/turing/answer", body)
                if status != 400 or not r or "error" not in r:
                    fail("%s: %d %r" % (why, status, r))
            status, r = Viewer(server.url).json("/turing/answer", {"clip": clip, "answer": "real"})
            if status != 400:
                fail("an answer without a session: %d" % status)
            status, r = v.json("/turing/answer", {"clip": n["clip"], "answer": "real"},
                               headers={"Origin": "http://evil.example"})
            if status != 403:
                fail("an answer from another site's page: %d" % status)
            status, _, _ = v.request("/turing/answer")
            if status != 405:
                fail("GET /turing/answer: %d" % status)
            status, _, _ = v.request("/turing/answer", b"x" * 5000)
            if status != 413:
                fail("a 5000-byte answer with --max-body 2000: %d" % status)
            ok("answers: first stands, bad ones 400, no session 400, other Origin 403, 405, 413")
            # the token
            for q in ("", "?token=", "?token=" + "0" * len(server.token),
                      "?token=" + server.token[:-1], "?token=" + server.token + "0"):
                for page in ("/turing/results", "/turing/results.json"):
                    status, _, body = v.request(page + q)
                    if status != 403 or b"judged" in body:
                        fail("%s%s: %d" % (page, q, status))
            status, headers, body = v.request("/turing/results?token=" + server.token)
            if status != 200 or b"judged real" not in body or headers["Cache-Control"] != "no-store":
                fail("results page with the token: %d" % status)
            ok("results: 403 for a missing, empty, wrong, short or long token; 200 with it")
            # nothing but the listed clips comes out of the set's folder
            for path in ("/turing/clip/manifest.json", "/turing/clip/..%2fmanifest.json",
                         "/turing/clip/%2e%2e/manifest.json", "/turing/clip/../manifest.json",
                         "/turing/clip/README.md", "/turing/clip/" + clips[clip]["file"],
                         "/turing/manifest.json", "/turing/..%2f..%2fetc%2fpasswd",
                         "/turing/clip/..%2f..%2f..%2fetc%2fpasswd", "/turing/clip/",
                         "/turing/clip/%00", "/turing/%2e%2e/%2e%2e/etc/passwd",
                         "/turing/clip/" + clip + "/..%2fmanifest.json"):
                status, _, body = v.request(path)
                if status == 200 or b'"truth"' in body or b"root:" in body:
                    fail("%s: %d %r" % (path, status, body[:80]))
            ok("path traversal under /turing refused (manifest, README, /etc/passwd)")
    finally:
        shutil.rmtree(state, ignore_errors=True)


def check_bad_sets(build, set_dir):
    serve = os.path.join(build, "tools", "th-serve")
    tmp = tempfile.mkdtemp(prefix="th-turing-bad-")
    try:
        def expect(rc, text, *args):
            r = subprocess.run([serve, *args], capture_output=True, text=True, timeout=60)
            if r.returncode != rc or text not in r.stderr:
                fail("th-serve %s: exit %d (expected %d), %r" % (" ".join(args), r.returncode, rc,
                                                                  r.stderr))
        expect(2, "not empty", "--make-turing-set", set_dir, "--recordings", set_dir)
        expect(2, "--recordings", "--make-turing-set", os.path.join(tmp, "new"))
        expect(1, "no recording nosuch", "--make-turing-set", os.path.join(tmp, "new"),
               "--recordings", set_dir, "--sentences", "nosuch")
        with open(os.path.join(set_dir, "manifest.json")) as f:
            good = json.load(f)
        bad_dir = os.path.join(tmp, "set")
        os.mkdir(bad_dir)
        for c in good["clips"]:
            shutil.copy(os.path.join(set_dir, c["file"]), bad_dir)
        outside = os.path.join(tmp, "outside.webm")
        shutil.copy(os.path.join(set_dir, good["clips"][0]["file"]), outside)
        os.symlink(outside, os.path.join(bad_dir, "link.webm"))
        cases = [
            ("../outside.webm", None, "a file name in the set"),
            ("link.webm", None, "not a regular file inside"),
            ("missing.webm", None, "missing"),
            (None, "maybe", "\"truth\""),
            (None, None, "used twice"),
        ]
        for i, (file, truth, text) in enumerate(cases):
            m = json.loads(json.dumps(good))
            if file:
                m["clips"][0]["file"] = file
            if truth:
                m["clips"][0]["truth"] = truth
            if not file and not truth:
                m["clips"][1]["id"] = m["clips"][0]["id"]
            with open(os.path.join(bad_dir, "manifest.json"), "w") as f:
                json.dump(m, f)
            expect(1, text, "--listen", "127.0.0.1:0", "--database", "random:300",
                   "--turing-dir", bad_dir, "--state-dir", os.path.join(tmp, "state"))
        with open(os.path.join(bad_dir, "manifest.json"), "w") as f:
            f.write("{\"clips\": [")
        expect(1, "manifest.json", "--listen", "127.0.0.1:0", "--database", "random:300",
               "--turing-dir", bad_dir, "--state-dir", os.path.join(tmp, "state"))
        # an answer file that is not ours
        with open(os.path.join(tmp, "state2"), "w"):
            pass
        os.mkdir(os.path.join(tmp, "state3"))
        with open(os.path.join(tmp, "state3", "turing-answers.sqlite"), "w") as f:
            f.write("not a database" * 20)
        expect(1, "not an answer database", "--listen", "127.0.0.1:0", "--database", "random:300",
               "--turing-dir", set_dir, "--state-dir", os.path.join(tmp, "state3"))
        ok("bad manifests (traversal, link out, missing, truth, duplicate id, broken JSON), a "
           "foreign answer file and bad --make-turing-set command lines: clear errors")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def check_clips(set_dir, clips):
    """Each clip as ffprobe sees it: VP8 + Opus WebM; the two clips of a sentence have
    the same size and last as long within two frames."""
    if not shutil.which("ffprobe"):
        fail("ffprobe is missing (ffmpeg: scripts/debian-packages.txt)")
    by_sentence = {}
    for c in clips.values():
        r = subprocess.run(["ffprobe", "-v", "error", "-show_entries",
                            "stream=codec_name,width,height:format=duration", "-of", "json",
                            os.path.join(set_dir, c["file"])], capture_output=True, text=True)
        info = json.loads(r.stdout or "{}")
        codecs = sorted(s["codec_name"] for s in info.get("streams", []))
        if r.returncode != 0 or codecs != ["opus", "vp8"]:
            fail("%s: ffprobe %d, streams %r" % (c["file"], r.returncode, codecs))
        video = [s for s in info["streams"] if s["codec_name"] == "vp8"][0]
        by_sentence.setdefault(c["sentence"], []).append(
            (c["truth"], video["width"], video["height"], float(info["format"]["duration"])))
    for sentence, pair in by_sentence.items():
        if sorted(p[0] for p in pair) != ["real", "synthetic"]:
            fail("sentence %s: clips %r" % (sentence, pair))
        if pair[0][1:3] != pair[1][1:3] or abs(pair[0][3] - pair[1][3]) > 0.08:
            fail("sentence %s: real and synthetic differ in size or length: %r" % (sentence, pair))
    ok("%d clips: VP8 + Opus; each sentence's real and synthetic clip alike in size and length"
       % len(clips))


def main():
    build = sys.argv[1]
    set_dir = clip_set(build)
    clips = manifest(set_dir)
    if len(clips) < 2 or {c["truth"] for c in clips.values()} != {"real", "synthetic"}:
        fail("the set has %d clips of %r" % (len(clips), {c["truth"] for c in clips.values()}))
    check_clips(set_dir, clips)
    check_bad_sets(build, set_dir)
    check_requests(build, set_dir, clips)
    check_kill(build, set_dir, clips)


main()
