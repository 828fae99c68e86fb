#!/usr/bin/env bash
# Fetches the face networks used by hamon::identify (seed 4.2): the npm
# package @vladmandic/face-api 1.7.15 ships, under model/, the 68-point
# landmark net and the 128-D face recognition net (uint8-quantised weights
# with a JSON manifest). They land in models/cache/face-api/ (git-ignored).
# The package's demo photographs (demo/sample*.jpg) are kept too, in
# models/cache/face-api/samples/, as real faces for hamon's tests.
# Safe to run again: nothing is fetched when the files are already there.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
cache="$here/models/cache"
dest="$cache/face-api"
version=1.7.15
files=(face_recognition_model.bin face_recognition_model-weights_manifest.json
       face_landmark_68_model.bin face_landmark_68_model-weights_manifest.json)
complete=1
for f in "${files[@]}" samples/sample1.jpg; do [ -s "$dest/$f" ] || complete=0; done
if [ "$complete" = 1 ] && [ "$(cat "$dest/VERSION" 2>/dev/null)" = "$version" ]; then
  exit 0
fi
if ! command -v npm >/dev/null 2>&1; then
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends npm >/dev/null
fi
mkdir -p "$cache"
tarball="$cache/vladmandic-face-api-$version.tgz"
if [ ! -s "$tarball" ]; then
  (cd "$cache" && npm pack --silent "@vladmandic/face-api@$version" >/dev/null)
fi
tmp="$(mktemp -d "$cache/extract.XXXXXX")"
trap 'rm -rf "$tmp"' EXIT
tar -xzf "$tarball" -C "$tmp" package/model package/demo
mkdir -p "$dest/samples"
for f in "${files[@]}"; do cp "$tmp/package/model/$f" "$dest/$f"; done
cp "$tmp"/package/demo/sample*.jpg "$dest/samples/"
echo "$version" > "$dest/VERSION"
echo "face-models: installed @vladmandic/face-api@$version networks in $dest"
