#!/usr/bin/env bash
# The Python package's tests as a user would run them: the wheel built by
# maturin (through pip, as `pip install lie-shapes/python` builds it), installed
# into a fresh virtual environment with its test extra from the package index,
# and pytest run there, outside the source tree (so the installed package is
# the one tested). Arguments go to pytest.
#
#   bash lie-shapes/python/test-in-venv.sh [-k laws]
#
# LIE_SHAPES_DATA names the MakeHuman assets (tests that need them skip
# without, and fail under LIE_SHAPES_REQUIRE_DATA=1); LIE_BODIES the
# lie-bodies program (default: $CARGO_TARGET_DIR/release/lie-bodies).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
python="${PYTHON:-python3}"
# LIE_SHAPES_VENV_DIR: where the fresh environment is made (its venv/ and
# wheels/ removed first; default a temporary folder, removed at the end). CI gives a fixed folder:
# the interpreter's path is part of pyo3's build configuration, so a new path
# every run rebuilds the extension.
if [ -n "${LIE_SHAPES_VENV_DIR:-}" ]; then
    mkdir -p "$LIE_SHAPES_VENV_DIR"
    work=$(cd "$LIE_SHAPES_VENV_DIR" && pwd)
    # Only what this script makes there is removed, never the folder itself.
    rm -rf "$work/venv" "$work/wheels"
else
    work=$(mktemp -d)
    trap 'rm -rf "$work"' EXIT
fi
# maturin builds pyo3 with its own environment (PYO3_BUILD_EXTENSION_MODULE,
# PYO3_CONFIG_FILE); in the workspace's target folder each alternation with a
# plain `cargo build` would rebuild pyo3, numpy and the extension, so the
# wheel gets a target folder of its own beside it.
workspace_target="${CARGO_TARGET_DIR:-}"
if [ -n "$workspace_target" ]; then
    mkdir -p "$workspace_target"
    workspace_target=$(cd "$workspace_target" && pwd)
    export CARGO_TARGET_DIR="$workspace_target/python-wheel"
fi

"$python" -m venv "$work/venv"
"$work/venv/bin/python" -m pip install --quiet --upgrade pip
"$work/venv/bin/python" -m pip wheel --quiet --no-deps --wheel-dir "$work/wheels" "$here"
wheel=$(ls "$work"/wheels/lie_shapes-*.whl)
echo "built $(basename "$wheel")"
"$work/venv/bin/python" -m pip install --quiet "$wheel[test]"

if [ -z "${LIE_BODIES:-}" ] && [ -n "$workspace_target" ] && [ -x "$workspace_target/release/lie-bodies" ]; then
    export LIE_BODIES="$workspace_target/release/lie-bodies"
fi
cd "$work"
"$work/venv/bin/python" -m pytest "$here/tests" -q -p no:cacheprovider "$@"
