#!/usr/bin/env bash
# Checks that the repository stands alone: no committed file refers to a file that a clone does
# not have, and every relative Markdown link resolves to a committed file or folder. Run by
# scripts/test.sh (and so by CI). Exit status 1 lists every problem found.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"

status=0

# 1. References to files: every name of a Markdown file, header, source, script, CMake or GLSL
#    file written in the Markdown files and in the comments of the code must name a committed
#    file: by its path from the root or from the writing file's folder, as the tail of a
#    committed path, or, written without a folder, by its file name. Includes are the
#    compiler's to check; names in <angle brackets> or after `$` or `}` are placeholders or
#    variables. The files the tool writes (summary.md into report folders) and those the install
#    generates from templates (the CMake package's config files) are let through.
generated='(^|/)summary[.]md$|(^|/)stencilrefConfig(Version)?[.]cmake$'
exts='md|h|hpp|cpp|sh|py|cmake|glsl|inc|supp'
declare -A known=()  # every committed path, and every tail of one ("detail/gl.h", "gl.h")
while IFS= read -r path; do
    tail=$path
    while :; do
        known[$tail]=1
        [[ $tail == */* ]] || break
        tail=${tail#*/}
    done
done < <(git ls-files)
prose() {  # the Markdown, and the comments of everything else
    case "$1" in
        *.md) cat -- "$1" ;;
        *.cpp | *.h | *.glsl | *.inc)
            grep -v '^[[:space:]]*#[[:space:]]*include' -- "$1" | grep -o '//.*' || true ;;
        *.sh | *.cmake | *CMakeLists.txt | *.py | *.yml | .ci/*) grep -o '#.*' -- "$1" || true ;;
    esac
}
while IFS= read -r file; do
    dir=$(dirname "$file")
    while IFS= read -r name; do
        [ -z "$name" ] || [[ $name =~ $generated ]] && continue
        [ -n "${known[$name]:-}" ] || [ -e "$dir/$name" ] && continue
        echo "check-repo: $file refers to '$name', which the repository does not have"
        status=1
    done < <(prose "$file" |
        grep -oE "(^|[^A-Za-z0-9_./~<>\$}-])[A-Za-z0-9_~-][A-Za-z0-9_.~-]*(/[A-Za-z0-9_.~-]+)*[.]($exts)([^A-Za-z0-9_.]|[.][^A-Za-z0-9_]|[.]?$)" |
        sed -E "s/^[^A-Za-z0-9_~-]//; s/[^A-Za-z0-9_]+$//" | sort -u)
done < <(git ls-files -- ':!fuzz/corpus' ':!fuzz/regressions' ':!*.exr' ':!*.png' ':!*.obj' ':!*.json')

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
    echo "check-repo: every file named is in the repository; every Markdown link resolves"
fi
exit $status
