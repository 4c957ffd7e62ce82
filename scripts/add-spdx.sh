#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Puts the line `SPDX-License-Identifier: MIT` at the top of every project source, in that
# language's comment syntax, after a shebang line where there is one:
#
#   C, C headers (also shared with GLSL)   /* SPDX-License-Identifier: MIT */
#   C++, C#, GLSL                          // SPDX-License-Identifier: MIT
#   CMake, shell, Python                   # SPDX-License-Identifier: MIT
#
# Idempotent: a file that already names an SPDX identifier in its first five lines is left
# as it is, so running it again changes nothing.
#
#   scripts/add-spdx.sh [--check] [source-root (the repository)]
#
# --check changes nothing: it lists every source without the line and exits 1 if there is
# one (the ctest `spdx_headers` runs this). The sources are the files git tracks (or, in
# a tree that is not a git checkout, every file outside build/ and dist/); test inputs
# (the fuzz corpus and regressions) are data, not sources.
set -euo pipefail
check=0
if [ "${1:-}" = "--check" ]; then
  check=1
  shift
fi
root=$(cd "${1:-$(dirname "${BASH_SOURCE[0]}")/..}" && pwd)
cd "$root"

list_files() {
  if git -C "$root" rev-parse --is-inside-work-tree >/dev/null 2>&1; then
    git -C "$root" ls-files -z --cached --others --exclude-standard
  else
    find . -path ./build -prune -o -path ./dist -prune -o -path ./.git -prune -o -type f -print0 |
      sed -z 's|^\./||'
  fi
}

# The comment style of one file: c (/* */), slash (//), hash (#) or nothing when the file
# is no source of ours.
style_of() {
  local f=$1
  case "$f" in
    tests/fuzz/corpus/* | tests/fuzz/regressions/*) return 0 ;;
  esac
  case "$f" in
    *.c | *.h) echo c ;;
    *.cpp | *.hpp | *.cc | *.cs | *.glsl | *.comp | *.rgen | *.rchit | *.rmiss | *.rahit | *.rint | \
      *.vert | *.frag) echo slash ;;
    CMakeLists.txt | */CMakeLists.txt | *.cmake | *.cmake.in | *.sh | *.py) echo hash ;;
    *)
      # Scripts without an extension (such as .ci/run) are known by their shebang.
      if [ -f "$f" ] && head -c 2 "$f" | grep -q '^#!' &&
        head -n 1 "$f" | grep -Eq '(ba|da|z)?sh|python'; then
        echo hash
      fi
      ;;
  esac
}

has_spdx() { head -n 5 "$1" | grep -q 'SPDX-License-Identifier:'; }

missing=0
while IFS= read -r -d '' f; do
  [ -f "$f" ] || continue
  style=$(style_of "$f")
  [ -n "$style" ] || continue
  has_spdx "$f" && continue
  if [ $check = 1 ]; then
    echo "spdx: $f has no SPDX-License-Identifier line (run scripts/add-spdx.sh)"
    missing=$((missing + 1))
    continue
  fi
  case "$style" in
    c) line='/* SPDX-License-Identifier: MIT */' ;;
    slash) line='// SPDX-License-Identifier: MIT' ;;
    hash) line='# SPDX-License-Identifier: MIT' ;;
  esac
  tmp=$(mktemp "$f.spdx.XXXXXX")
  if head -c 2 "$f" | grep -q '^#!'; then
    { head -n 1 "$f"; printf '%s\n' "$line"; tail -n +2 "$f"; } >"$tmp"
  else
    { printf '%s\n' "$line"; cat "$f"; } >"$tmp"
  fi
  chmod --reference="$f" "$tmp"
  mv "$tmp" "$f"
  echo "spdx: $f"
done < <(list_files)

if [ $check = 1 ]; then
  if [ $missing -gt 0 ]; then
    echo "spdx: $missing source(s) without an SPDX-License-Identifier line" >&2
    exit 1
  fi
  echo "spdx: every source names its license"
fi
