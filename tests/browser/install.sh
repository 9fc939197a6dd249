#!/usr/bin/env bash
# Installs the browser tests' npm packages (package-lock.json, exact versions) into
# BUILD/browser-tests/node_modules, outside the source tree. Skipped when they are already
# installed from the same lock file. Usage: tests/browser/install.sh BUILD
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
build="$(cd "${1:?usage: install.sh BUILD}" && pwd)"
target="$build/browser-tests"
if [ -d "$target/node_modules/puppeteer-core" ] && cmp -s "$here/package-lock.json" "$target/package-lock.json"; then
  exit 0
fi
mkdir -p "$target"
cp "$here/package.json" "$here/package-lock.json" "$target/"
# No install scripts: puppeteer-core downloads nothing, and the tests use Debian's chromium.
(cd "$target" && npm ci --ignore-scripts --no-audit --no-fund --loglevel=error)
echo "browser tests: installed puppeteer-core into $target/node_modules"
