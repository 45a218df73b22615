#!/usr/bin/env bash
# SPDX-License-Identifier: LGPL-2.1-or-later
# th-say's input as users give it: non-ASCII text and paths (output name, database
# folder), a voice that tries to inject pipeline text, languages and voices
# (unknown ones are an error, exit 2), --rate out of range, no display for --play,
# live lines that are not UTF-8, a bad database with its reason.
#   test-th-say-input.sh BUILD_ROOT SOURCE_ROOT
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
source "$here/th-shell-env.sh" "$1"
say=$build/tools/th-say
command -v ffprobe >/dev/null || fail "ffprobe missing (Debian package ffmpeg, scripts/debian-packages.txt)"

expect () { # STATUS PATTERN COMMAND...: exit status STATUS, message matching PATTERN
  local want=$1 pattern=$2 rc=0 err
  shift 2
  err=$(timeout -k 10 60 "$@" 2>&1) || rc=$?
  [[ $rc == "$want" ]] || fail "$* exited $rc, expected $want ($err)"
  grep -q -- "$pattern" <<<"$err" || fail "$*: message “$err” lacks “$pattern”"
  echo "ok: $* -> $rc: $(grep -m1 -- "$pattern" <<<"$err")"
}
# seconds FILE: the container's duration
seconds () { ffprobe -v error -show_entries format=duration -of csv=p=0 "$1"; }

# non-ASCII text is spoken as text (g_strescape made octal digits of it, read aloud:
# "café" lasted 3 s), into a path with spaces and non-ASCII, from a database there
mkdir -p "$dir/Données du locuteur"
cp "$TH_DATABASE" "$dir/Données du locuteur/voix été.thdb"
db="$dir/Données du locuteur/voix été.thdb"
out=$("$say" "café" --language fr --database "$db" -o "$dir/grüße dir.mp4")
[[ $out == "$dir/grüße dir.mp4" && -s "$dir/grüße dir.mp4" ]] || fail "non-ASCII output name: “$out”"
d=$(seconds "$dir/grüße dir.mp4")
awk -v d="$d" 'BEGIN { exit !(d > 0.3 && d < 1.5) }' || fail "“café” lasted $d s (octal digits read aloud?)"
echo "ok: “café” in French, $d s, to “grüße dir.mp4” from “Données du locuteur/”"
"$say" "東京" --language ja --database "$db" -o "$dir/東京.webm" >/dev/null
d=$(seconds "$dir/東京.webm")
awk -v d="$d" 'BEGIN { exit !(d > 0.3 && d < 2.5) }' || fail "“東京” lasted $d s"
echo "ok: “東京” in Japanese, $d s"
"$say" "你好" --voice cmn+m1 --database "$db" -o "$dir/nihao.mkv" >/dev/null
echo "ok: --voice cmn+m1 “你好”"

# a text from a file (or stdin), spoken sentence by sentence
printf 'Ça va? Très bien.\nÀ bientôt!\n' >"$dir/texte été.txt"
"$say" --text-file "$dir/texte été.txt" --language fr --database "$db" -o "$dir/file.webm" >/dev/null
printf 'Hello there. Good bye.' | "$say" --text-file - --database "$db" -o "$dir/stdin.webm" >/dev/null
d=$(seconds "$dir/file.webm")
awk -v d="$d" 'BEGIN { exit !(d > 1.0) }' || fail "--text-file: only $d s"
echo "ok: --text-file (a non-ASCII name, three sentences: $d s) and --text-file -"
expect 2 "not both" "$say" "Hello" --text-file "$dir/texte été.txt" --database "$db" -o "$dir/x.mp4"

# a quote in --voice is a voice name, not pipeline text
expect 2 "unknown --voice" "$say" "Hello" --voice 'en" text="other words' --database "$db" -o "$dir/x.mp4"
[[ ! -e $dir/x.mp4 ]] || fail "the injected voice made a file"

# languages and voices: --voice en-us is the language en-us, unknown ones are errors
"$say" "Guten Tag" --language de --voice f2 --database "$db" -o "$dir/de.webm" >/dev/null
"$say" "Hello" --voice en-us --database "$db" -o "$dir/us.webm" >/dev/null
expect 2 "unknown --language" "$say" "Hello" --language xx --database "$db" -o "$dir/x.mp4"
expect 2 "no voice variant \"nonsense\"" "$say" "Hello" --voice nonsense --database "$db" -o "$dir/x.mp4"
expect 2 "contradicts --language de" "$say" "Hello" --language de --voice fr --database "$db" -o "$dir/x.mp4"
expect 2 "outside 80..450" "$say" "Hello" --rate 1000 --database "$db" -o "$dir/x.mp4"
expect 2 "outside 80..450" "$say" "Hello" --rate -5 --database "$db" -o "$dir/x.mp4"
expect 2 "not UTF-8" "$say" $'caf\xe9' --database "$db" -o "$dir/x.mp4"
expect 2 "needs --timing FILE or --transcript" "$say" --audio "$dir/a.wav" --database "$db" -o "$dir/x.mp4"

# a damaged database: the reason, not only "Could not open"
head -c 3000 "$TH_DATABASE" >"$dir/short.thdb"
expect 1 "Could not open the speaker database.*: .*3000" "$say" "Hello" --database "$dir/short.thdb" -o "$dir/x.webm"

# --play without a display: a clear message (autovideosink picked DirectFB and crashed)
expect 1 "no display.*use -o FILE" env -u DISPLAY -u WAYLAND_DISPLAY "$say" "Hello" --database "$db" --play
expect 1 "no display.*use -o FILE" env -u DISPLAY -u WAYLAND_DISPLAY TH_DATABASE="$db" \
  bash "$2/pipelines/window.sh" Hello
expect 1 "no display.*use -o FILE" env -u DISPLAY -u WAYLAND_DISPLAY TH_DATABASE="$db" \
  bash "$2/pipelines/live-stdin.sh" </dev/null

# live: a line that is not UTF-8 is reported and skipped, the next one spoken
printf 'Hello there.\n\xff\xfe broken\nGood bye.\n' |
  timeout -k 10 60 "$say" --live --database "$db" -o "$dir/live.webm" 2>"$dir/live.err" >/dev/null ||
  fail "live with a bad line failed: $(cat "$dir/live.err")"
grep -q "line 2 of the input is not UTF-8: skipped" "$dir/live.err" || fail "no report of the bad line: $(cat "$dir/live.err")"
d=$(seconds "$dir/live.webm")
# "Hello there." alone lasts about 0.7 s, with "Good bye." about 1.25 s: the midway
# mark, not a tight one (live output timing moves with the machine's load)
awk -v d="$d" 'BEGIN { exit !(d > 1.0) }' || fail "live: only $d s (the line after the bad one lost?)"
echo "ok: live input: a line of invalid UTF-8 reported and skipped, $d s spoken"
echo "all th-say input checks ok"
