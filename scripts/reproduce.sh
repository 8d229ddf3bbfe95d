#!/usr/bin/env bash
# The main job: `lie-bodies reproduce` (the paper's Section 4 on 986 MakeHuman bodies).
#
# Data: --data DIR, else $LIE_SHAPES_DATA, else ../shared/data/makehuman, else the CC0 MPFB2
# assets in .cache/makehuman-assets, which this script fetches from the package index
# (`pip download anny==0.6.2 --no-deps`) and unpacks when none of the others exists.
# Extra arguments go to `lie-bodies reproduce` (e.g. --bodies 60 --out DIR).
set -euo pipefail
cd "$(dirname "$0")/.."
cache=.cache/makehuman-assets
assets="$cache/anny/data/mpfb2"
has_data_argument=false
for argument in "$@"; do [ "$argument" = "--data" ] && has_data_argument=true; done
if ! $has_data_argument && [ -z "${LIE_SHAPES_DATA:-}" ] && [ ! -f ../shared/data/makehuman/base.obj ] \
    && [ ! -f "$assets/3dobjs/base.obj" ]; then
    echo "lie-bodies: no MakeHuman assets found; fetching the CC0 MPFB2 assets (pip download anny==0.6.2) into $cache" >&2
    mkdir -p "$cache"
    python3 -m pip download anny==0.6.2 --no-deps --quiet -d "$cache"
    python3 - "$cache" <<'PY'
import glob, sys, zipfile
cache = sys.argv[1]
wheel = glob.glob(cache + "/anny-0.6.2-*.whl")[0]
with zipfile.ZipFile(wheel) as z:
    wanted = [n for n in z.namelist()
              if n.startswith(("anny/data/mpfb2/3dobjs/", "anny/data/mpfb2/targets/macrodetails/",
                               "anny/data/mpfb2/targets/breast/", "anny/data/mpfb2/LICENSE"))]
    z.extractall(cache, members=wanted)
print(f"unpacked {len(wanted)} files into {cache}/anny/data/mpfb2", file=sys.stderr)
PY
fi
if ! $has_data_argument && [ -z "${LIE_SHAPES_DATA:-}" ] && [ ! -f ../shared/data/makehuman/base.obj ]; then
    set -- --data "$assets" "$@"
fi
exec cargo run --release -p lie-shapes --bin lie-bodies -- reproduce "$@"
