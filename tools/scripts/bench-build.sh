#!/usr/bin/env bash
# Times a fresh configure and build of the toolkit, without ccache, at nice 10, and logs the CPU
# time of every compiler and linker call, so the files that cost the most show (docs/BENCHMARKS.md,
# "Building"). BUILD_DIR must not exist (a fresh build is the point). Extra arguments go to
# `cmake --build`, e.g. `--target varen` for what tools/setup.sh builds.
#   tools/scripts/bench-build.sh BUILD_DIR [--target T ...]
# Needs GNU time (/usr/bin/time, Debian package `time`).
# Prints the configure and build wall and CPU (user + sys) times and the 15 costliest calls;
# the per-call log (user sys wall, comma-separated, then the command) is BUILD_DIR/compile-times.log.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="${1:?usage: tools/scripts/bench-build.sh BUILD_DIR [cmake --build arguments]}"
shift
if [ -e "$build" ]; then
  echo "bench-build: $build exists; give a new folder (the measurement is of a fresh build)" >&2
  exit 2
fi
mkdir -p "$build"
build="$(cd "$build" && pwd)"
log="$build/compile-times.log"
times="$build/build-times.txt"
export CCACHE_DISABLE=1
launcher="/usr/bin/time;-a;-o;$log;-f;%U,%S,%e,%C"
nice -n 10 /usr/bin/time -f "configure: wall %e s, cpu %U + %S s" -o "$times" \
  cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release \
  "-DCMAKE_CXX_COMPILER_LAUNCHER=$launcher" "-DCMAKE_CXX_LINKER_LAUNCHER=$launcher" >/dev/null
nice -n 10 /usr/bin/time -f "build: wall %e s, cpu %U + %S s (-j$(nproc))" -a -o "$times" \
  cmake --build "$build" -j "$(nproc)" "$@" >/dev/null
cat "$times"
# The command may hold commas (-Wl,...): the fields are the first three, the output follows -o.
awk -F, '{ out = $0; sub(/^[^,]*,[^,]*,[^,]*,/, "", out); sub(/.* -o /, "", out); sub(/ .*/, "", out)
           printf "%7.1f %s\n", $1 + $2, out }' "$log" | sort -rn | head -15
awk -F, '{ total += $1 + $2 } END { printf "%7.1f s cpu in all %d compiler and linker calls\n", total, NR }' "$log"
