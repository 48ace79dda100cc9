#!/usr/bin/env bash
# bringup/missing_packages.sh: this machine has every package of the list (the README's
# commands installed them), a name that no package has or provides is reported, and a name
# that an installed package only Provides counts as installed.
set -euo pipefail
src=$1 work=$2
mkdir -p "$work"
fail() { echo "FAIL: $*"; exit 1; }
missing=$("$src/bringup/missing_packages.sh")
[[ -z "$missing" ]] || fail "packages of the list are not installed: $missing"
# A name that an installed package Provides but that no installed package is called.
provided=$(dpkg-query -W -f='${Status}\t${Provides}\n' | awk -F'\t' '$1=="install ok installed" && $2!="" {print $2}' |
  tr ',' '\n' | sed 's/^ *//; s/ .*//' | sort -u | while read -r n; do
    dpkg-query -W -f='${Status}' "$n" 2>/dev/null | grep -q "install ok installed" || { echo "$n"; break; }
  done)
[[ -n "$provided" ]] || fail "no installed package provides a name of its own (cannot check Provides)"
printf '# test list\n%s\nomni-no-such-package\n\ng++\n' "$provided" >"$work/list.txt"
out=$("$src/bringup/missing_packages.sh" "$work/list.txt")
[[ "$out" == "omni-no-such-package" ]] || fail "expected only omni-no-such-package missing, got: $out"
echo "missing_packages: list complete; '$provided' (only provided) counts as installed; an unknown name is reported"
