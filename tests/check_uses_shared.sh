#!/bin/sh
# A program links the shared library as a user's would: it needs LIBRARY (its soname) and
# defines none of the library's rpl_ functions itself (no static copy slipped in), and every
# rpl_ symbol it uses is one the library exports.
# usage: check_uses_shared.sh PROGRAM LIBRARY
set -eu
prog=$1 lib=$2
soname=$(objdump -p "$lib" | awk '$1 == "SONAME" {print $2}')
objdump -p "$prog" | grep -q "NEEDED *$soname\$" || { echo "$prog does not need $soname"; exit 1; }
own=$(nm --defined-only "$prog" | awk '$3 ~ /^rpl_/ {print $3}')
[ -z "$own" ] || { echo "$prog defines library functions itself:"; echo "$own"; exit 1; }
used=$(nm -D --undefined-only "$prog" | awk '$2 ~ /^rpl_/ {print $2}')
exported=$(nm -D --defined-only "$lib" | awk '{print $3}')
bad=0
for s in $used; do
  echo "$exported" | grep -qx "$s" || { echo "not exported by $lib: $s"; bad=1; }
done
echo "$(echo "$used" | wc -w) library functions used through $soname"
exit $bad
