#!/usr/bin/env bash
# Installs what handarm needs from Debian's packages (only what is missing), configures build/, makes the
# real_robots tests' venv build/venv (pinned wheels from PyPI) and builds. Idempotent: with everything in
# place it only runs the (incremental) build.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  build-essential cmake ninja-build pkg-config ccache
  libeigen3-dev liburdfdom-dev liburdfdom-tools libconsole-bridge-dev libyaml-cpp-dev libcli11-dev
  liblcm-dev liblcm-bin liblcm-java default-jdk-headless libjchart2d-java
  libode-dev libassimp-dev  # the plant; assimp reads the URDFs' collision and visual meshes
  libsodium-dev  # the MACs every message of a run carries (lib/handarm/transport/message_authentication)
  libgtest-dev libbenchmark-dev liborocos-kdl-dev nlohmann-json3-dev
  python3 python3-matplotlib python3-numpy python3-yaml
  pybind11-dev python3-pybind11 python3-dev python3-pytest  # the Python bindings (python/) and their tests
  python3-pip python3-venv python3-setuptools python3-wheel  # `pip install .` (setup.py) and its test
  iproute2 util-linux
  clang libclang-rt-14-dev  # libFuzzer, for tools/fuzz.sh only
  clang-format-14           # the format check (tests/check_format.sh)
  libjs-three libcpp-httplib-dev chromium  # handarm-run view: three.js built in, the live server, the browser tests
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  if [ "$(id -u)" -ne 0 ]; then
    echo "setup: need root to install packages: sudo apt-get install ${missing[*]}" >&2
    exit 1
  fi
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}"
else
  echo "setup: all Debian packages present"
fi

jobs=${HANDARM_JOBS:-$(nproc)}
if [ ! -f build/build.ninja ]; then
  echo "setup: configuring build/ (Release: -O2)"
  cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
fi

# The real_robots tests' venv (ctest -L real_robots): Pinocchio and example-robot-data, every package pinned
# with its wheels' sha256 in tools/requirements-real-robots.txt, for the Python the module is built for. Made
# anew only when the requirements or that Python change (the stamp); a pip that fails fails the set-up.
python=$(sed -n 's/^Python3_EXECUTABLE:FILEPATH=//p' build/CMakeCache.txt 2>/dev/null || true)
python=${python:-/usr/bin/python3}
venv=build/venv requirements=tools/requirements-real-robots.txt
stamp="$python $("$python" -c 'import sys; print(sys.version.split()[0])') $(sha256sum < "$requirements")"
if [ -x "$venv/bin/python" ] && [ "$(cat "$venv/.handarm-stamp" 2>/dev/null)" = "$stamp" ]; then
  echo "setup: $venv up to date ($requirements)"
else
  echo "setup: making $venv from $requirements (pin, example-robot-data: about 230 MB of wheels)"
  rm -rf "$venv"
  "$python" -m venv "$venv"
  if ! "$venv/bin/python" -m pip install --disable-pip-version-check --no-input --quiet --require-hashes \
      --only-binary=:all: -r "$requirements"; then
    echo "setup: pip could not install $requirements into $venv (its error above)" >&2
    exit 1
  fi
  echo "$stamp" > "$venv/.handarm-stamp"
fi
# configs/real/ finds example-robot-data's package:// URIs through build/robot-packages (their package_paths:).
share=$(cd build && echo venv/lib/python3*/site-packages/cmeel.prefix/share)
ln -sfn "$share" build/robot-packages

echo "setup: building build/ with $jobs jobs"
cmake --build build -j "$jobs"
echo "setup: done"
