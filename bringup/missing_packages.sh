#!/usr/bin/env bash
# Prints the names of a Debian package list (default: bringup/debian-packages.txt) that are
# not installed, one per line. A name counts as installed when a package of that name is
# installed, or when an installed package Provides it (NodeSource's nodejs Provides and
# Conflicts with Debian's npm: asking apt for npm then would fail).
set -euo pipefail
list="${1:-$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)/debian-packages.txt}"
declare -A have=()
while IFS=$'\t' read -r name status provides; do
  [[ "$status" == "install ok installed" ]] || continue
  have[$name]=1
  IFS=',' read -ra prov <<<"$provides"
  for p in "${prov[@]}"; do
    p="${p#"${p%%[![:space:]]*}"}"
    p="${p%% *}"
    [[ -n "$p" ]] && have[$p]=1
  done
done < <(dpkg-query -W -f='${Package}\t${Status}\t${Provides}\n' 2>/dev/null)
while read -r pkg _; do
  [[ -z "$pkg" || "$pkg" == \#* ]] && continue
  [[ -n "${have[$pkg]:-}" ]] || echo "$pkg"
done <"$list"
