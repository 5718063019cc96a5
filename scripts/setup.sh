#!/usr/bin/env bash
# Installs exactly what a fresh Debian bookworm machine needs to build and test Hubot.
# Idempotent: does nothing when everything is there; otherwise runs apt-get update once.
set -euo pipefail

packages=(
  cmake ninja-build g++ ccache pkg-config
  libfastrtps-dev libfastcdr-dev fastddsgen
  libyaml-cpp-dev libspdlog-dev libfmt-dev libcli11-dev libeigen3-dev
  libzstd-dev liblz4-dev zlib1g-dev libssl-dev
  libgtest-dev libgmock-dev clang libclang-rt-14-dev clang-format-14
  graphviz python3
  libopencv-dev
  cyclonedds-dev cyclonedds-tools fastdds-tools iproute2 faketime
  nlohmann-json3-dev python3-matplotlib
  libwebsocketpp-dev libasio-dev
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed'; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages are installed"
  exit 0
fi

sudo=""
if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
echo "setup: installing ${missing[*]}"
$sudo apt-get update -qq
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
