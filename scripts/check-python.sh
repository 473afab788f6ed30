#!/usr/bin/env bash
# The Python package (python/, docs/python.md): installs it into a virtualenv with the README's
# one command (`pip install ./python`; maturin builds the extension in the shared target/),
# runs its pytest suite (python/tests/, against the CLI binary) and executes the quickstart
# notebook, comparing it with the committed rendered one (scripts/check-notebook.py).
#
# Environment: GELCRAWL_BIN (a built gelcrawl binary; default: cargo build --release),
# PYTHON_VENV (virtualenv directory; default: a temporary one, removed on exit).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
venv="${PYTHON_VENV:-$work/venv}"
source "$root/scripts/common.sh"
bin="$(realpath "$(gelcrawl_bin)")"

[ -x "$venv/bin/python" ] || python3 -m venv "$venv"
pip=("$venv/bin/python" -m pip install --quiet --disable-pip-version-check)
start=$SECONDS
"${pip[@]}" numpy pandas pytest meshio tqdm nbclient nbformat ipykernel matplotlib
echo "test dependencies installed in $((SECONDS - start)) s"
start=$SECONDS
(cd "$root" && "${pip[@]}" ./python)
echo "pip install ./python took $((SECONDS - start)) s"
start=$SECONDS
(cd "$root/python/tests" && GELCRAWL_BIN="$bin" "$venv/bin/python" -m pytest -q -p no:cacheprovider .)
echo "pytest took $((SECONDS - start)) s"
start=$SECONDS
(cd "$root" && "$venv/bin/python" scripts/check-notebook.py docs/notebooks/quickstart.ipynb)
echo "notebook check took $((SECONDS - start)) s"
