#!/usr/bin/env bash
# Installs everything the test suite needs on a fresh machine that has only Python, pip, Node and npm:
# Debian's Chromium (viewer tests) and OSMesa/EGL (offscreen video), the package with its test, Ray and
# MJX extras, and the Node tools (the Khronos glTF validator, three.js for the viewer).
set -euo pipefail
cd "$(dirname "$0")/.."
if command -v apt-get >/dev/null 2>&1; then
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  need=""
  command -v chromium >/dev/null 2>&1 || need="$need chromium"
  dpkg -s libosmesa6 >/dev/null 2>&1 || need="$need libosmesa6"
  dpkg -s libegl1 >/dev/null 2>&1 || need="$need libegl1"
  dpkg -s libgl1 >/dev/null 2>&1 || need="$need libgl1"
  if [ -n "$need" ]; then
    $SUDO apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends $need
  fi
fi
python -m pip install -q --upgrade pip
python -m pip install -q -e '.[test,ray,mjx]'
npm install --no-audit --no-fund --silent
