#!/usr/bin/env bash
# Builds the libFuzzer harnesses (the `fuzz` preset: clang, ASan + UBSan) and runs them.
# docs/limits.md, "Fuzzing", says what each target covers.
#   scripts/fuzz.sh [-j JOBS] [SECONDS] [TARGET...]   fuzz each TARGET for SECONDS (default 600)
#   scripts/fuzz.sh --ci [-j JOBS]                    CI: every target for 60 s, all at once
#   scripts/fuzz.sh --update-corpus [TARGET...]       minimize fuzz/corpus/<target>/ (merge)
#   scripts/fuzz.sh --build-only                      build the seven targets, run nothing
# Targets: scene, obj, image, report, compare, merge, glob (default: all seven). -j runs at most JOBS targets
# at a time (default: all at once).
#
# A run starts from the repository's corpus, fuzz/corpus/<target>/ (and, outside CI, from the
# bundled scenes, meshes, textures and small goldens too); the corpus grows in
# build/fuzz/corpus/<target>/ (build/fuzz/ci-corpus/<target>/ in CI, from fuzz/corpus/ alone),
# logs go to build/fuzz/logs/<target>.log and every input that crashed, leaked, ran out of memory
# or was slow to build/fuzz/findings/<target>/. A target stops at its first finding. Outside CI
# each finding is also copied to fuzz/regressions/<target>/, where tests/fuzz/ runs it in every
# build: fix it, then commit it. --update-corpus merges what the runs found into
# fuzz/corpus/<target>/ and keeps only the inputs that add coverage.
# Exit status: 1 when any target found something, 2 on a usage error.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"

all=(scene obj image report compare merge glob)
mode=run
seconds=600
jobs=0
usage() {
    echo "fuzz: $1 (usage: scripts/fuzz.sh [--ci | --update-corpus] [-j JOBS] [SECONDS]" \
        "[TARGET...])" >&2
    exit 2
}
while [ $# -gt 0 ]; do
    case $1 in
        --ci)
            mode=ci
            seconds=60
            ;;
        --update-corpus) mode=merge ;;
        --build-only) mode=build ;;
        -j)
            [[ ${2:-} =~ ^[1-9][0-9]*$ ]] || usage "-j needs a positive number"
            jobs=$2
            shift
            ;;
        *) break ;;
    esac
    shift
done
if [ "$mode" = run ] && [[ ${1:-} =~ ^[0-9]+$ ]]; then
    seconds=$1
    shift
fi
[ "$mode" = ci ] && [ $# -gt 0 ] && usage "--ci runs every target for 60 s"
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=("${all[@]}")
for t in "${targets[@]}"; do
    case " ${all[*]} " in
        *" $t "*) ;;
        *)
            echo "fuzz: unknown target '$t' (targets: ${all[*]})" >&2
            exit 2
            ;;
    esac
done
[ "$jobs" -eq 0 ] && jobs=${#targets[@]}

build=build/fuzz
echo "fuzz: configuring preset 'fuzz' in $build"
cmake --preset fuzz >/dev/null
echo "fuzz: building ${targets[*]}"
cmake --build "$build" -j "$(nproc)" --target "${targets[@]/#/fuzz_}"
[ "$mode" = build ] && exit 0

export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
# Leaks inside third-party libraries that we cannot fix (each explained in the file).
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$root/fuzz/lsan.supp:print_suppressions=0}
# The options of every run; -max_len bounds the inputs the fuzzer makes, not the seeds.
fuzz_options=(-max_len=65536 -timeout=10 -rss_limit_mb=2048)
# target_options <target>: what one target adds. The image readers check for leaks at exit only:
# OpenImageIO leaks on every corrupt PNG (fuzz/lsan.supp), and LeakSanitizer's check after each
# such input, a scan of a 400 MB process, took two thirds of their time. They time out after 60 s:
# OpenEXR allocates the sizes a header declares (up to 2 GB), which under AddressSanitizer takes
# about 10 s of CPU time (docs/limits.md, "Fuzzing").
target_options() {
    case $1 in
        image | compare) echo -detect_leaks=0 -timeout=60 ;;
    esac
}

mkdir -p "$build/logs"
if [ "$mode" = merge ]; then
    # The repository's corpus stays small (well under 1 MiB for all five): of the inputs the
    # runs found, the text targets' over 1 KiB and the images' over 16 KiB are left out, and
    # -set_cover_merge keeps a small set of the rest with the same coverage.
    for t in "${targets[@]}"; do
        max_bytes=1024
        case $t in image | compare) max_bytes=16384 ;; esac
        merged=$build/merged/$t
        candidates=$build/merge-candidates/$t
        rm -rf "$merged" "$candidates"
        mkdir -p "$merged" "$candidates" "fuzz/corpus/$t" "$build/corpus/$t"
        cp -n -t "$candidates" "fuzz/corpus/$t"/* 2>/dev/null || true
        find "$build/corpus/$t" -type f -size -$((max_bytes + 1))c -exec cp -n -t "$candidates" {} +
        echo "fuzz: merging $build/corpus/$t into fuzz/corpus/$t"
        # shellcheck disable=SC2046 # the target's options are words
        "$build/fuzz/fuzz_$t" -set_cover_merge=1 -use_counters=0 "${fuzz_options[@]}" $(target_options "$t") "$merged" \
            "$candidates" >"$build/logs/$t.merge.log" 2>&1 || {
            echo "fuzz: $t: merge failed (log $build/logs/$t.merge.log)" >&2
            exit 1
        }
        rm -f "fuzz/corpus/$t"/*
        cp "$merged"/* "fuzz/corpus/$t/"
        echo "fuzz: $t: $(find "fuzz/corpus/$t" -type f | wc -l) files," \
            "$(du -sb "fuzz/corpus/$t" | cut -f1) bytes"
    done
    exit 0
fi

# seed <dir> <files...>: copies the seeds that exist into the corpus folder <dir>.
seed() {
    local dir=$1
    shift
    mkdir -p "$dir"
    local f
    for f in "$@"; do
        [ -f "$f" ] && cp -n "$f" "$dir/$(basename "$f")"
    done
    return 0
}
shopt -s nullglob
corpus_root=$build/corpus
if [ "$mode" = ci ]; then
    # A fresh copy of the repository's corpus, so that every CI run fuzzes from the same start.
    corpus_root=$build/ci-corpus
    rm -rf "$corpus_root"
fi
for t in "${targets[@]}"; do
    seed "$corpus_root/$t" "fuzz/corpus/$t"/*
done
if [ "$mode" = run ]; then
    seed "$corpus_root/scene" scenes/*.json
    seed "$corpus_root/obj" scenes/meshes/*.obj
    seed "$corpus_root/image" scenes/textures/*.png
    # The goldens small enough for -max_len: real EXRs with stencilref's channels and metadata.
    for f in scenes/goldens/*.exr; do
        [ "$(stat -c %s "$f")" -le 65536 ] && seed "$corpus_root/image" "$f"
    done
fi

running=0
for t in "${targets[@]}"; do
    if [ "$running" -ge "$jobs" ]; then
        wait -n || true
        running=$((running - 1))
    fi
    rm -rf "$build/findings/$t"
    mkdir -p "$build/findings/$t"
    rm -f "$build/logs/$t.rc"
    echo "fuzz: running $t for ${seconds}s (log $build/logs/$t.log)"
    (
        rc=0
        # shellcheck disable=SC2046 # the target's options are words
        "$build/fuzz/fuzz_$t" -max_total_time="$seconds" "${fuzz_options[@]}" \
            $(target_options "$t") -print_final_stats=1 -artifact_prefix="$build/findings/$t/" "$corpus_root/$t" \
            >"$build/logs/$t.log" 2>&1 || rc=$?
        echo "$rc" >"$build/logs/$t.rc"
    ) &
    running=$((running + 1))
done
wait

status=0
for t in "${targets[@]}"; do
    log=$build/logs/$t.log
    rc=$(cat "$build/logs/$t.rc")
    execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
    rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
    cov=$(grep -o 'cov: [0-9]* ft: [0-9]*' "$log" | tail -1)
    corpus=$(find "$corpus_root/$t" -type f | wc -l)
    # A slow unit (over 10 s) is reported but not a finding; a timeout is.
    slow=("$build/findings/$t"/slow-unit-*)
    findings=()
    for f in "$build/findings/$t"/*; do
        [[ $(basename "$f") == slow-unit-* ]] || findings+=("$f")
    done
    echo "fuzz: $t: exit $rc, ${execs:-?} runs, ${rate:-?} exec/s, ${cov:-cov: ?}," \
        "corpus $corpus files, ${#findings[@]} finding(s), ${#slow[@]} slow unit(s) in" \
        "$build/findings/$t/"
    if [ "$rc" -ne 0 ] || [ ${#findings[@]} -ne 0 ]; then
        status=1
        grep -m1 -E '^(==[0-9]+==ERROR|SUMMARY|.*runtime error|fuzz harness:)' "$log" || true
        for f in "${findings[@]}"; do
            if [ "$mode" = ci ]; then
                # CI's build folder is thrown away: the log is where the input survives.
                echo "fuzz: $t: keep it as a regression test: decode the base64 below into" \
                    "fuzz/regressions/$t/$(basename "$f"), rerun it with" \
                    "$build/fuzz/fuzz_$t FILE, fix it and commit both"
                base64 -w 0 "$f"
                echo
            else
                mkdir -p "fuzz/regressions/$t"
                cp "$f" "fuzz/regressions/$t/"
                echo "fuzz: $t: copied $f to fuzz/regressions/$t/ (tests/fuzz/ runs it): fix it" \
                    "and commit it"
            fi
        done
    fi
done
exit $status
