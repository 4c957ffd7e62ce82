#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The ABI check of libcinetrack with libabigail, in one place for the baseline, the check
# and the check's own test:
#
#   abi.sh dump LIBRARY HEADER_DIR OUT.abi       the ABI of a library built with -g
#   abi.sh check BASELINE.abi LIBRARY HEADER_DIR  fails on any change the suppressions
#                                                 (cinetrack.suppr) do not allow
#
# HEADER_DIR is the folder of the public header the library was built from
# (capi/include/cinetrack): only the types defined there are part of the ABI, and their
# layouts (member offsets, sizes) are compared, which needs the library's DWARF. The
# baseline names files without their folders (--short-locs), so it does not depend on the
# checkout it was made in; it must name them, or no type in it counts as one of the
# header's and every change to it would be filtered out.
#
# Exit status of check: 0 compatible, 1 an incompatible change (the report says which),
# 2 the check could not run.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
command -v abidw >/dev/null && command -v abidiff >/dev/null ||
  { echo "abi: abidw and abidiff (abigail-tools) are needed" >&2; exit 2; }

absolute() { (cd "$1" && pwd -P); }

case "${1:-}" in
  dump)
    [ $# = 4 ] || { echo "usage: abi.sh dump LIBRARY HEADER_DIR OUT.abi" >&2; exit 2; }
    abidw --exported-interfaces-only --headers-dir "$(absolute "$3")" --drop-private-types \
      --drop-undefined-syms --no-corpus-path --no-comp-dir-path --short-locs \
      --type-id-style hash --out-file "$4" "$2"
    grep -q "<class-decl name='ct_target_state'" "$4" ||
      { echo "abi: $2 has no debug information for the public structs (build it with -g)" >&2; exit 2; }
    ;;
  check)
    [ $# = 4 ] || { echo "usage: abi.sh check BASELINE.abi LIBRARY HEADER_DIR" >&2; exit 2; }
    baseline=$2 library=$3 headers=$(absolute "$4")
    report=$(mktemp)
    trap 'rm -f "$report" "$report.functions"' EXIT
    compare() { # suppression-file
      local status=0
      abidiff --no-default-suppression --suppressions "$1" --fail-no-debug-info \
        --headers-dir2 "$headers" --drop-private-types "$baseline" "$library" >"$report" 2>&1 || status=$?
      # abidiff's status is a bit field: 1 error, 2 usage, 4 an ABI change, 8 an
      # incompatible one.
      if [ $((status & 3)) != 0 ]; then
        cat "$report" >&2
        echo "abi: abidiff could not compare $library with $baseline (status $status)" >&2
        exit 2
      fi
      return $status
    }
    incompatible() {
      cat "$report"
      echo "abi: $library is not compatible with $baseline: within a major version only ct_* functions may be" >&2
      echo "abi: added and struct members appended at the end (docs/API.md, \"Versions\")" >&2
      exit 1
    }
    # First with both rules of cinetrack.suppr: anything reported is incompatible.
    compare "$here/cinetrack.suppr" || incompatible
    # libabigail 2.2 also lets "has_data_member_inserted_at = end" hide a struct whose
    # members were reordered or changed with nothing inserted, so the struct changes are
    # read a second time, with only the function rule: every line of the report must be
    # one of the shapes below, every struct change a size growth plus members inserted at
    # or after the old end. Any other line is a change of some other kind: incompatible.
    sed -n '/^\[suppress_function\]/,/^$/p' "$here/cinetrack.suppr" >"$report.functions"
    compare "$report.functions" || true
    if ! awk '
      { line = $0; sub(/^ +/, "", line) }
      line == "" || line ~ /^(Functions|Variables) changes summary:/ { next }
      line ~ /^[0-9]+ functions? with some indirect sub-type changes?:$/ { next }
      line ~ /^\[C\] .function .* has some indirect sub-type changes:$/ { next }
      line ~ /^parameter [0-9]+ of type .* has sub-type changes:$/ { next }
      line ~ /^in (pointed to|unqualified underlying) type .*:$/ { next }
      line ~ /^underlying type .struct [a-z_0-9]+. .*changed:$/ { old = -1; next }
      line ~ /^type size changed from [0-9]+ to [0-9]+ \(in bits\)$/ {
        split(line, w, " "); old = w[5] + 0
        if (w[7] + 0 > old) next
      }
      line ~ /^[0-9]+ data member insertions?:$/ { next }
      line ~ /^.*, at offset [0-9]+ \(in bits\)/ {
        offset = line; sub(/.*, at offset /, "", offset); sub(/ .*/, "", offset)
        if (old >= 0 && offset + 0 >= old) next
      }
      { print "abi: not an append: " line; bad = 1 }
      END { exit bad }' "$report"; then
      incompatible
    fi
    echo "abi: $library is compatible with $(basename "$baseline")"
    ;;
  *)
    echo "usage: abi.sh dump|check ... (see the top of this file)" >&2
    exit 2
    ;;
esac
