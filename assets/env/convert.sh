#!/bin/sh
# Reproduces the panoramas in this folder from the npm package @pmndrs/assets.
# Needs npm, base64 (coreutils) and oiiotool (Debian: openimageio-tools).
# Only a maintainer runs this; the build and the tests use the committed files.
set -eu

version=1.7.0  # tarball sha1 46e14926f6a40b44ac44bde8140b423148b9221f
out_dir=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

cd "$work"
npm pack --loglevel=error "@pmndrs/assets@$version" >/dev/null
tar xzf "pmndrs-assets-$version.tgz"

# Each hdri/NAME.exr.js is `export default 'data:application/exr;base64,...'`.
decode() {
    sed -e "s|^export default 'data:application/exr;base64,||" -e "s|'[[:space:]]*\$||" \
        "package/hdri/$1.exr.js" | base64 -d > "$1.exr"
}

# The package's EXRs are DWAB (lossy, which tinyexr cannot read); its DCT rings
# below zero around the sun and the lamps. A radiance map must not be negative,
# so clamp at zero, then write ZIP-compressed half EXR and Radiance RGBE.
convert() {
    decode "$1"
    oiiotool "$1.exr" --clamp:min=0 -d half --compression zip -o "$out_dir/$2.exr"
    oiiotool "$1.exr" --clamp:min=0 -o "$out_dir/$2.hdr"
}

convert dawn kiara_1_dawn_512
convert studio studio_small_03_512
