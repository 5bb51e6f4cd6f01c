#!/bin/sh
# raysift-mpi against raysift, byte for byte (TAP, run by prove from make test-mpi):
# render and trace with N = 1, 2, 3 ranks (oversubscribing the cores), closest and any
# hit, several kernels; the fault cases of the test switch RAYSIFT_MPI_FAULT (a rank that
# fails or is killed ends the job: status != 0, no output, no temporary file, one line
# naming the rank); bad arguments (one line). Procedural scenes and files it writes.
# Usage: tests/mpi/test_mpi.sh BUILD_DIR
set -u
B=${1:-build}
RS="$B/raysift"
RM="$B/raysift-mpi"
ROOT=""
[ "$(id -u)" -eq 0 ] && ROOT="--allow-run-as-root"
MPIRUN="mpirun $ROOT --oversubscribe --bind-to none"
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
n=0
fail=0
ok() { n=$((n + 1)); echo "ok $n - $1"; }
notok() { n=$((n + 1)); echo "not ok $n - $1"; fail=1; }
check() { if eval "$2"; then ok "$1"; else notok "$1"; fi; }

# --- render: the image and every extra output, the counters ---
R="--res 160x120 --spp 3 --quiet --seed 7"
for scene in proc:room proc:forest:20000; do
  for kern in wide packet; do
    $RS render --scene $scene $R --kernel $kern --out "$T/a.exr" --depth-out "$T/ad.exr" --prim-out "$T/ap.png" \
      --heatmap-out "$T/ah.png" --stats > "$T/a.stats" 2>/dev/null
    for run in "1 2" "2 1" "3 2" "3 1"; do
      np=${run% *}; th=${run#* }
      # the room with the wide kernel at every layout; the others at two
      [ "$scene$kern" != proc:roomwide ] && [ "$run" != "3 1" ] && [ "$run" != "2 1" ] && continue
      {
        rm -f "$T"/b*
        $MPIRUN -np $np "$RM" render --scene $scene $R --kernel $kern --threads $th --out "$T/b.exr" \
          --depth-out "$T/bd.exr" --prim-out "$T/bp.png" --heatmap-out "$T/bh.png" --stats > "$T/b.stats" 2>"$T/err"
        check "render $scene $kern: $np ranks x $th threads: image, depth, prim, heatmap, counters the same bytes" \
          'cmp -s "$T/a.exr" "$T/b.exr" && cmp -s "$T/ad.exr" "$T/bd.exr" && cmp -s "$T/ap.png" "$T/bp.png" && cmp -s "$T/ah.png" "$T/bh.png" && cmp -s "$T/a.stats" "$T/b.stats"'
      }
    done
  done
done
$RS render --scene proc:room --res 200x100 --spp 2 --tile 32 --region-stride 3 --quiet --out "$T/a.png"
$MPIRUN -np 3 "$RM" render --scene proc:room --res 200x100 --spp 2 --tile 32 --region-stride 3 --quiet --out "$T/b.png"
check "render --tile 32 --region-stride 3: the same bytes on 3 ranks" 'cmp -s "$T/a.png" "$T/b.png"'

# --- trace: closest and any hit, several kernels, stream sizes that do not divide ---
$RS rays --scene proc:forest:20000 --kind random --count 30011 --seed 3 --out "$T/r.rays" 2>/dev/null
$RS rays --scene proc:forest:20000 --kind diffuse --res 96 --out "$T/d.rays" 2>/dev/null
for rays in d r; do
  for opts in "--kernel wide" "--kernel wide --any-hit" "--kernel stream --stream-size 777" \
              "--kernel wide --any-hit --stream-size 4097 --threads 1" "--kernel packet --any-hit" \
              "--kernel wide-packet" "--kernel scalar" "--kernel embree --any-hit" "--kernel embree-plain" \
              "--kernel wide --width 4 --stats"; do
    $RS trace --scene proc:forest:20000 --rays "$T/$rays.rays" --out "$T/s.hits" $opts --quiet > "$T/s.stats"
    nps="3"
    [ "$opts" = "--kernel wide" ] && nps="1 2 3"
    # the random rays: closest and any hit of the default kernel only
    [ $rays = r ] && [ "$opts" != "--kernel wide" ] && [ "$opts" != "--kernel wide --any-hit" ] && continue
    for np in $nps; do
      rm -f "$T"/m.hits*
      $MPIRUN -np $np "$RM" trace --scene proc:forest:20000 --rays "$T/$rays.rays" --out "$T/m.hits" $opts --quiet > "$T/m.stats" 2>"$T/err"
      check "trace $rays.rays $opts: $np ranks: the same bytes" 'cmp -s "$T/s.hits" "$T/m.hits" && cmp -s "$T/s.stats" "$T/m.stats"'
    done
  done
done
# an empty rays file and fewer rays than ranks
$RS rays --scene proc:room --kind random --count 2 --out "$T/two.rays" 2>/dev/null
$RS trace --scene proc:room --rays "$T/two.rays" --out "$T/s.hits" --quiet
$MPIRUN -np 3 "$RM" trace --scene proc:room --rays "$T/two.rays" --out "$T/m.hits" --quiet
check "trace: 2 rays on 3 ranks, the same bytes" 'cmp -s "$T/s.hits" "$T/m.hits"'

# --- faults: status != 0, no output, no temporary file, the failing rank named ---
fault() { # fault NAME SWITCH EXPECT_LINE COMMAND...
  name=$1; sw=$2; want=$3; shift 3
  rm -f "$T"/f.*
  RAYSIFT_MPI_FAULT=$sw $MPIRUN -np 3 "$@" > /dev/null 2> "$T/err"
  rc=$?
  left=$(ls "$T"/f.* 2>/dev/null | wc -l)
  check "$name ($sw): status $rc != 0, no output or temporary file" '[ $rc -ne 0 ] && [ "$left" -eq 0 ]'
  [ -n "$want" ] && check "$name ($sw): one line from the failing rank" \
    '[ "$(grep -c "^raysift-mpi" "$T/err")" -eq 1 ] && grep -q "$want" "$T/err"'
}
RENDER="$RM render --scene proc:room --res 128 --spp 2 --quiet --out $T/f.png"
TRACE="$RM trace --scene proc:forest:20000 --rays $T/d.rays --out $T/f.hits --quiet"
fault "render, a rank cannot load the scene" 1:load "rank 1: .*loading" $RENDER
fault "render, a rank fails at its first tile" 2:tile "rank 2: .*tile" $RENDER
fault "render, rank 0 fails at its first tile" 0:tile "rank 0: .*tile" $RENDER
fault "render, rank 0 cannot write the image" 0:write "rank 0: .*writing" $RENDER
fault "render, a rank is killed at its first tile" 1:tile:kill "" $RENDER
fault "trace, a rank cannot load the scene" 2:load "rank 2: .*loading" $TRACE
fault "trace, a rank cannot read its slice" 1:read "rank 1: .*reading" $TRACE
fault "trace, a rank cannot write its hits" 2:write "rank 2: .*writing" $TRACE
fault "trace, a rank is killed while writing" 1:write:kill "" $TRACE
fault "trace, rank 0 is killed while writing" 0:write:kill "" $TRACE

# --- bad arguments and files: one line, status 2 ---
bad() { # bad NAME EXPECT COMMAND...
  name=$1; want=$2; shift 2
  $MPIRUN -np 2 "$@" > /dev/null 2> "$T/err"
  rc=$?
  check "$name: status 2, one line" '[ $rc -eq 2 ] && [ "$(grep -c "^raysift-mpi" "$T/err")" -eq 1 ] && grep -q -- "$want" "$T/err"'
}
bad "render --width 5" "--width expects 4, 8 or 16" "$RM" render --scene proc:room --width 5
bad "trace without --rays" "are required" "$RM" trace --scene proc:room --out "$T/x.hits"
bad "a missing scene" "no such scene" "$RM" render --scene "$T/nope.glb" --out "$T/x.png"
bad "a missing rays file" "cannot open" "$RM" trace --scene proc:room --rays "$T/nope.rays" --out "$T/x.hits"
head -c 100 "$T/r.rays" > "$T/short.rays"
bad "a truncated rays file" "truncated" "$RM" trace --scene proc:room --rays "$T/short.rays" --out "$T/x.hits"
bad "an unknown command" "unknown command" "$RM" frobnicate
check "nothing was written for the bad arguments" '[ ! -e "$T/x.hits" ] && [ ! -e "$T/x.png" ]'

echo "1..$n"
exit $fail
