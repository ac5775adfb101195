#!/bin/sh
# symcheck.sh NM OBJ... - fail when a library object references a forbidden symbol (heap,
# stdio, process exit, ...: the list is host_tests/forbidden_symbols.txt, shared with
# port/cortex-m/fw_report.py). Prints each offending object and symbol; exit 1 if any.
nm_tool=$1; shift
[ $# -gt 0 ] || { echo "symcheck: no objects given" >&2; exit 2; }
list="$(dirname "$0")/forbidden_symbols.txt"
names=$(sed -e 's/#.*//' -e 's/[[:space:]]//g' "$list" | grep -v '^$') || {
  echo "symcheck: cannot read $list" >&2; exit 2; }
status=0
for obj in "$@"; do
  syms=$("$nm_tool" -u "$obj" 2>/dev/null) || { echo "symcheck: cannot read $obj" >&2; exit 2; }
  found=$(printf '%s\n' "$syms" | awk '{print $NF}' | sed 's/@.*//' | grep -Fx "$names")
  if [ -n "$found" ]; then
    echo "symcheck: $obj references forbidden symbols: $(echo $found)"
    status=1
  fi
done
[ $status -eq 0 ] && echo "symcheck: $# objects clean (no heap, stdio or exit)"
exit $status
