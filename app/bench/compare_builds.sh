#!/usr/bin/env bash
# Compares the throughput of two pathview builds side by side: runs
# `pathview bench --parts throughput` alternately with each, ROUNDS times, and
# prints the median paths/s, rays/s and integrator/Embree ratio of each and the
# median after/before ratio. A change's speed-up is measured like this, on one
# (noisy, shared) machine, in one run.
#   app/bench/compare_builds.sh BEFORE_EXE AFTER_EXE ROUNDS SCENE.obj [bench options]
set -euo pipefail
if [ $# -lt 4 ]; then
  echo "usage: $0 BEFORE_EXE AFTER_EXE ROUNDS SCENE.obj [bench options]" >&2
  exit 2
fi
before=$1 after=$2 rounds=$3
shift 3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
for ((i = 0; i < rounds; ++i)); do
  for which in before after; do
    exe=$before
    [ "$which" = after ] && exe=$after
    "$exe" bench "$@" --parts throughput --rounds 1 --out "$work/$which" >/dev/null 2>&1
    tail -n 1 "$work/$which/throughput.csv" >>"$work/$which.csv"
  done
done
python3 - "$work" <<'PY'
import csv, statistics, sys
cols = "width,height,threads,rounds,paths_per_second,extension_rays_per_second,shadow_rays_per_second,rays_per_second,embree_rays_per_second,ratio_to_embree,one_thread_paths_per_second,thread_scaling,rays_per_path,embree_batched_rays_per_second,ratio_to_embree_batched".split(",")
runs = {w: [dict(zip(cols, map(float, r))) for r in csv.reader(open(f"{sys.argv[1]}/{w}.csv"))] for w in ("before", "after")}
n = len(runs["before"])
for key in ("paths_per_second", "rays_per_second", "ratio_to_embree", "ratio_to_embree_batched", "one_thread_paths_per_second"):
    if not all(key in r for w in runs for r in runs[w]):
        continue  # a build whose bench does not report it
    b = statistics.median(r[key] for r in runs["before"])
    a = statistics.median(r[key] for r in runs["after"])
    pair = statistics.median(x[key] / y[key] for x, y in zip(runs["after"], runs["before"]))
    print(f"{key:30s} before {b:12.4g}  after {a:12.4g}  median after/before {pair:.3f}  ({n} pairs)")
PY
