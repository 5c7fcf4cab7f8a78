#!/usr/bin/env bash
# Installs the Debian 12 packages breathcam needs to build and test.
# Idempotent: installs only what is missing. Needs root (or sudo) for apt-get.
set -euo pipefail

packages=(
  build-essential cmake ninja-build ccache pkg-config git clang-format
  libeigen3-dev
  libopen3d-dev
  libopencv-dev libopencv-contrib-dev
  nlohmann-json3-dev libcli11-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libpng-dev
  libcpp-httplib-dev
  libceres-dev
  libavformat-dev libavcodec-dev libavutil-dev ffmpeg
  # The readers' fuzz targets (scripts/fuzz.sh): clang with its libFuzzer runtime.
  clang libclang-rt-14-dev
  # RealSense bags (io/bag_recording.h). python3-rosbag, not needed here, re-derives
  # the figures its tests check (tests/io/bag_recording_test.cpp).
  librosbag-storage-dev libroscpp-core-dev libsensor-msgs-dev
  # Capture agents and the server (net/): ZeroMQ and its C++ binding.
  libzmq3-dev cppzmq-dev
  # SHA-1 for the FHIR export's name-based UUIDs (report/): OpenSSL's libcrypto.
  libssl-dev
  # The EDF+ export (report/edf_export.h) writes with EDFlib; its test reads the
  # file back with EDFlib and with MNE-Python's independent reader.
  libedf-dev python3-mne
  # The ward over MQTT (net/mqtt_client.h): libmosquitto, and the broker its
  # tests start on a free loopback port (mosquitto_sub/pub come with mosquitto-clients);
  # openssl makes the certificates of the TLS test.
  libmosquitto-dev mosquitto mosquitto-clients openssl
  chromium
)

# Node.js and npm run the dashboard's browser test; the machine's own are
# used where present (playwright-core wants Node.js 20), else Debian's.
command -v node >/dev/null || packages+=(nodejs)
command -v npm >/dev/null || packages+=(npm)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "install-deps: need root or sudo to install: ${missing[*]}" >&2; exit 1; }
  sudo_cmd=(sudo)
fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "install-deps: done"
