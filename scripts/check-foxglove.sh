#!/usr/bin/env bash
# The real-client check of a gelcrawl recording: replays the default run, a friction-locked
# one (--set friction.s_over_w=0.3) and one under the protocol schedule (--set
# schedule.mode=protocol: phases end at events, docs/model.md §13) in Foxglove Studio 1.48 (the npm package
# @foxglove/studio-base, its prebuilt app) in headless Chromium with foxglove/layout.json, and
# compares what the app shows with what the PyPI `mcap` reader decodes (scripts/foxglove/).
#
# Needs node/npm, python3 and Debian's chromium (`apt-get install chromium`). npm packages are
# installed from scripts/foxglove/package-lock.json into target/foxglove-check/ (kept between
# runs, reinstalled when the lock file changes); the Python reader goes into a virtualenv there.
#
# Environment: GELCRAWL_BIN (a built gelcrawl binary; default: cargo build --release),
# CHROMIUM (default /usr/bin/chromium), FOXGLOVE_SCREENSHOT (write the default run's
# screenshot there, e.g. docs/figures/foxglove.png).
# Exit status: 0 when every check passed, 1 when one failed, 77 when chromium is missing.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
chromium="${CHROMIUM:-/usr/bin/chromium}"
if [ ! -x "$chromium" ]; then
    echo "check-foxglove: no chromium at $chromium (apt-get install chromium)"
    exit 77
fi
for tool in node npm python3; do
    command -v "$tool" > /dev/null || { echo "check-foxglove: $tool is missing"; exit 1; }
done

cache="${CARGO_TARGET_DIR:-$root/target}/foxglove-check"
mkdir -p "$cache"
cp "$root"/scripts/foxglove/{package.json,package-lock.json,check.mjs,serve.mjs,boot.js,index.html,expected.py,protocol.py} "$cache/"
if ! cmp -s "$cache/package-lock.json" "$cache/node_modules/.gelcrawl-lock" 2> /dev/null; then
    (cd "$cache" && npm ci --no-audit --no-fund --loglevel=error)
    cp "$cache/package-lock.json" "$cache/node_modules/.gelcrawl-lock"
fi
venv="$cache/venv"
source "$root/scripts/common.sh"
mcap_venv "$venv"
bin="$(gelcrawl_bin)"

work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
status=0
check() { # name, screenshot or "", gelcrawl run arguments...
    local name="$1" shot="$2"
    shift 2
    "$bin" run --quiet -o "$work/$name.mcap" "$@" > /dev/null
    "$venv/bin/python" "$cache/expected.py" "$work/$name.mcap" > "$work/$name.json"
    local extra=()
    [ -n "$shot" ] && extra=(--screenshot "$shot")
    CHROMIUM="$chromium" node "$cache/check.mjs" --mcap "$work/$name.mcap" \
        --expected "$work/$name.json" --layout "$root/foxglove/layout.json" \
        --docs "$root/docs/foxglove.md" --modules "$cache/node_modules" "${extra[@]}" || status=1
}
check default "${FOXGLOVE_SCREENSHOT:-}"
check locked "" --set friction.s_over_w=0.3
check protocol "" --set schedule.mode=protocol
# the protocol's switches are events: the recording's labels and log lines must sit at the run's
# own event times (scripts/foxglove/protocol.py)
"$bin" run --quiet --json --set schedule.mode=protocol > "$work/protocol-run.json"
"$venv/bin/python" "$cache/protocol.py" "$work/protocol.json" "$work/protocol-run.json" || status=1
exit "$status"
