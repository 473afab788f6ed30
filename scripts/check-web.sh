#!/usr/bin/env bash
# The browser explorer's check: builds the page (scripts/build-web.sh, unless WEB_DIST names a
# built one), serves it on loopback and drives it in headless Chromium with playwright-core
# (web/test/check.mjs): the default, a friction-locked and a protocol run against `gelcrawl run --json`
# on the same scenario files, the exported JSON, the downloaded and reloaded scenario, the
# animation, the CLI's messages for bad input, and the default run's time in the browser.
#
# Needs node/npm and Debian's chromium (`apt-get install chromium`); see build-web.sh for the
# wasm32 toolchain. Environment: GELCRAWL_BIN (a built gelcrawl binary; default: cargo build
# --release), CHROMIUM (default /usr/bin/chromium), WEB_DIST (a built web/dist/),
# WEB_SCREENSHOT (write a screenshot of the page there, e.g. docs/figures/web.png),
# WEB_MAX_MS (the default run's time limit in the browser, default 1000 ms), WEB_TIMING (write
# the measured times there as JSON).
# Exit status: 0 when every check passed, 1 when one failed, 77 when chromium is missing.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
chromium="${CHROMIUM:-/usr/bin/chromium}"
if [ ! -x "$chromium" ]; then
    echo "check-web: no chromium at $chromium (apt-get install chromium)"
    exit 77
fi
for tool in node npm; do
    command -v "$tool" > /dev/null || { echo "check-web: $tool is missing"; exit 1; }
done
dist="${WEB_DIST:-}"
if [ -z "$dist" ]; then
    bash "$root/scripts/build-web.sh"
    dist="$root/web/dist"
fi
if ! cmp -s "$root/web/package-lock.json" "$root/web/node_modules/.gelcrawl-lock" 2> /dev/null; then
    (cd "$root/web" && npm ci --no-audit --no-fund --loglevel=error)
    cp "$root/web/package-lock.json" "$root/web/node_modules/.gelcrawl-lock"
fi
source "$root/scripts/common.sh"
bin="$(gelcrawl_bin)"
extra=()
[ -n "${WEB_SCREENSHOT:-}" ] && extra+=(--screenshot "$WEB_SCREENSHOT")
[ -n "${WEB_TIMING:-}" ] && extra+=(--timing "$WEB_TIMING")
# playwright-core is resolved from web/node_modules (the check lives in web/test/)
CHROMIUM="$chromium" node "$root/web/test/check.mjs" \
    --dist "$dist" --bin "$bin" --scenarios "$root/scenarios" --max-ms "${WEB_MAX_MS:-1000}" "${extra[@]}"
