#!/usr/bin/env bash
# Installs the Debian packages bdem needs to build, test and plot. Idempotent: does nothing
# (and needs no network or root) when every package is already installed.
# Set BDEM_SKIP_DEPS=1 to skip this step entirely.
set -euo pipefail

packages=(
  build-essential
  cmake
  libeigen3-dev
  libboost-dev
  catch2
  libbenchmark-dev
  libomp-dev
  python3
  python3-matplotlib
)

if [[ "${BDEM_SKIP_DEPS:-0}" == 1 ]]; then
  echo "install-deps: BDEM_SKIP_DEPS=1, skipping"
  exit 0
fi

is_installed() {
  dpkg -s "$1" 2>/dev/null | grep -q '^Status: install ok installed$'
}

missing=()
if command -v dpkg >/dev/null 2>&1; then
  for p in "${packages[@]}"; do
    is_installed "$p" || missing+=("$p")
  done
else
  missing=("${packages[@]}")
fi

if [[ ${#missing[@]} -eq 0 ]]; then
  echo "install-deps: all ${#packages[@]} packages already installed"
  exit 0
fi
echo "install-deps: missing: ${missing[*]}"

if ! command -v apt-get >/dev/null 2>&1; then
  echo "install-deps: apt-get not found; install these packages by hand: ${missing[*]}" >&2
  exit 1
fi

sudo=()
if [[ $(id -u) -ne 0 ]]; then
  if command -v sudo >/dev/null 2>&1; then
    sudo=(sudo)
  else
    echo "install-deps: not root and sudo is not available; install as root: ${missing[*]}" >&2
    exit 1
  fi
fi

# Wait (up to 10 min) for another apt/dpkg process instead of failing on its lock.
apt_opts=(-o DPkg::Lock::Timeout=600)
"${sudo[@]}" apt-get "${apt_opts[@]}" update
"${sudo[@]}" env DEBIAN_FRONTEND=noninteractive \
  apt-get "${apt_opts[@]}" install -y --no-install-recommends "${packages[@]}"
echo "install-deps: done"
