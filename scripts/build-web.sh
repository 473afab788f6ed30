#!/usr/bin/env bash
# Builds the browser explorer (web/) into web/dist/: the gelcrawl core compiled to WebAssembly
# (web/crate), its wasm-bindgen glue, and the page's JavaScript bundled with esbuild.
#
# The usual route: `rustup target add wasm32-unknown-unknown`, then this script. Where the rustup
# target cannot be downloaded (this project's machines), Debian's rustc-web toolchain builds the
# standard library for wasm32 from its source:
#     apt-get install rustc-web cargo-web rust-web-src lld
# and this script uses it (RUSTC_BOOTSTRAP=1 cargo build -Zbuild-std=std,panic_abort). The
# wasm-bindgen CLI must be the exact version of the crate's wasm-bindgen (web/crate/Cargo.lock);
# when it is not on PATH it is built with `cargo install` into web/crate/target/tools/.
#
# Environment: WEB_TOOLCHAIN=rustup|debian (default: rustup when its wasm32 target is
# installed, else debian). Needs node and npm (esbuild from web/package-lock.json).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
web="$root/web"
crate="$web/crate"
target_dir="$crate/target"

toolchain="${WEB_TOOLCHAIN:-}"
if [ -z "$toolchain" ]; then
    if command -v rustup > /dev/null && rustup target list --installed 2> /dev/null | grep -qx wasm32-unknown-unknown; then
        toolchain=rustup
    else
        toolchain=debian
    fi
fi

start=$SECONDS
case "$toolchain" in
    rustup)
        (cd "$crate" && cargo build --release --locked --target wasm32-unknown-unknown)
        ;;
    debian)
        # Debian's rustc-web and cargo-web install /usr/bin/rustc and /usr/bin/cargo; the
        # standard library's source comes with rust-web-src
        if [ ! -d /usr/lib/rustlib/src/rust/library/std ] || ! /usr/bin/rustc --version 2> /dev/null | grep -q "^rustc 1"; then
            echo "build-web: no wasm32 toolchain: rustup target add wasm32-unknown-unknown, or apt-get install rustc-web cargo-web rust-web-src lld" >&2
            exit 1
        fi
        # (Debian ships no rust-lld: lld's wasm-ld links)
        (cd "$crate" && PATH="/usr/bin:$PATH" RUSTC=/usr/bin/rustc RUSTC_BOOTSTRAP=1 \
            CARGO_TARGET_WASM32_UNKNOWN_UNKNOWN_LINKER=wasm-ld \
            /usr/bin/cargo build --release --locked --target wasm32-unknown-unknown \
            -Zbuild-std=std,panic_abort)
        ;;
    *)
        echo "build-web: WEB_TOOLCHAIN must be rustup or debian, got $toolchain" >&2
        exit 2
        ;;
esac
echo "build-web: wasm32 build ($toolchain toolchain) took $((SECONDS - start)) s"

# the wasm-bindgen CLI of the crate's exact wasm-bindgen version
version="$(awk '/^name = "wasm-bindgen"$/ { getline; gsub(/[^0-9.]/, ""); print; exit }' "$crate/Cargo.lock")"
bindgen="$(command -v wasm-bindgen || true)"
if [ -z "$bindgen" ] || [ "$("$bindgen" --version | awk '{ print $2 }')" != "$version" ]; then
    bindgen="$target_dir/tools/bin/wasm-bindgen"
    if [ ! -x "$bindgen" ] || [ "$("$bindgen" --version | awk '{ print $2 }')" != "$version" ]; then
        start=$SECONDS
        cargo install --quiet wasm-bindgen-cli --version "$version" --root "$target_dir/tools"
        echo "build-web: cargo install wasm-bindgen-cli $version took $((SECONDS - start)) s"
    fi
fi
rm -rf "$web/pkg"
"$bindgen" --target web --no-typescript --out-dir "$web/pkg" \
    "$target_dir/wasm32-unknown-unknown/release/gelcrawl_web.wasm"

# the page: index.html, the two bundles, the module
if ! cmp -s "$web/package-lock.json" "$web/node_modules/.gelcrawl-lock" 2> /dev/null; then
    (cd "$web" && npm ci --no-audit --no-fund --loglevel=error)
    cp "$web/package-lock.json" "$web/node_modules/.gelcrawl-lock"
fi
rm -rf "$web/dist"
mkdir -p "$web/dist"
"$web/node_modules/.bin/esbuild" "$web/src/main.js" "$web/src/worker.js" --bundle --format=esm \
    --minify --target=es2022 --outdir="$web/dist" --log-level=warning
cp "$web/index.html" "$web/dist/"
cp "$web/pkg/gelcrawl_web_bg.wasm" "$web/dist/"
echo "build-web: web/dist/ ($(du -sk "$web/dist" | cut -f1) kB; gelcrawl_web_bg.wasm $(($(stat -c %s "$web/dist/gelcrawl_web_bg.wasm") / 1024)) kB)"
