#!/usr/bin/env bash
# Checks that the repository stands alone: no committed file names the briefing documents that
# a clone does not have, and every relative Markdown link resolves to a committed file or
# folder. Run by scripts/test.sh (and so by CI). Exit status 1 lists every problem found.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"

status=0
self=scripts/check-repo.sh

# 1. Names of documents outside the repository. The patterns are written with character
#    classes so that this script does not match itself.
outside='(^|[^A-Za-z0-9_.])shared[/]|DESIGN[.]md|seed-notes[.]md|EMBREE-NOTES[.]md|STYLE[.]md'
if hits=$(git grep -nIE "$outside" -- . ":!$self"); then
    echo "check-repo: these lines refer to files outside the repository:"
    echo "$hits"
    status=1
fi

# 2. Relative Markdown links: [text](target) and ![alt](target), anchors and titles dropped.
while IFS= read -r md; do
    dir=$(dirname "$md")
    while IFS= read -r target; do
        target=${target%%#*}
        target=${target%% *}
        [ -z "$target" ] && continue
        case "$target" in
            http://* | https://* | mailto:* | file://*) continue ;;
        esac
        if [[ $target == /* ]]; then
            path=${target#/}
        else
            path="$dir/$target"
        fi
        if [ ! -e "$path" ]; then
            echo "check-repo: $md: broken link to '$target'"
            status=1
        elif [ -f "$path" ] && ! git ls-files --error-unmatch -- "$path" >/dev/null 2>&1; then
            echo "check-repo: $md: link to '$target', which is not committed"
            status=1
        fi
    done < <(grep -oE '\]\([^)]+\)' "$md" | sed -E 's/^\]\(//; s/\)$//')
done < <(git ls-files -- '*.md')

if [ $status -eq 0 ]; then
    echo "check-repo: no references outside the repository; every Markdown link resolves"
fi
exit $status
