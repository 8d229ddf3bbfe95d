#!/usr/bin/env bash
# Runs fuzz targets for a bounded time each, starting from their checked-in
# seed corpora, and fails on the first crash, hang (one input over 10 s) or
# out-of-memory. Inputs the fuzzer adds go to fuzz/work/ (git-ignored).
#
# usage: fuzz/run.sh SECONDS [TARGET...]      (every target when none is named)
#
# Needs cargo-fuzz (`cargo install cargo-fuzz`); runs on the stable toolchain
# through RUSTC_BOOTSTRAP=1. FUZZ_TARGET_DIR sets the build directory;
# FUZZ_JOBS how many targets run at once (default 1; each fuzzer is one
# process on one core).
set -euo pipefail
cd "$(dirname "$0")"
seconds=${1:?usage: fuzz/run.sh SECONDS [TARGET...]}
shift
export RUSTC_BOOTSTRAP=1
target_dir=(--target-dir "${FUZZ_TARGET_DIR:-target}")
if [ $# -gt 0 ]; then
    targets=("$@")
else
    mapfile -t targets < <(cargo fuzz list)
fi

# Build every target first, then run the binaries themselves: what runs is
# what was built, even if the sources change meanwhile.
for target in "${targets[@]}"; do
    cargo fuzz build "${target_dir[@]}" "$target"
done
binaries="${target_dir[1]}/$(rustc -vV | sed -n 's/^host: //p')/release"

# One target's run: its summary line, or its log's tail and a failure.
run_target() {
    local target=$1 log="work/$1.log" scratch="$PWD/work/tmp-$1" runs time
    mkdir -p "work/$target" "artifacts/$target"
    # A temporary folder of the run's own (a target's scratch files go there,
    # removed after a clean run, kept after a failure).
    rm -rf "$scratch" && mkdir -p "$scratch"
    # Absolute paths: a target may change its working folder.
    if ! TMPDIR="$scratch" "$binaries/$target" "$PWD/work/$target" "$PWD/corpus/$target" \
        -artifact_prefix="$PWD/artifacts/$target/" -max_total_time="$seconds" -timeout=10 \
        -rss_limit_mb=2048 -print_final_stats=1 >"$log" 2>&1; then
        tail -n 60 "$log" >&2
        echo "fuzz $target: FAILED (input saved under fuzz/artifacts/$target; log $log; scratch files in $scratch)" >&2
        return 1
    fi
    rm -rf "$scratch"
    runs=$(grep -Eo 'stat::number_of_executed_units: *[0-9]+' "$log" | grep -Eo '[0-9]+$')
    time=$(grep -Eo 'Done [0-9]+ runs in [0-9]+ second' "$log" | grep -Eo '[0-9]+ second' | grep -Eo '[0-9]+')
    echo "fuzz $target: ${runs} executions in ${time} s, no crash"
}

# FUZZ_JOBS targets at a time; every one runs, and any failure fails the whole.
jobs=${FUZZ_JOBS:-1}
failed=0
running=()
for target in "${targets[@]}"; do
    run_target "$target" &
    running+=("$!")
    if [ "${#running[@]}" -ge "$jobs" ]; then
        wait "${running[0]}" || failed=1
        running=("${running[@]:1}")
    fi
done
for pid in "${running[@]}"; do
    wait "$pid" || failed=1
done
if [ "$failed" -ne 0 ]; then
    echo "fuzz: a target failed (above)" >&2
    exit 1
fi
