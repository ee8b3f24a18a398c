#!/usr/bin/env bash
# Prints one md5 per bundled scene, sampler, light-sampling mode and path loop
# of a pathview build's linear (PFM) render at a small size. Two builds that
# should render the same images print the same lines:
#   diff <(app/bench/image_digests.sh BEFORE_EXE) <(app/bench/image_digests.sh AFTER_EXE)
#   app/bench/image_digests.sh EXE [WIDTH SPP]   (default 64 x 64, 4 spp)
set -euo pipefail
if [ $# -lt 1 ]; then
  echo "usage: $0 EXE [WIDTH SPP]" >&2
  exit 2
fi
exe=$1 size=${2:-64} spp=${3:-4}
assets="$(cd "$(dirname "$0")/../../assets" && pwd)"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
for obj in "$assets"/*/*.obj; do
  scene=$(basename "$obj" .obj)
  for sampler in sobol independent; do
    for mode in bsdf nee mis; do
      for loop in batch scalar; do
        out="$work/$scene-$sampler-$mode-$loop.pfm"
        "$exe" render "$obj" --width "$size" --height "$size" --spp "$spp" --sampler "$sampler" \
          --light-sampling "$mode" --path-loop "$loop" --out "$out" >/dev/null 2>&1 ||
          { echo "$scene $sampler $mode $loop: render failed"; continue; }
        echo "$scene $sampler $mode $loop $(md5sum <"$out" | cut -d' ' -f1)"
      done
    done
  done
done
