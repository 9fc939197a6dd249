#!/usr/bin/env bash
# Runs one browser test (a node script of this folder) against Debian's chromium, with
# puppeteer-core from BUILD/browser-tests/node_modules (tests/browser/install.sh puts it there).
# Exits 77, which ctest reports as skipped, only when chromium is not installed.
# Usage: tests/browser/run.sh BUILD SCRIPT.js
set -euo pipefail
build="${1:?usage: run.sh BUILD SCRIPT.js}"
script="${2:?usage: run.sh BUILD SCRIPT.js}"
chromium="${VAREN_CHROMIUM:-$(command -v chromium || true)}"
if [ -z "$chromium" ]; then
  echo "SKIPPED: no chromium (Debian: apt-get install chromium; tools/setup.sh --test-tools installs it)"
  exit 77
fi
if ! command -v node >/dev/null; then
  echo "error: no node to drive chromium (tools/setup.sh --test-tools installs nodejs)" >&2
  exit 1
fi
modules="$build/browser-tests/node_modules"
if [ ! -d "$modules/puppeteer-core" ]; then
  echo "error: puppeteer-core is not installed in $modules (run tests/browser/install.sh $build, or tools/setup.sh --test-tools)" >&2
  exit 1
fi
export VAREN_CHROMIUM="$chromium"
NODE_PATH="$modules" exec node "$(dirname "${BASH_SOURCE[0]}")/$script" "$build"
