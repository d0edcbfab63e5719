#!/bin/sh
# docs/editing.md states the adaptive defaults that `ripple edit --help` prints
# (--block-threshold, --min-block): the two drifted apart once (0.05 and 4 in the document
# while the code had 0.2 and 20). And docs/params.md states the encoder's table of bounds
# (rpl_encoder_param_bounds(), printed by tests/param_table.c as "| `field` | range | default |"):
# each printed row must begin a line of the document.
# usage: check_doc_defaults.sh RIPPLE_EDIT DOCS_EDITING_MD PARAM_TABLE DOCS_PARAMS_MD
set -eu
edit=$1 doc=$2 table=$3 params=$4
help=$("$edit" --help | tr '\n' ' ' | tr -s ' ')
text=$(tr '\n' ' ' < "$doc" | tr -s ' ')
help_t=$(printf '%s' "$help" | sed -n 's/.*--block-threshold T.*(0 <= T < 1, default \([0-9.]*\)).*/\1/p')
help_n=$(printf '%s' "$help" | sed -n 's/.*--min-block N[^(]*(default \([0-9]*\)).*/\1/p')
doc_t=$(printf '%s' "$text" | sed -n 's/.*`--block-threshold`, default \([0-9.]*\)).*/\1/p')
doc_n=$(printf '%s' "$text" | sed -n 's/.*`--min-block` (default \([0-9]*\)).*/\1/p')
bad=0
for v in help_t help_n doc_t doc_n; do
  eval "x=\$$v"
  [ -n "$x" ] || { echo "not found: $v"; bad=1; }
done
[ "$bad" = 0 ] || exit 1
[ "$help_t" = "$doc_t" ] || { echo "--block-threshold: help says $help_t, $doc says $doc_t"; bad=1; }
[ "$help_n" = "$doc_n" ] || { echo "--min-block: help says $help_n, $doc says $doc_n"; bad=1; }
[ "$bad" = 0 ] && echo "defaults agree: --block-threshold $help_t, --min-block $help_n"
rows=$("$table")
[ -n "$rows" ] || { echo "$table printed no rows"; exit 1; }
n=0
while IFS= read -r row; do
  n=$((n + 1))
  # the row's three cells begin a line of the document (grep -F: the text as it is)
  if ! grep -F -- "$row" "$params" | grep -q "^"; then
    echo "$params does not state the table's row: $row"; bad=1; continue
  fi
  found=0
  while IFS= read -r line; do
    case $line in "$row"*) found=1 ;; esac
  done <<LINES
$(grep -F -- "$row" "$params")
LINES
  [ "$found" = 1 ] || { echo "$params: no line starts with: $row"; bad=1; }
done <<ROWS
$rows
ROWS
[ "$bad" = 0 ] && echo "docs/params.md states the $n bounds of the table"
exit $bad
