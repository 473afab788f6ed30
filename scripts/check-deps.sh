#!/usr/bin/env bash
# Dependency scoping and the maths library (docs/model.md §11), checked without building
# anything new: run after a `cargo build --release` (.ci/run runs one just before it; `cargo run`
# alone leaves the library rlib only in target/release/deps).
#
# 1. `cargo tree` of the library without default features and of the web crate for wasm32 has
#    none of the CLI's crates (clap, indicatif, ctrlc) nor tempfile; the wasm32 graph no rayon.
# 2. `nm`: the library with default features (target/release/libgelcrawl.rlib) defines none of
#    the C maths symbols; the `gelcrawl` binary, which opts in to gelcrawl-portable-math,
#    defines every one of them.
set -euo pipefail
cd "$(dirname "$0")/.."
fail=0

crates() {
    # the crate names of a `cargo tree` (normal and build dependencies)
    sed -E 's/^[^a-z_]*//; s/ .*//' | sort -u
}
forbid() {
    local what="$1" pattern="$2" names="$3" found
    found="$(grep -xE "$pattern" <<< "$names" || true)"
    if [ -n "$found" ]; then
        echo "check-deps: $what depends on: $(tr '\n' ' ' <<< "$found")" >&2
        fail=1
    else
        echo "check-deps: $what: none of $pattern"
    fi
}

core="$(cargo tree --offline -q -e normal,build -p gelcrawl --no-default-features | crates)"
forbid "the library with --no-default-features" "clap|indicatif|ctrlc|tempfile" "$core"
wasm="$(cd web/crate && cargo tree --offline -q -e normal,build --target wasm32-unknown-unknown | crates)"
forbid "the web crate for wasm32" "clap|indicatif|ctrlc|tempfile|rayon" "$wasm"
py="$(cargo tree --offline -q -e normal,build -p gelcrawl-python | crates)"
forbid "the Python extension" "clap|indicatif|ctrlc" "$py"

maths='exp|exp2|expm1|log|log2|log10|log1p|pow|sin|cos|tan|sincos|asin|acos|atan|atan2|sinh|cosh|tanh|hypot'
defined() {
    nm --defined-only "$1" 2> /dev/null | grep -E " [TW] ($maths)\$" | awk '{ print $3 }' | sort -u || true
}
rlib="${CHECK_DEPS_RLIB:-target/release/libgelcrawl.rlib}"
bin="${CHECK_DEPS_BIN:-target/release/gelcrawl}"
for f in "$rlib" "$bin"; do
    [ -f "$f" ] || { echo "check-deps: $f missing: run cargo build --release first" >&2; exit 1; }
done
lib_syms="$(defined "$rlib")"
if [ -n "$lib_syms" ]; then
    echo "check-deps: the library defines C maths symbols: $(tr '\n' ' ' <<< "$lib_syms")" >&2
    fail=1
else
    echo "check-deps: the library (default features) defines no C maths symbol"
fi
bin_count="$(defined "$bin" | wc -l)"
expected="$(tr '|' '\n' <<< "$maths" | wc -l)"
if [ "$bin_count" -ne "$expected" ]; then
    echo "check-deps: the gelcrawl binary defines $bin_count of the $expected C maths symbols" >&2
    fail=1
else
    echo "check-deps: the gelcrawl binary defines all $expected (the libm crate's)"
fi
exit "$fail"
