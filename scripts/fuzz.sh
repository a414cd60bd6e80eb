#!/usr/bin/env bash
# Builds the libFuzzer harnesses (the `fuzz` preset: clang, ASan + UBSan) and runs them, all the
# named targets at once, each for SECONDS (default 600). Targets: scene, obj, image, report
# (default: all four). docs/limits.md, "Fuzzing", says what each covers.
#   scripts/fuzz.sh [SECONDS] [TARGET...]
# Corpora grow in build/fuzz/corpus/<target>/ (seeded from the repository's scenes, meshes,
# textures, goldens and fuzz/corpus/), logs go to build/fuzz/logs/<target>.log and every input
# that crashed, leaked, ran out of memory or timed out to build/fuzz/findings/<target>/.
# A target stops at its first finding. Exit status: 1 when any target found something.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"

seconds=600
if [[ ${1:-} =~ ^[0-9]+$ ]]; then
    seconds=$1
    shift
fi
all=(scene obj image report)
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=("${all[@]}")
for t in "${targets[@]}"; do
    case "$t" in
        scene | obj | image | report) ;;
        *)
            echo "fuzz: unknown target '$t' (targets: ${all[*]})" >&2
            exit 2
            ;;
    esac
done

build=build/fuzz
echo "fuzz: configuring preset 'fuzz' in $build"
cmake --preset fuzz >/dev/null
echo "fuzz: building ${targets[*]}"
cmake --build "$build" -j "$(nproc)" --target "${targets[@]/#/fuzz_}"

# seed <target> <files...>: copies the seeds that exist into the target's corpus.
seed() {
    local dir=$build/corpus/$1
    shift
    mkdir -p "$dir"
    local f
    for f in "$@"; do
        [ -f "$f" ] && cp -n "$f" "$dir/$(basename "$f")"
    done
    return 0
}
shopt -s nullglob
seed scene scenes/*.json
seed obj scenes/meshes/*.obj fuzz/corpus/obj/*
seed image scenes/textures/*.png
# The goldens small enough for -max_len: real EXRs with stencilref's channels and metadata.
for f in scenes/goldens/*.exr; do
    [ "$(stat -c %s "$f")" -le 65536 ] && seed image "$f"
done
seed report fuzz/corpus/report/*

export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
# Leaks inside third-party libraries that we cannot fix (each explained in the file).
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$root/fuzz/lsan.supp:print_suppressions=0}
mkdir -p "$build/logs"
pids=()
for t in "${targets[@]}"; do
    mkdir -p "$build/findings/$t"
    echo "fuzz: running $t for ${seconds}s (log $build/logs/$t.log)"
    "$build/fuzz/fuzz_$t" -max_total_time="$seconds" -max_len=65536 -timeout=10 \
        -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$build/findings/$t/" \
        "$build/corpus/$t" >"$build/logs/$t.log" 2>&1 &
    pids+=($!)
done

status=0
for i in "${!targets[@]}"; do
    t=${targets[$i]}
    rc=0
    wait "${pids[$i]}" || rc=$?
    execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$build/logs/$t.log" | tail -1)
    rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$build/logs/$t.log" | tail -1)
    corpus=$(find "$build/corpus/$t" -type f | wc -l)
    findings=$(find "$build/findings/$t" -type f | wc -l)
    echo "fuzz: $t: exit $rc, ${execs:-?} runs, ${rate:-?} exec/s, corpus $corpus files," \
        "$findings finding(s) in $build/findings/$t/"
    if [ "$rc" -ne 0 ] || [ "$findings" -ne 0 ]; then
        status=1
        grep -m1 -E '^(==[0-9]+==ERROR|SUMMARY|.*runtime error)' "$build/logs/$t.log" || true
    fi
done
exit $status
