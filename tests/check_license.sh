#!/bin/sh
# The repository has the licence meson.build declares: a LICENSE file with the MIT text, and
# meson.build's project license 'MIT' (the file was missing once); the Python package says
# the same.
# usage: check_license.sh SOURCE_ROOT
set -eu
root=$1
[ -f "$root/LICENSE" ] || { echo "no LICENSE file in $root"; exit 1; }
head -1 "$root/LICENSE" | grep -qx "MIT License" || { echo "LICENSE is not the MIT License"; exit 1; }
grep -q "Permission is hereby granted, free of charge" "$root/LICENSE" ||
  { echo "LICENSE lacks the MIT permission notice"; exit 1; }
grep -q "license: 'MIT'" "$root/meson.build" || { echo "meson.build does not declare license: 'MIT'"; exit 1; }
if [ -f "$root/python/pyproject.toml" ] && grep -qi '^license' "$root/python/pyproject.toml"; then
  grep -i '^license' "$root/python/pyproject.toml" | grep -q MIT ||
    { echo "python/pyproject.toml declares another licence"; exit 1; }
fi
echo "LICENSE: MIT, as meson.build says"
