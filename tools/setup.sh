#!/usr/bin/env bash
# Installs the Debian 12 packages fivebar-mesh needs. Idempotent: does nothing when all are there.
# Works as root or through sudo.
set -euo pipefail

packages=(
  build-essential cmake git          # toolchain
  ccache                             # compiler cache: the CI's several builds of one tree (tools/build.sh)
  clang-14 libclang-rt-14-dev        # the fuzz build (clang's libFuzzer and sanitizer runtimes)
  clang-format-14                    # the format stage of tools/test.sh (.clang-format)
  libfuzzer-14-dev                   # libFuzzer (tools/fuzz.sh, tests/fuzz)
  cyclonedds-dev cyclonedds-tools    # DDS: C API, idlc, ddsperf
  fastddsgen                         # Fast DDS IDL compiler (pulls a JRE): ctest checks idl/ compiles for other vendors
  libfastrtps-dev                    # Fast DDS 2.x: the interop test's plan client of another vendor (tests/interop)
  libeigen3-dev                      # linear algebra
  libfcl-dev                         # collision and distance between link capsules and obstacles
  libyaml-cpp-dev                    # robot and configuration files
  libcli11-dev                       # command-line parsing
  nlohmann-json3-dev                 # JSON output of the CLI
  python3                            # the demo reads the CLI's JSON
  libspdlog-dev                      # service logging
  libsystemd-dev                     # sd_notify readiness of the services under systemd
  libcairo2-dev pkg-config          # PNG pictures of maps, moves and runs (libs/plot)
  libgtest-dev libbenchmark-dev      # tests and benchmarks
  libnlopt-cxx-dev                   # SLSQP/COBYLA: NLP timing of a fixed path (thesis 6.6.4)
  libsqlite3-dev                     # run logs of fivebar-logd (libs/recorder): SQLite, WAL, rosbag2-like
  libzstd-dev                        # run logs: zstd chunks of the MCAP files (libs/recorder)
  sqlite3                            # the sqlite3 tool: reading run logs by hand; tests check files with it
  iproute2 nftables                  # the virtual lab (tests/lab): network namespaces, UDP loss
  openssl libssl-dev                 # `fivebar security`: the lab's CAs, certificates and signed documents
  libwebsocketpp-dev libasio-dev     # fivebar-bridge: the Foxglove WebSocket server (libs/foxglove)
  nodejs                             # tests/bridge: Foxglove's npm client libraries (npm ci at build time)
  chromium                           # tests/browser: the bridge's control panel in a real browser (puppeteer-core)
)
# Debian's npm, unless a nodejs that brings its own (NodeSource's conflicts with Debian's) is there.
command -v npm >/dev/null || packages+=(npm)

missing=()
for package in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed" ||
    missing+=("$package")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages present"
  exit 0
fi

as_root=()
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "setup: run as root or install sudo" >&2; exit 1; }
  as_root=(sudo)
fi
echo "setup: installing ${missing[*]}"
"${as_root[@]}" apt-get update -qq
DEBIAN_FRONTEND=noninteractive "${as_root[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
