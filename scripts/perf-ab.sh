#!/usr/bin/env bash
# A/B of two stencilref binaries on the renderers' benchmarks, as docs/performance.md describes:
# RUNS interleaved rounds (default 9), each running `bench trace` and `bench raster` (stencil
# series, 1 and 2 threads) of OLD, then of NEW, every process with --repeat 3. Prints the medians
# over the rounds and NEW/OLD: the renderer's frame Mrays/s (higher is better) and the raster
# frame time in ms (lower is better). Run it on a machine that is otherwise idle.
#   scripts/perf-ab.sh OLD NEW [RUNS]
set -euo pipefail
if [ $# -lt 2 ]; then
    echo "usage: scripts/perf-ab.sh OLD NEW [RUNS]" >&2
    exit 2
fi
old=$1 new=$2 runs=${3:-9}
for bin in "$old" "$new"; do
    [ -x "$bin" ] || { echo "perf-ab: not an executable: $bin" >&2; exit 2; }
done
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
for i in $(seq 1 "$runs"); do
    for tag in old new; do
        bin=$old
        [ "$tag" = new ] && bin=$new
        "$bin" bench trace --repeat 3 --json "$dir/trace.$tag.$i.json" >/dev/null
        for t in 1 2; do
            "$bin" bench raster --repeat 3 --threads "$t" --json "$dir/raster$t.$tag.$i.json" \
                >/dev/null
        done
    done
    echo "perf-ab: round $i of $runs done" >&2
done
python3 - "$dir" "$runs" <<'PY'
import json, statistics, sys
d, runs = sys.argv[1], int(sys.argv[2])
def load(name):
    with open(f'{d}/{name}') as f:
        return json.load(f)
for t in (1, 2):
    m = {}
    for tag in ('old', 'new'):
        trace = [r['oursMraysPerSecond']['frame']
                 for i in range(1, runs + 1) for r in load(f'trace.{tag}.{i}.json')['runs']
                 if r['threads'] == t and not r['layers']]
        raster = [load(f'raster{t}.{tag}.{i}.json')['series']['stencil']['frameMs']
                  for i in range(1, runs + 1)]
        m[tag] = statistics.median(trace), statistics.median(raster)
    (to, ro), (tn, rn) = m['old'], m['new']
    print(f'{t} thread(s): trace Mrays/s old {to:.2f} new {tn:.2f} new/old {tn / to:.3f}; '
          f'raster stencil frame ms old {ro:.1f} new {rn:.1f} new/old {rn / ro:.3f} '
          f'({runs} interleaved rounds)')
PY
