#!/bin/sh
# Runs each libFuzzer target: replays its regression inputs, then fuzzes for SECONDS from
# seeds made here (valid files of each kind). A crash leaves its input in
# build-fuzz/crashes/TARGET/: add it to tests/fuzz/regress/TARGET/ with the fix.
# usage: tests/fuzz/run.sh FUZZ_DIR SECONDS RAYSIFT TARGET...  (FUZZ_JOBS: targets at a time)
set -eu
DIR=$1; SECS=$2; RS=$3; shift 3
seeds=$(mktemp -d /tmp/raysift-fuzz-seeds.XXXXXX)
trap 'rm -rf "$seeds"' EXIT
mkdir -p "$seeds/fuzz_gltf" "$seeds/fuzz_obj" "$seeds/fuzz_rayfile" "$seeds/fuzz_kernels"
printf 'o quad\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\nusemtl a\nf 1/1/1 2/1/1 3/1/1 4/1/1\nf -4 -3 -2\nl 1 2\n' > "$seeds/fuzz_obj/quad.obj"
# seeds: the small real scene if present (copied to the temporary corpus only), tiny rays files
for f in ../shared/scenes/cornellbox-glossy/cornellbox-glossy.glb "${RAYSIFT_SCENES:-/nonexistent}/cornellbox-glossy/cornellbox-glossy.glb"; do
  [ -f "$f" ] && cp "$f" "$seeds/fuzz_gltf/cornell.glb" && break
done
printf '{"asset":{"version":"2.0"},"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}],"meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],"accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3"}],"bufferViews":[{"buffer":0,"byteLength":36}],"buffers":[{"byteLength":36,"uri":"data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA"}]}' > "$seeds/fuzz_gltf/tri.gltf"
"$RS" rays --scene proc:soup:50 --kind random --count 20 --out "$seeds/fuzz_rayfile/r.rays"
"$RS" rays --scene proc:soup:50 --kind random --count 40 --seed 3 --out "$seeds/fuzz_kernels/r.rays"
tail -c +17 "$seeds/fuzz_kernels/r.rays" > "$seeds/fuzz_kernels/raw" && rm "$seeds/fuzz_kernels/r.rays"
# one target: its replay and its run, its messages into $DIR/$t.out, 1 if anything failed
fuzz_one() {
  t=$1; st=0
  mkdir -p "$DIR/crashes/$t" "$DIR/corpus/$t"
  if [ -d "tests/fuzz/regress/$t" ] && [ -n "$(ls -A "tests/fuzz/regress/$t" 2>/dev/null)" ]; then
    echo "fuzz: $t: replaying tests/fuzz/regress/$t"
    "$DIR/$t" tests/fuzz/regress/"$t"/* > "$DIR/$t.replay.log" 2>&1 || { echo "fuzz: $t: a regression input fails (see $DIR/$t.replay.log)"; st=1; }
  fi
  echo "fuzz: $t: ${SECS} s"
  if "$DIR/$t" -max_total_time="$SECS" -max_len=65536 -timeout=20 -rss_limit_mb=4096 -print_final_stats=1 \
       -artifact_prefix="$DIR/crashes/$t/" "$DIR/corpus/$t" "$seeds/$t" > "$DIR/$t.log" 2>&1; then
    echo "fuzz: $t: $(grep -E '^stat::number_of_executed_units' "$DIR/$t.log" | sed 's/.*: *//') inputs, no crash"
  else
    echo "fuzz: $t: FAILED, input saved in $DIR/crashes/$t/ (log: $DIR/$t.log)"; tail -n 30 "$DIR/$t.log"; st=1
  fi
  return "$st"
}
# The targets JOBS at a time (default: the cores; a libFuzzer run is one process on one
# core), each for SECONDS; their messages in the order named, a failure in the status.
jobs=${FUZZ_JOBS:-$(nproc 2>/dev/null || echo 1)}
status=0
while [ "$#" -gt 0 ]; do
  batch=""; k=0
  while [ "$#" -gt 0 ] && [ "$k" -lt "$jobs" ]; do
    ( if fuzz_one "$1" > "$DIR/$1.out" 2>&1; then echo 0; else echo 1; fi > "$DIR/$1.rc" ) &
    batch="$batch $1"; k=$((k + 1)); shift
  done
  wait
  for t in $batch; do
    cat "$DIR/$t.out"
    [ "$(cat "$DIR/$t.rc")" = 0 ] || status=1
  done
done
[ "$status" = 0 ] && echo "fuzz: all targets ran clean"
exit "$status"
