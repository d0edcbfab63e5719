#!/bin/sh
# The README's main job: generate an example animation, describe it, and measure a lossy
# version of it against the original. usage: demo.sh RIPPLE MAKE_EXAMPLE OUTDIR
set -eu
ripple=$1 make_example=$2 out=$3
"$make_example" "$out"
"$ripple" info "$out/wave.pc2"
"$ripple" eval "$out/wave.pc2" "$out/wave-q10.pc2" --mesh "$out/wave.obj"
"$ripple" pyramid "$out/wave.pc2"
