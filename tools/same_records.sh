#!/bin/sh
# Same records as before: builds BASE (a commit) in a temporary worktree and this tree in
# BUILD, then traces the same rays through both with every kernel, width and query, and
# renders the same small image with each kernel, comparing the outputs byte for byte.
# Rays: random, camera and diffuse rays of procedural scenes, and of the real scenes when
# they are present. A refactoring that claims "behaviour unchanged" runs this against the
# commit before it.
# usage: tools/same_records.sh BASE [BUILD]   (exit 0: every output identical)
set -eu
BASE=$1
BUILD=${2:-build}
work=$(mktemp -d /tmp/raysift-same.XXXXXX)
trap 'git worktree remove --force "$work/base" >/dev/null 2>&1 || true; rm -rf "$work"' EXIT
git worktree add --detach "$work/base" "$BASE" >/dev/null 2>&1
echo "same_records: building $BASE and this tree"
make -C "$work/base" -j2 --no-print-directory build/raysift >/dev/null
make -j2 --no-print-directory "$BUILD/raysift" >/dev/null
OLD="$work/base/build/raysift"
NEW="$BUILD/raysift"
# renders are compared pixel for pixel (float32 EXR), not header for header
g++ -std=c++17 -O1 -o "$work/image_pixels" tools/image_pixels.cpp -lOpenImageIO -lOpenImageIO_Util
scenes="proc:room proc:forest:20000 proc:soup:3000:7 proc:sphere:48"
for s in cornellbox-glossy sibenik; do
  "$NEW" info "$s" >/dev/null 2>&1 && scenes="$scenes $s"
done
fail=0 runs=0
for s in $scenes; do
  name=$(echo "$s" | tr ':' '_')
  "$NEW" rays --scene "$s" --kind random --count 60000 --seed 3 --out "$work/$name.random.rays"
  "$NEW" rays --scene "$s" --kind camera --res 192 --out "$work/$name.camera.rays"
  "$NEW" rays --scene "$s" --kind diffuse --res 192 --seed 5 --out "$work/$name.diffuse.rays"
  for kind in random camera diffuse; do
    r="$work/$name.$kind.rays"
    for k in scalar:8 stream:4 stream:8 stream:16 packet:4 packet:8 packet:16 wide:4 wide:8 wide:16 \
             wide-packet:4 wide-packet:8 wide-packet:16; do
      kern=${k%%:*} w=${k##*:}
      for q in closest any; do
        for iso in watertight mt; do
          flags="--kernel $kern --width $w --isect $iso --threads 2 --quiet"
          [ "$q" = any ] && flags="$flags --any-hit"
          # shellcheck disable=SC2086
          "$OLD" trace --scene "$s" --rays "$r" --out "$work/old.hits" $flags
          # shellcheck disable=SC2086
          "$NEW" trace --scene "$s" --rays "$r" --out "$work/new.hits" $flags
          runs=$((runs + 1))
          if ! cmp -s "$work/old.hits" "$work/new.hits"; then
            echo "same_records: DIFFERENT: $s $kind rays, $flags"
            fail=1
          fi
        done
      done
    done
  done
  for kern in scalar stream packet wide wide-packet; do
    for th in 1 2; do
      "$OLD" render --scene "$s" --res 96 --spp 2 --kernel "$kern" --threads $th --out "$work/old.exr" --quiet
      "$NEW" render --scene "$s" --res 96 --spp 2 --kernel "$kern" --threads $th --out "$work/new.exr" --quiet
      "$work/image_pixels" "$work/old.exr" > "$work/old.raw"
      "$work/image_pixels" "$work/new.exr" > "$work/new.raw"
      runs=$((runs + 1))
      cmp -s "$work/old.raw" "$work/new.raw" || { echo "same_records: DIFFERENT: render $s --kernel $kern --threads $th"; fail=1; }
    done
  done
done
echo "same_records: $runs outputs compared against $BASE: $([ $fail = 0 ] && echo 'all identical' || echo 'some differ')"
exit $fail
