#!/bin/sh
# The shared library exports exactly the public API: every defined dynamic symbol starts with
# rpl_ and is declared in a public header; internal functions stay hidden.
# usage: check_exports.sh LIBRARY INCLUDE_DIR
set -eu
lib=$1 inc=$2
syms=$(nm -D --defined-only "$lib" | awk '$2 ~ /^[TDBR]$/ {print $3}' | sort)
[ -n "$syms" ] || { echo "no exported symbols in $lib"; exit 1; }
bad=0
for s in $syms; do
  case $s in
    rpl_*) ;;
    _init|_fini|_edata|_end|__bss_start) continue ;;
    *) echo "exported but not rpl_: $s"; bad=1; continue ;;
  esac
  if ! grep -q "\\b$s(" "$inc"/ripple/*.h; then
    echo "exported but in no public header: $s"; bad=1
  fi
done
echo "$(echo "$syms" | wc -l) exported symbols checked"
exit $bad
