#!/usr/bin/env bash
# Builds the static site into dist/: two wasm builds of the crate (worker: solver only; page:
# renderer with wgpu), each through wasm-bindgen --target web, optionally optimised with
# binaryen's wasm-opt from node_modules (never Debian's; set PANELING_NO_WASM_OPT=1 to skip),
# plus www/. The WGSL shaders
# are embedded in the page wasm (include_str!), so shaders/ is not copied.
set -euo pipefail
cd "$(dirname "$0")/.."
export PATH="$HOME/.cargo/bin:$PATH"
TARGET=wasm32-unknown-unknown
OUT=dist
STAGE=target/web-stage
mkdir -p "$STAGE"
rm -rf "$OUT"
mkdir -p "$OUT/pkg"

build() { # name, cargo feature args...
  local name=$1; shift
  local t0=$SECONDS
  cargo build --release --target $TARGET --lib --no-default-features "$@"
  # Both builds write the same file name: copy it out before the next build overwrites it.
  cp "target/$TARGET/release/paneling.wasm" "$STAGE/$name.wasm"
  wasm-bindgen --target web --no-typescript --out-name "$name" --out-dir "$OUT/pkg" "$STAGE/$name.wasm"
  echo "[build] $name: cargo + wasm-bindgen in $((SECONDS - t0)) s" >&2
}

build paneling_worker
build paneling_viewer --features viewer

OPT=node_modules/.bin/wasm-opt
if [ -x "$OPT" ] && [ "${PANELING_NO_WASM_OPT:-0}" != 1 ]; then
  for f in "$OUT"/pkg/*_bg.wasm; do
    t0=$SECONDS
    # The page's renderer is optimised for size, the worker's solver for speed. In the solver,
    # binaryen inlines no function of over 200 nodes into its only caller (by default it inlines
    # every such function, whatever its size): V8 compiles a hot wasm function with its
    # optimising compiler as a whole, on the cores the opening solve runs on, and the default
    # makes a few very large ones (a map stage's item runner holding every stage's item, the
    # solve's schedule holding the depot search), long compiles at the opening
    # (docs/performance.md, "First paneling on screen").
    level=-Oz; case "$f" in *worker*) level="-O3 --one-caller-inline-max-function-size 200" ;; esac
    # The features rustc enables by default for wasm32 (wasm-bindgen strips the features section).
    "$OPT" $level --enable-bulk-memory --enable-nontrapping-float-to-int --enable-sign-ext \
      --enable-mutable-globals --enable-reference-types --enable-multivalue -o "$f.opt" "$f"
    mv "$f.opt" "$f"
    echo "[build] wasm-opt $level $(basename "$f") in $((SECONDS - t0)) s" >&2
  done
else
  echo "[build] wasm-opt skipped (${OPT} missing or PANELING_NO_WASM_OPT=1)" >&2
fi

cp -r www/. "$OUT/"
# rhino3dm (npm, OpenNURBS in wasm) for .3dm import and export: served from dist/vendor/, loaded
# by www/rhino.js only when a .3dm arrives or is asked for; its loader finds the wasm next to it.
RHINO=node_modules/rhino3dm
if [ ! -f "$RHINO/rhino3dm.module.js" ]; then
  echo "[build] $RHINO missing: run npm install (rhino3dm is a dependency)" >&2; exit 1
fi
mkdir -p "$OUT/vendor"
cp "$RHINO/rhino3dm.module.js" "$RHINO/rhino3dm.wasm" "$OUT/vendor/"
# fflate (npm, pinned in package.json) writes the published demo's zip in the page: its browser
# ES module build is copied as it is (no bundler needed, it imports nothing).
mkdir -p "$OUT/vendor"
cp node_modules/fflate/esm/browser.js "$OUT/vendor/fflate.js"
# files.json: every file of the built site, which the page's Publish… copies into the zip.
(cd "$OUT" && find . -type f ! -name files.json | sed 's|^\./||' | LC_ALL=C sort \
  | node -e 'let s="";process.stdin.on("data",(d)=>s+=d).on("end",()=>process.stdout.write(JSON.stringify(s.split("\n").filter(Boolean))))' > files.json)
for f in "$OUT"/pkg/*_bg.wasm; do
  printf '[build] %-28s %9d bytes (%d gzipped)\n' "$(basename "$f")" "$(stat -c %s "$f")" "$(gzip -9c "$f" | wc -c)"
done
echo "[build] dist/ ready ($(du -sh "$OUT" | cut -f1))"
