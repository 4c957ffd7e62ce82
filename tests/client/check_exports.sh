#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The shared library must export exactly the functions the public header declares: no
# C++ symbol leaks out, and nothing documented is missing.
set -euo pipefail
library=$1
header=$2
exported=$(nm -D --defined-only "$library" | awk '$2 == "T" || $2 == "W" { print $3 }' | sort -u)
declared=$(grep -oE 'CT_API[^(]*\b(ct_[a-z0-9_]+)\(' "$header" | grep -oE 'ct_[a-z0-9_]+\($' | tr -d '(' | sort -u)
if [ "$exported" != "$declared" ]; then
  echo "exported symbols differ from the header's declarations:"
  diff <(echo "$declared") <(echo "$exported") | sed 's/^</  declared, not exported:/; s/^>/  exported, not declared:/'
  exit 1
fi
echo "$(echo "$exported" | wc -l) symbols, all ct_*, exactly the documented API"
