#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Holds the product code (sdk/, backends/, capi/) to its size limits: no C or C++ source
# or header over 700 lines, no function over 60 lines (clang-tidy's
# readability-function-size, the only check it runs). Prints what is over and exits 1.
#
#   scripts/check-sizes.sh BUILD_DIR   BUILD_DIR holds compile_commands.json
#                                      (configure with -DCMAKE_EXPORT_COMPILE_COMMANDS=ON)
#
# Functions are measured in the translation units the build compiles, and in the project
# headers they include; sources a build leaves out (the Vulkan backend without Vulkan)
# are measured only for their length. CINETRACK_CLANG_TIDY names another clang-tidy.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"

max_file_lines=700
max_function_lines=60
build_dir=${1:?usage: scripts/check-sizes.sh BUILD_DIR (configured with -DCMAKE_EXPORT_COMPILE_COMMANDS=ON)}
build_dir=$(cd "$build_dir" && pwd)
database=$build_dir/compile_commands.json
[ -f "$database" ] || { echo "check-sizes: no $database (configure with -DCMAKE_EXPORT_COMPILE_COMMANDS=ON)" >&2; exit 2; }
tidy=${CINETRACK_CLANG_TIDY:-clang-tidy}
command -v "$tidy" >/dev/null || { echo "check-sizes: $tidy not found" >&2; exit 2; }

failed=0

long_files=$(find sdk backends capi \( -name '*.cpp' -o -name '*.c' -o -name '*.h' \) -print0 |
  xargs -0 wc -l | awk -v max=$max_file_lines '$2 != "total" && $1 > max { print "  " $2 ": " $1 " lines" }')
if [ -n "$long_files" ]; then
  echo "check-sizes: files over $max_file_lines lines:"
  echo "$long_files"
  failed=1
fi

# The database's product sources, relative to the root.
units=$(python3 - "$database" "$root" <<'EOF'
import json, os, sys
root = sys.argv[2]
seen = set()
for entry in json.load(open(sys.argv[1])):
    path = os.path.normpath(os.path.join(entry.get("directory", ""), entry["file"]))
    rel = os.path.relpath(path, root)
    if rel.split(os.sep)[0] in ("sdk", "backends", "capi") and rel not in seen:
        seen.add(rel)
        print(rel)
EOF
)

[ -n "$units" ] || { echo "check-sizes: $database names no source of sdk/, backends/ or capi/" >&2; exit 2; }

logs=$(mktemp -d)
trap 'rm -rf "$logs"' EXIT
config="{CheckOptions: [{key: readability-function-size.LineThreshold, value: $max_function_lines}]}"
export tidy build_dir config logs root
# shellcheck disable=SC2016
printf '%s\n' $units | xargs -P 2 -I{} sh -c \
  '"$tidy" -p "$build_dir" --quiet --checks="-*,readability-function-size" --config="$config" \
     --header-filter="^$root/(sdk|backends|capi)/" "$1" >"$logs/$(echo "$1" | tr / _).log" 2>&1 || true' _ {}

# Each warning is followed by a note with the count; a header's functions appear once per
# unit including it.
long_functions=$(cat "$logs"/*.log | awk -v root="$root/" '
  / warning: function .* exceeds recommended size/ {
    where = $1; sub(/:[0-9]+:$/, "", where); sub(root, "", where)
    name = $0; sub(/^[^\x27]*\x27/, "", name); sub(/\x27.*$/, "", name)
    next
  }
  where != "" && / note: [0-9]+ lines including/ {
    count = $0; sub(/^.* note: /, "", count); sub(/ lines.*$/, "", count)
    print "  " where ": " name " " count " lines"
    where = ""
  }' | sort -u)
errors=$(cat "$logs"/*.log | grep -E '(^|: )error: ' || true)

if [ -n "$long_functions" ]; then
  echo "check-sizes: functions over $max_function_lines lines:"
  echo "$long_functions"
  failed=1
fi
if [ -n "$errors" ]; then
  echo "check-sizes: clang-tidy could not read some sources:"
  echo "$errors"
  failed=1
fi
[ $failed = 0 ] && echo "check-sizes: $(printf '%s\n' $units | wc -l) sources, no file over $max_file_lines lines, no function over $max_function_lines"
exit $failed
