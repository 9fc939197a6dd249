#!/usr/bin/env bash
# One-command setup on a fresh Debian 12 machine: installs the Debian packages the toolkit
# needs (only those missing), configures build/ (Release), builds the `varen` CLI and what it links
# (the tests and benchmarks are left to tools/test.sh), the default horse model and the example
# dataset. Safe to run again; it then only rebuilds what changed.
# --test-tools also installs what only tests use: Slurm and munge for the cluster test
# (tests/cluster/; without them it is skipped), chromium, node and npm for the browser tests
# (tests/browser/; without chromium they are skipped) and their npm packages. Without it, setup
# fetches nothing from the npm registry.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${VAREN_BUILD_DIR:-$root/build}"
test_tools=0
for argument in "$@"; do
  case "$argument" in
    --test-tools) test_tools=1 ;;
    *) echo "setup: unknown argument $argument (known: --test-tools)" >&2; exit 2 ;;
  esac
done

packages=(cmake g++ make pkg-config libceres-dev libeigen3-dev libpcl-dev libflann-dev libcgal-dev
  libopenmesh-dev libcli11-dev nlohmann-json3-dev libcpp-httplib-dev libgtest-dev libgmock-dev libbenchmark-dev
  libtbb-dev zlib1g-dev jq)
[ "$test_tools" -eq 0 ] || packages+=(slurmctld slurmd slurm-client munge chromium)
missing=()
for package in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed" || missing+=("$package")
done
# node and npm drive the browser tests; a machine that has them from elsewhere keeps its own.
if [ "$test_tools" -eq 1 ]; then
  command -v node >/dev/null || missing+=(nodejs)
  command -v npm >/dev/null || missing+=(npm)
fi
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  sudo_cmd=()
  [ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
  "${sudo_cmd[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

jobs="$(nproc)"
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" -j "$jobs" --target varen
if [ -x "$root/tools/scripts/build-default-model.sh" ]; then
  "$root/tools/scripts/build-default-model.sh" "$build"
fi
if [ -f "$build/share/models/horse-default/model.npz" ]; then "$root/tools/scripts/make-example-data.sh" "$build"; fi
if [ "$test_tools" -eq 1 ]; then "$root/tests/browser/install.sh" "$build"; fi
echo "setup: done; the CLI is $build/varen"
