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
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

"$python" -m venv "$work/venv"
"$work/venv/bin/python" -m pip install --quiet --upgrade pip
"$work/venv/bin/python" -m pip wheel --quiet --no-deps --wheel-dir "$work/wheels" "$here"
wheel=$(ls "$work"/wheels/lie_shapes-*.whl)
echo "built $(basename "$wheel")"
"$work/venv/bin/python" -m pip install --quiet "$wheel[test]"

if [ -z "${LIE_BODIES:-}" ] && [ -n "${CARGO_TARGET_DIR:-}" ] && [ -x "$CARGO_TARGET_DIR/release/lie-bodies" ]; then
    export LIE_BODIES="$CARGO_TARGET_DIR/release/lie-bodies"
fi
cd "$work"
"$work/venv/bin/python" -m pytest "$here/tests" -q -p no:cacheprovider "$@"
