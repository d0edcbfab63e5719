#!/usr/bin/env bash
# Runs one web test file with node's test runner (TAP), or skips it saying why when a tool it
# needs is missing: meson counts "1..0 # SKIP" as a skip. With RPL_REQUIRE_WEB=1 (.ci/run)
# a missing tool is a failure instead.
#   run.sh node|browser|types TEST_FILE
# env (web/meson.build): RPL_WEB_MISSING (what configure did not find), RPL_NODE,
# RPL_CHROMIUM, RPL_WEB_PACKAGE, RPL_WEB_SOURCE.
set -uo pipefail
kind=$1 file=$2
missing=${RPL_WEB_MISSING:-}
add() { missing="${missing:+$missing; }$1"; }
if [ -z "${RPL_NODE:-}" ] || ! "$RPL_NODE" -e 'process.exit(+process.versions.node.split(".")[0] >= 18 ? 0 : 1)' 2>/dev/null; then
  add "node >= 18 (apt-get install nodejs)"
fi
[ -n "$missing" ] || [ -f "$RPL_WEB_PACKAGE/ripple.wasm" ] || add "the WebAssembly build ($RPL_WEB_PACKAGE/ripple.wasm: meson compile -C BUILD)"
[ "$kind" != node ] || command -v npm >/dev/null || add "npm (apt-get install npm)"
case $kind in
  browser) [ -x "${RPL_CHROMIUM:-}" ] || add "chromium (apt-get install chromium)"
           modules="puppeteer-core three" ;;
  types) modules=typescript ;;
  *) modules= ;;
esac
for m in $modules; do
  [ -f "$RPL_WEB_SOURCE/node_modules/$m/package.json" ] || add "$m (cd web && npm ci --ignore-scripts)"
done
if [ -n "$missing" ]; then
  if [ "${RPL_REQUIRE_WEB:-0}" = 1 ]; then
    echo "Bail out! RPL_REQUIRE_WEB=1 and the web tests cannot run: missing $missing"
    exit 1
  fi
  echo "1..0 # SKIP missing $missing"
  exit 0
fi
# node's TAP nests subtests and failure details as indented lines (YAML) that meson 1.0's
# TAP parser rejects: they become comments, the top-level results stay as they are.
"$RPL_NODE" --test --test-reporter=tap "$file" | sed -u 's/^\([[:space:]]\)/#\1/'
