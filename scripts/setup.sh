#!/usr/bin/env bash
# SPDX-License-Identifier: LGPL-2.1-or-later
# Installs the Debian packages that are missing (as root, or through sudo) and
# configures and builds the project in build/ (or the directory given).
#   scripts/setup.sh [BUILD_DIR [meson setup options...]]
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-build}
shift || true

mapfile -t wanted < <(sed -e 's/#.*//' -e '/^[[:space:]]*$/d' "$top/scripts/debian-packages.txt")
missing=()
for pkg in "${wanted[@]}"; do
  status=$(dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null || true)
  [[ $status == "install ok installed" ]] || missing+=("$pkg")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}" >&2
  sudo=""
  [[ $(id -u) -eq 0 ]] || sudo=sudo
  export DEBIAN_FRONTEND=noninteractive
  # the package lists may be stale or absent on a fresh machine
  $sudo apt-get update -q >/dev/null || $sudo apt-get update
  $sudo apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

cd "$top"
if [[ -f "$build/build.ninja" ]]; then
  meson setup --reconfigure "$build" "$@" >/dev/null
else
  meson setup "$build" "$@"
fi
meson compile -C "$build"
