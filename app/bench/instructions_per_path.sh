#!/usr/bin/env bash
# Instructions per path and per ray of a render, counted by callgrind (perf's
# hardware counters are not available on this project's virtual machines;
# `perf stat -e instructions:u` says "not supported"). Only the work inside
# Renderer::render_pass is counted: camera rays, paths, light samples, film
# writes, not loading or the BVH build. (Toggling on render_pass, not
# render_tile: render_tile tail-calls its per-loop lambdas, which callgrind's
# toggle then misses. With one thread, TBB runs every tile inside
# render_pass on the calling thread; do not pass --threads.) An instruction count does not depend
# on the machine's load, so two builds can be compared one after the other.
#   app/bench/instructions_per_path.sh PATHVIEW_EXE SCENE.obj [render options]
# defaults: 64 x 64, 4 spp, one thread; options given after SCENE override them.
set -euo pipefail
if [ $# -lt 2 ]; then
  echo "usage: $0 PATHVIEW_EXE SCENE.obj [render options]" >&2
  exit 2
fi
exe=$1 scene=$2
shift 2
command -v valgrind >/dev/null || { echo "$0: valgrind is not installed (apt-get install valgrind)" >&2; exit 2; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
valgrind --tool=callgrind --callgrind-out-file="$work/cg.out" --toggle-collect='pv::Renderer::render_pass*' \
  "$exe" render "$scene" --width 64 --height 64 --spp 4 --threads 1 "$@" --json --out "$work/image.exr" \
  >"$work/report.json" 2>"$work/valgrind.log" || { cat "$work/valgrind.log" >&2; exit 1; }
python3 - "$work" <<'PY'
import json, sys
work = sys.argv[1]
report = json.load(open(f"{work}/report.json"))
instructions = None
for line in open(f"{work}/cg.out"):
    if line.startswith("totals:") or line.startswith("summary:"):
        instructions = int(line.split()[1])
if not instructions:
    sys.exit("no instruction count in callgrind's output (was render_tile renamed?)")
paths = report["paths"]
rays = report["extension_rays"] + report["shadow_rays"]
print(f"paths {paths}  rays {rays}  instructions {instructions}")
print(f"instructions per path {instructions / paths:.0f}  per ray {instructions / rays:.0f}  rays per path {rays / paths:.2f}")
PY
