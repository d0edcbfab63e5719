#!/usr/bin/env bash
# Builds ripple.wasm with the meson cross build (web/emscripten.cross) and assembles the npm
# package beside it (web/README.md). Run by the native build's `web` target.
#   build.sh SOURCE_ROOT OUT_DIR WERROR(true|false)
# OUT_DIR/wasm: the cross build; OUT_DIR/ripple.wasm; OUT_DIR/package: ripple.js,
# ripple.d.ts, ripple.wasm, package.json, README.md, LICENSE.zstd (npm install
# OUT_DIR/package).
set -euo pipefail
src=$1 out=$2 werror=$3
mkdir -p "$out"
exec 9>"$out/.build.lock" # the tests may start while a build runs: one at a time
flock 9
log=$out/wasm-build.log
if [ ! -f "$out/wasm/build.ninja" ]; then
  rm -rf "$out/wasm"
  meson setup "$out/wasm" "$src" --cross-file "$src/web/emscripten.cross" -Dencoder=false \
    -Dcli=false -Dtests=disabled -Ddefault_library=static -Dbuildtype=release \
    -Dwerror="$werror" --wrap-mode=nodownload >"$log" 2>&1 || { cat "$log"; exit 1; }
fi
meson compile -C "$out/wasm" >"$log" 2>&1 || { cat "$log"; exit 1; }
pkg=$out/package
mkdir -p "$pkg"
cp "$out/wasm/web/ripple.wasm" "$out/ripple.wasm"
cp "$out/wasm/web/ripple.wasm" "$src/web/ripple.js" "$src/web/ripple.d.ts" "$src/web/README.md" \
   "$pkg/"
# ripple.wasm contains zstd's decompressor: its licence goes with it
cp "$src/web/node_modules/zstd-napi/deps/zstd/LICENSE" "$pkg/LICENSE.zstd"
# the manifest without the repository's development dependencies (they build and test it)
node -e '
const fs = require("fs");
const m = JSON.parse(fs.readFileSync(process.argv[1], "utf8"));
delete m.devDependencies;
delete m.scripts;
fs.writeFileSync(process.argv[2], JSON.stringify(m, null, 2) + "\n");' \
  "$src/web/package.json" "$pkg/package.json"
