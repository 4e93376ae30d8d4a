#!/usr/bin/env bash
# Installs every Debian 12 package unirelo needs (run as root on a fresh machine). Idempotent.
set -euo pipefail
PKGS=(build-essential cmake ninja-build pkg-config git
      libeigen3-dev libcgal-dev libgmp-dev libmpfr-dev
      libbullet-dev libbullet-extras-dev liburdfdom-dev
      libtorch-dev libopenblas0-pthread libtbb-dev
      libyaml-cpp-dev libcli11-dev nlohmann-json3-dev
      libmujoco-dev libonnx-dev libgtest-dev libbenchmark-dev python3 python3-matplotlib python3-numpy python3-torch
      libopenmpi-dev openmpi-bin  # data-parallel training and its tests under mpirun
      nodejs chromium             # the browser viewer: page bundled with npm at build time, tested in headless chromium
      libcpp-httplib-dev          # the HTTP server of `unirelo view`
      clang libclang-rt-14-dev)   # clang + libFuzzer runtime: the fuzzers (fuzz/, .ci/run)
missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
# npm: Debian's package, unless a nodejs build that bundles npm (e.g. NodeSource's) is installed.
if ! command -v npm >/dev/null 2>&1; then
  dpkg-query -W -f='${Status}' npm 2>/dev/null | grep -q "install ok installed" || missing+=(npm)
fi
if ((${#missing[@]})); then
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  echo "installing: ${missing[*]}" >&2
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
