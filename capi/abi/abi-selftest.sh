#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# A test of the ABI check itself (abi.sh with cinetrack.suppr): scratch libraries built
# from patched copies of the public header must pass or fail it as the rules say.
#
#   abi-selftest.sh HEADER_DIR [C compiler (cc)]
#
# Each scratch library is one stub source that takes every public struct by pointer (and
# by const pointer, as most of the ABI's functions do), so
# the library's DWARF describes every layout the real library's does. A baseline is made
# from the unpatched header, then each variant is checked against it:
#   unchanged                                            passes
#   a member appended to ct_target_state, a function added   passes (what the rules allow)
#   ct_target_state's velocity and desired_velocity swapped  fails (same type and size:
#                                                        only the offsets tell)
#   the swap together with an appended member             fails (an append must not
#                                                        hide a change before it)
#   ct_plan_info's last member removed                   fails
#   one function removed                                  fails
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
headers=$(cd "$1" && pwd)
cc=${2:-cc}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# variant NAME EDIT...: a copy of the header with the edits (python3 snippets on `s`, the
# header's text) applied, then a scratch library built from it.
structs=$(sed -n 's/^typedef struct \(ct_[a-z_]*\) {$/\1/p' "$headers/cinetrack.h")
build() { # name extra-source
  local dir=$work/$1
  {
    echo '#include "cinetrack/cinetrack.h"'
    for s in $structs; do
      echo "CT_API void ct_selftest_uses_${s#ct_}($s* p);"
      echo "void ct_selftest_uses_${s#ct_}($s* p) { (void)p; }"
      echo "CT_API void ct_selftest_reads_${s#ct_}(const $s* p);"
      echo "void ct_selftest_reads_${s#ct_}(const $s* p) { (void)p; }"
    done
    printf '%s\n' "$2"
  } >"$dir/stub.c"
  "$cc" -std=c99 -g -O0 -shared -fPIC -fvisibility=hidden -I "$dir/include" "$dir/stub.c" \
    -o "$dir/libcinetrack.so"
}
variant() { # name python-edit extra-source
  local dir=$work/$1
  mkdir -p "$dir/include/cinetrack"
  python3 - "$headers/cinetrack.h" "$dir/include/cinetrack/cinetrack.h" "$2" <<'PY'
import sys
src, dst, edit = sys.argv[1:]
s = open(src).read()
before = s
exec(edit)
if edit and s == before:
    sys.exit("abi-selftest: the edit changed nothing: " + edit)
open(dst, "w").write(s)
PY
  build "$1" "${3:-}"
}

variant baseline ''
"$here/abi.sh" dump "$work/baseline/libcinetrack.so" "$work/baseline/include/cinetrack" "$work/baseline.abi"

failures=0
expect() { # pass|fail name
  local status=0
  "$here/abi.sh" check "$work/baseline.abi" "$work/$2/libcinetrack.so" "$work/$2/include/cinetrack" \
    >"$work/$2.log" 2>&1 || status=$?
  if [ $status = 2 ]; then
    echo "abi-selftest: $2: the check could not run"; cat "$work/$2.log"; failures=$((failures + 1))
  elif { [ "$1" = pass ] && [ $status = 0 ]; } || { [ "$1" = fail ] && [ $status = 1 ]; }; then
    echo "abi-selftest: $2: $([ "$1" = pass ] && echo passes || echo fails) the check, as it must"
    sed -n 's/^abi: not an append: /  not an append: /p' "$work/$2.log" | head -n 3
  else
    echo "abi-selftest: $2: expected to $1 the check, but it did not:"
    cat "$work/$2.log"
    failures=$((failures + 1))
  fi
}

swap='s = s.replace("  double velocity[3];", "  double @V[3];").replace("  double desired_velocity[3];", "  double velocity[3];").replace("  double @V[3];", "  double desired_velocity[3];")'
swap_check='assert s.index("double desired_velocity[3]") < s.index("double velocity[3]")'
append='s = s.replace("  double yaw_rate;", "  double yaw_rate;\n  double appended_by_the_selftest;", 1)'

variant unchanged ''
variant appended "$append" 'CT_API void ct_selftest_added(void); void ct_selftest_added(void) {}'
variant swapped "$swap
$swap_check"
variant swapped_and_appended "$swap
$swap_check
$append"
last_plan_member=$(awk '/^typedef struct ct_plan_info/,/^} ct_plan_info;/' "$headers/cinetrack.h" | sed -n 's/^  [a-z0-9_]* \([a-z_0-9]*\);.*/\1/p' | tail -n 1)
variant removed_member "import re; s = re.sub(r'\n  [a-z0-9_]+ ${last_plan_member};[^\n]*(?=\n} ct_plan_info;)', '', s)"
variant removed_function ''
sed -i '/ct_selftest_uses_plan_info/d' "$work/removed_function/stub.c"
build_removed() { "$cc" -std=c99 -g -O0 -shared -fPIC -fvisibility=hidden -I "$work/removed_function/include" \
  "$work/removed_function/stub.c" -o "$work/removed_function/libcinetrack.so"; }
build_removed

expect pass unchanged
expect pass appended
expect fail swapped
expect fail swapped_and_appended
expect fail removed_member
expect fail removed_function
[ $failures = 0 ] || { echo "abi-selftest: $failures case(s) wrong" >&2; exit 1; }
echo "abi-selftest: the ABI check tells every case apart"
