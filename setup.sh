#!/usr/bin/env bash
# pathview setup: install missing Debian packages, build Release, then act.
#   ./setup.sh            install + build
#   ./setup.sh view       install + build + open the viewer on the Cornell box
#   ./setup.sh test       install + build + run the whole test suite
# Idempotent: packages already present are not touched; the build is incremental.
set -euo pipefail
cd "$(dirname "$0")"

packages=(
  build-essential cmake pkg-config
  libembree-dev libtbb-dev libglm-dev libtinyobjloader-dev libstb-dev
  libtinyexr-dev libcli11-dev nlohmann-json3-dev libgtest-dev
  libglfw3-dev libimgui-dev libgl-dev
  xvfb xauth libgl1-mesa-dri python3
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

case "${1:-build}" in
  build) ;;
  view)
    shift
    exec ./build/release/app/pathview view assets/cornell-box/cornell-box.obj "$@" ;;
  test)
    shift
    ctest --preset release -j "$jobs" "$@" ;;
  *) echo "usage: $0 [build|view|test]" >&2; exit 2 ;;
esac
