#!/usr/bin/env bash
# Installs the Debian bookworm packages libspine builds and runs with.
# Idempotent and non-interactive; uses sudo when not run as root.
set -euo pipefail

PACKAGES=(
  build-essential cmake pkg-config
  libsimbody-dev          # multibody engine (simulation/)
  libeigen3-dev           # linear algebra (everywhere)
  nlohmann-json3-dev      # JSON input/output (io/)
  libcli11-dev            # command-line parsing (tools/)
  libfmt-dev              # formatting
  libgtest-dev            # tests
  coinor-libipopt-dev     # nonlinear optimisation, C++ TNLP API (personalisation/, ik/)
  libassimp-dev           # mesh reading: PLY, OBJ, STL (mesh/)
  libcgal-dev             # point-to-surface distances, AABB trees (mesh/)
  libpcl-dev              # RANSAC registration, kd-trees (registration/)
  libosmesa6-dev          # headless OpenGL rendering (rendering/)
  libpng-dev              # PNG output (rendering/)
  libcairo2-dev           # 2D figures: PNG, SVG, PDF (rendering/figure)
  fonts-dejavu-core       # the figures' typeface (rendering/figure)
)

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#PACKAGES[@]} packages already installed"
  exit 0
fi
echo "setup: installing ${missing[*]}"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
