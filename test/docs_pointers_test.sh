#!/usr/bin/env bash
# Every pointer into the documentation resolves: each `docs/...` path named
# in the sources, scripts, CMake files and Markdown pages, and each relative
# link of a Markdown page, names a file or folder that exists.
#   test/docs_pointers_test.sh <source dir>
# Paths into ../shared (the data and the project's contract, beside the
# repository) are checked only where ../shared is there.
set -uo pipefail
root=${1:?usage: docs_pointers_test.sh <source dir>}
cd "$root" || exit 1

files=$(find core solvers trackers tools test examples scripts cmake docs .ci \
             -type f \( -name '*.h' -o -name '*.cc' -o -name '*.md' -o -name '*.sh' -o -name '*.cmake' \
                        -o -name '*.in' -o -name 'CMakeLists.txt' -o -name run \) 2>/dev/null;
       ls README.md CMakeLists.txt third_party_notes.md)
broken=0
checked=0
report() { echo "$1: points at $2, which does not exist"; broken=$((broken + 1)); }

# docs/... anywhere, taken from the repository's root. A path with a shell
# variable or a placeholder in it ($name, <name>) is a pattern, not a file.
while IFS=: read -r file path; do
  case "$path" in *'$'* | *'<'* | *'*'*) continue ;; esac
  path=${path%%[.,:;\`\)\"\']}
  path=${path%.}
  case "$path" in ../shared/*) [ -d ../shared ] || continue ;; esac
  checked=$((checked + 1))
  [ -e "$path" ] || report "$file" "$path"
done < <(grep -oE '(\.\./shared/)?docs/[A-Za-z0-9_./$<>*-]+' $files /dev/null)

# Markdown links [text](target), taken from the page's folder.
for page in $(printf '%s\n' $files | grep '\.md$'); do
  dir=$(dirname "$page")
  while read -r target; do
    target=${target%%#*}
    case "$target" in '' | http://* | https://* | mailto:*) continue ;; esac
    checked=$((checked + 1))
    [ -e "$dir/$target" ] || report "$page" "$target"
  done < <(grep -oE '\]\([^) ]+\)' "$page" | sed -E 's/^\]\((.*)\)$/\1/')
done

echo "docs pointers: $checked checked, $broken broken"
[ "$broken" -eq 0 ]
