#!/bin/sh
# make bench, section 8: raysift-mpi on this machine (ranks x threads, the cores
# oversubscribed where ranks x threads > cores), its outputs checked byte for byte against
# raysift's, and the model of docs/distributed.md evaluated with the per-tile time and
# the scene build measured here. Writes OUT/distributed.csv and OUT/distributed.md.
# usage: bench/distributed.sh BUILD OUT SCENE RES SPP RUNS [CONFIGS]
#   CONFIGS: "kind ranks threads" triples, kind raysift or mpi (default: five of them)
set -eu
BUILD=$1; OUT=$2; SCENE=$3; RES=$4; SPP=$5; RUNS=$6
CONFIGS=${7:-"raysift 1 2,mpi 1 2,mpi 2 1,mpi 2 2,mpi 3 1"}
RS="$BUILD/raysift"; RM="$BUILD/raysift-mpi"
CORES=$(nproc 2>/dev/null || echo 2)
ROOT=""; [ "$(id -u)" -eq 0 ] && ROOT="--allow-run-as-root"
W=$(mktemp -d); trap 'rm -rf "$W"' EXIT
CSV="$OUT/distributed.csv"; MD="$OUT/distributed.md"
if [ ! -x "$RM" ]; then echo "raysift-mpi was not built (no mpicc): section skipped" > "$MD"; : > "$CSV"; exit 0; fi
# without the real scenes: the manifest's procedural stand-in
if ! "$RS" info "$SCENE" > /dev/null 2>&1; then
  m=$(sed -n 's/^fallback //p' "scenes/$SCENE.scene" 2>/dev/null || true); SCENE=${m:-proc:room}
fi
now() { date +%s.%N; }
median() { sort -g | awk '{ v[NR] = $1 } END { print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }
spread() { sort -g | awk 'NR == 1 { lo = $1 } { hi = $1 } END { printf "%.2f..%.2f", lo, hi }'; }

"$RS" rays --scene "$SCENE" --kind diffuse --res "$RES" --out "$W/d.rays" 2>/dev/null
"$RS" render --scene "$SCENE" --res "$RES" --spp "$SPP" --quiet --out "$W/ref.png"
# trace's records depend on --threads where triangles tie (streams are a multiple of the
# threads, raysift.h): the reference for each thread count
"$RS" trace --scene "$SCENE" --rays "$W/d.rays" --out "$W/ref1.hits" --threads 1 --quiet
"$RS" trace --scene "$SCENE" --rays "$W/d.rays" --out "$W/ref2.hits" --threads 2 --quiet
NRAYS=$(od -An -t u8 -j 8 -N 8 "$W/d.rays" | tr -d ' ')
echo "job,ranks,threads,oversubscribed,wall_s_median,wall_s_range,work_s_median,mrays_per_s,same_bytes" > "$CSV"
IFS_SAVE=$IFS; IFS=,; set -- $CONFIGS; IFS=$IFS_SAVE
for cfg in "$@"; do
  # shellcheck disable=SC2086
  set -- $cfg; kind=$1; np=$2; th=$3
  over=$([ $((np * th)) -gt "$CORES" ] && echo yes || echo no)
  for job in render trace; do
    : > "$W/wall"; : > "$W/work"; same=yes
    i=0
    while [ $i -lt "$RUNS" ]; do
      i=$((i + 1))
      if [ "$job" = render ]; then args="render --scene $SCENE --res $RES --spp $SPP --threads $th --out $W/o.png"
      else args="trace --scene $SCENE --rays $W/d.rays --out $W/o.hits --threads $th"; fi
      t0=$(now)
      # shellcheck disable=SC2086
      if [ "$kind" = raysift ]; then "$RS" $args 2> "$W/err"; else mpirun $ROOT --oversubscribe --bind-to none -np "$np" "$RM" $args 2> "$W/err"; fi
      t1=$(now)
      echo "$t0 $t1" | awk '{ print $2 - $1 }' >> "$W/wall"
      # the tool's own time: the render (tiles, shading, gathering) or the trace's median run
      if [ "$job" = render ]; then sed -n 's/.* rays in \([0-9.]*\) s, .*/\1/p' "$W/err" | tail -1 >> "$W/work"
      else sed -n 's/.* hits, \([0-9.]*\) s, .*/\1/p' "$W/err" | tail -1 >> "$W/work"; fi
      if [ "$job" = render ]; then cmp -s "$W/o.png" "$W/ref.png" || same=no; else cmp -s "$W/o.hits" "$W/ref$th.hits" || same=no; fi
    done
    work=$(median < "$W/work")
    if [ "$job" = render ]; then rays=$(sed -n 's/.*: \([0-9]*\) primary + \([0-9]*\) bounce.*/\1 \2/p' "$W/err" | tail -1 | awk '{ print $1 + $2 }')
    else rays=$NRAYS; fi
    echo "$([ "$kind" = raysift ] && echo "raysift $job" || echo "raysift-mpi $job"),$np,$th,$over,$(median < "$W/wall"),$(spread < "$W/wall"),$work,$(echo "$rays $work" | awk '{ printf "%.2f", ($2 > 0) ? $1 / $2 * 1e-6 : 0 }'),$same" >> "$CSV"
  done
done

# the model's inputs, measured here: seconds per 64x64 tile per thread at 64 spp (from a
# one-thread render at SPP spp), and the scene's load and build
"$RS" render --scene "$SCENE" --res "$RES" --spp "$SPP" --threads 1 --out "$W/one.png" 2> "$W/one.err"
ONE=$(sed -n 's/.* rays in \([0-9.]*\) s, .*/\1/p' "$W/one.err" | tail -1)
TILES=$(( ((RES + 63) / 64) * ((RES + 63) / 64) ))
t0=$(now); "$RS" info "$SCENE" > /dev/null 2>&1; t1=$(now)
BUILD_S=$(echo "$t0 $t1" | awk '{ print $2 - $1 }')

{
echo "Same process, this machine ($CORES cores): \`mpirun -np N raysift-mpi render|trace\` on $SCENE, render ${RES}x${RES} at $SPP spp (64x64 tiles), trace of its ${NRAYS} diffuse bounce rays (closest hit), each median of $RUNS runs (range). Wall: the whole command (MPI start-up, every rank's scene load and build, the work, the output); work: the tool's own time (render: tiles, shading and gathering at rank 0; trace: the slowest rank's trace). Oversubscribed rows run more threads than cores: they show the overhead of the protocol, not a speed-up. Same bytes: the output compared with raysift's with the same options (cmp)."
echo
echo "| job | ranks x threads | oversubscribed | wall s (range) | work s | Mrays/s (work) | same bytes |"
echo "|---|---|---|---|---|---|---|"
awk -F, 'NR > 1 { printf "| %s | %s x %s | %s | %.2f (%s) | %.3f | %s | %s |\n", $1, $2, $3, $4, $5, $6, $7, $8, $9 }' "$CSV"
echo
echo "Model (docs/distributed.md) for a 3840x2160 frame at 64 spp (60 x 34 = 2,040 tiles of 64x64) on nodes like this one ($CORES threads each), from two measurements here: one thread renders a $SPP-spp tile of $SCENE in $(echo "$ONE $TILES" | awk '{ printf "%.4f", $1 / $2 }') s on average (\`raysift render --threads 1\`: $ONE s for $TILES tiles), so t = $(echo "$ONE $TILES $SPP" | awk '{ printf "%.3f", $1 / $2 * 64 / $3 }') s at 64 spp; loading and building the scene (\`raysift info\`) takes b = $(printf %.2f "$BUILD_S") s on every rank at once. Network: L = 50 us per message, 1.25 GB/s into rank 0 (10 GbE); a tile's pixels are 24 + 36 x 4,096 = 147,480 bytes."
echo
echo "| nodes | threads | compute s | gather s (rank 0's link) | frame s | efficiency (frame) | efficiency (without b) |"
echo "|---|---|---|---|---|---|---|"
for P in 1 8 64 512; do
  echo "$P $CORES $ONE $TILES $SPP $BUILD_S" | awk '{ P = $1; c = $2; t = $3 / $4 * 64 / $5; b = $6; K = 2040; B = 147480; BW = 1.25e9; L = 50e-6
    Wk = P * c; comp = K * t / Wk + (K / Wk) * 2 * L + (P > 1 ? t : 0); gath = (P > 1 ? K * B / BW : 0)
    frame = b + (comp > gath ? comp : gath); one = b + K * t / c
    printf "| %d | %d | %.2f | %.2f | %.2f | %.0f%% | %.0f%% |\n", P, Wk, comp, gath, frame, 100 * one / (P * frame), 100 * (K * t / c) / (P * (frame - b)) }'
done
echo
echo "compute = K t / (P c) + the asks' round trips (2 L per tile) + one tile of tail (dynamic dealing ends within a tile); gather = K x 147,480 bytes into rank 0, overlapped with compute; frame = b + max(compute, gather); efficiency = one node's frame / (P x frame)."
} > "$MD"
