#!/usr/bin/env bash
# pathview setup: install missing Debian packages, build Release, then act.
#   ./setup.sh            install + build
#   ./setup.sh view       install + build + open the viewer on the Cornell box
#   ./setup.sh test       install + build + run the whole test suite: the
#                         Release build (GCC), again under ASan + UBSan
#                         (clang), the threaded tests under TSan (clang), then
#                         build the fuzz targets (clang) and run each briefly
#                         (what CI runs)
#   ./setup.sh test-release | test-asan | test-tsan | test-tsan-threaded
#                         one of those suites
#   ./setup.sh fuzz [SECONDS]   build and run the libFuzzer targets (clang)
# Idempotent: packages already present are not touched; builds are incremental.
set -euo pipefail
cd "$(dirname "$0")"

packages=(
  build-essential cmake pkg-config clang libclang-rt-14-dev
  libembree-dev libtbb-dev libglm-dev libtinyobjloader-dev libstb-dev
  libtinyexr-dev libtinygltf-dev libcli11-dev nlohmann-json3-dev libgtest-dev
  libglfw3-dev libimgui-dev libgl-dev libepoxy-dev
  xvfb xauth libgl1-mesa-dri python3
  python3-matplotlib
  assimp-testmodels
  parallel
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}" >&2
  sudo_cmd=()
  [ "$(id -u)" -ne 0 ] && sudo_cmd=(sudo)
  "${sudo_cmd[@]}" apt-get update
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y --no-install-recommends "${missing[@]}"
fi

jobs=$(nproc 2>/dev/null || echo 2)
cmake --preset release >/dev/null
cmake --build --preset release -j "$jobs"

# A sanitizer build (CMakePresets.json: `asan` or `tsan`, both clang) and its
# test suite; the test presets set PATHVIEW_TEST_QUICK, which makes the
# statistical tests use fewer samples (tolerances follow the variance), and the
# sanitizer options. Extra ctest arguments (e.g. -R REGEX) follow the name.
sanitized_suite() {
  local name=$1
  shift
  cmake --preset "$name" >/dev/null
  cmake --build --preset "$name" -j "$jobs"
  ctest --preset "$name" -j "$jobs" "$@"
}
# The tests that run code on several threads: the tile loop and its batch
# loop, shards, the loader's parallel parse, path-length tallies, and the
# viewer's render and loading threads (`test-tsan-threaded`, part of `test`);
# `test-tsan` runs every test.
tsan_threaded='^(Render|BatchLoop|BundledScenes/BatchLoopMatchesScalar|Shards|Loader|PathLengths|GuiViewer|GuiStress|GuiLoading|GuiScript)\.'

# The libFuzzer targets (clang, ASan + UBSan) and their seed corpus;
# fuzz_run SECONDS runs each target for SECONDS.
fuzz_build() {
  cmake --preset fuzz >/dev/null
  cmake --build --preset fuzz -j "$jobs" --target fuzz_load_obj
  mkdir -p build/fuzz/corpus build/fuzz/artifacts
  cp -n tests/corpus/*.obj build/fuzz/corpus/ 2>/dev/null || true
  # Seeds with their MTL inline (after a "#mtl" line: see tests/fuzz/fuzz_load_obj.cpp).
  for obj in tests/corpus/*.obj; do
    mtl=$(sed -n 's/^mtllib[[:space:]]*//p' "$obj" | head -n 1 | tr -d '\r')
    if [ -n "$mtl" ] && [ -f "tests/corpus/$mtl" ]; then
      { grep -v '^mtllib' "$obj"; printf '\n#mtl\n'; cat "tests/corpus/$mtl"; } >"build/fuzz/corpus/$(basename "$obj" .obj)-mtl-inline.obj"
    fi
  done
}
fuzz_run() {
  ./build/fuzz/tests/fuzz/fuzz_load_obj build/fuzz/corpus -max_len=16384 -timeout=10 -rss_limit_mb=4096 \
    -artifact_prefix=build/fuzz/artifacts/ -max_total_time="$1"
}

case "${1:-build}" in
  build) ;;
  view)
    shift
    exec ./build/release/app/pathview view assets/cornell-box/cornell-box.obj "$@" ;;
  test)
    ctest --preset release -j "$jobs"
    sanitized_suite asan
    sanitized_suite tsan -R "$tsan_threaded"
    fuzz_build
    fuzz_run 15 ;;
  test-release)
    ctest --preset release -j "$jobs" ;;
  test-asan)
    sanitized_suite asan ;;
  test-tsan)
    sanitized_suite tsan ;;
  test-tsan-threaded)
    sanitized_suite tsan -R "$tsan_threaded" ;;
  fuzz)
    fuzz_build
    fuzz_run "${2:-600}" ;;
  *) echo "usage: $0 [build|view|test|test-release|test-asan|test-tsan|test-tsan-threaded|fuzz [SECONDS]]" >&2; exit 2 ;;
esac
