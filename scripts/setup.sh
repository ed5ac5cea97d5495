#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Installs curio's build dependencies from Debian's archive. Safe to run twice: when every
# package is already present it installs nothing and does not touch the network.
#   --fuzz      also clang 14 and libFuzzer (scripts/fuzz.sh)
#   --sanitize  what scripts/test.sh --sanitize needs (gcc's ASan and UBSan runtimes come
#               with build-essential, so nothing more)
#   --browser   also Chromium and Node.js (scripts/browser-tests.sh); npm only when no npm
#               is on PATH (NodeSource's nodejs carries its own, and conflicts with Debian's)
#   --torch     also PyTorch (python3-torch, about 230 MB installed with libtorch and its test
#               package), for examples/python/reinforce_torch.py and its test; the test
#               suite (scripts/test.sh) asks for it, the main job does not need it
set -euo pipefail

packages=(
  build-essential cmake pkg-config git
  libeigen3-dev libopencv-dev libyaml-cpp-dev libspdlog-dev libfmt-dev
  libcli11-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libopenmpi-dev openmpi-bin
  libcpp-httplib-dev
  locales  # localedef and de_DE's source, for the test of a plug-in that sets the locale
  python3 python3-yaml
  python3-dev python3-numpy pybind11-dev
  universal-ctags  # scripts/analysis/function_lengths.py, for the tests/layers checks
  clang-format-14  # scripts/format.sh --check, the layers.format test
)

for arg in "$@"; do
  case "$arg" in
    --fuzz) packages+=(clang-14 libfuzzer-14-dev libclang-rt-14-dev) ;;
    --sanitize) ;;
    --torch) packages+=(python3-torch) ;;
    --browser) packages+=(chromium nodejs)
               command -v npm >/dev/null 2>&1 || packages+=(npm) ;;
    -h|--help) echo "usage: scripts/setup.sh [--fuzz] [--sanitize] [--browser] [--torch]"; exit 0 ;;
    *) echo "setup: unknown option '$arg' (usage: scripts/setup.sh [--fuzz] [--sanitize] [--browser] [--torch])" >&2
       exit 2 ;;
  esac
done

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages present"
  exit 0
fi

echo "setup: installing ${missing[*]}"
if [ "$(id -u)" -ne 0 ]; then
  echo "setup: must run as root to install packages (missing: ${missing[*]})" >&2
  exit 1
fi
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${missing[@]}"
