#!/bin/sh
# The README's main job: generate an example animation, describe it, encode it, decode it,
# measure the decoded animation against the original, and show its pyramid.
# usage: demo.sh RIPPLE MAKE_EXAMPLE OUTDIR
set -eu
ripple=$1 make_example=$2 out=$3
"$make_example" "$out"
"$ripple" info "$out/wave.pc2"
"$ripple" encode "$out/wave.pc2" -o "$out/wave.rpl" --force
"$ripple" decode "$out/wave.rpl" -o "$out/wave-decoded.pc2" --force
"$ripple" eval "$out/wave.pc2" "$out/wave-decoded.pc2" --mesh "$out/wave.obj" --stream "$out/wave.rpl"
"$ripple" pyramid "$out/wave.pc2"
