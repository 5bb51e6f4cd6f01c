#!/bin/sh
# make bench: runs the benchmark programs and writes bench/results/REPORT.md with its CSV
# data and PNG plots (gnuplot) beside it, then prints a short summary.
# usage: bench/run.sh BUILD_DIR quick|full
set -eu
BUILD=${1:-build}
MODE=${2:-full}
OUT=bench/results
B="$BUILD/bench"
mkdir -p "$OUT"
rm -f "$OUT"/*.csv "$OUT"/*.txt "$OUT"/*.png "$OUT"/REPORT.md

if [ "$MODE" = quick ]; then
  EFF_RES=128; EFF_SPP=4; EFF_STRIDE=1; TP_RES=128; RUNS=3; ERR_RAYS=5000; ERR_K=48; ERR_RES=128
  SCENES="cornellbox-glossy proc:forest:30000"; FOREST=proc:forest:30000
  SCALE_N="10000 40000"; SCALE_RAYS=50000; LEN_SCENE=cornellbox-glossy; PIC_RES=128; PIC_SPP=4
  PY_RES=64; PY_SCENES="cornellbox-glossy"
  MPI_SCENE=cornellbox-glossy; MPI_RES=128; MPI_SPP=4; SH_RES=128; MPI_RUNS=1; MPI_CONFIGS="raysift 1 2,mpi 2 1,mpi 3 1"
else
  EFF_RES=1024; EFF_SPP=16; EFF_STRIDE=2; TP_RES=1024; RUNS=5; ERR_RAYS=200000; ERR_K=128; ERR_RES=512
  SCENES="cornellbox-glossy conference sibenik dragon proc:forest:174000"; FOREST=proc:forest:174000
  # forests up to 16M triangles: at about 400 bytes per triangle at the peak (the mesh,
  # both libraries' scenes and Embree's build) the largest fits 24 GiB with room to spare
  SCALE_N="10000 100000 1000000 4000000 16000000"; SCALE_RAYS=1000000; LEN_SCENE=conference; PIC_RES=512; PIC_SPP=16
  PY_RES=1024; PY_SCENES="cornellbox-glossy conference sibenik dragon"
  MPI_SCENE=conference; MPI_RES=512; MPI_SPP=16; SH_RES=512; MPI_RUNS=$RUNS
  MPI_CONFIGS="raysift 1 2,mpi 1 2,mpi 2 1,mpi 2 2,mpi 3 1"
fi
T0=$(date +%s)
stamp() { echo "raysift bench: $1 ($(( $(date +%s) - T0 )) s)"; }

assets=$("$BUILD/raysift" scenes | sed -n 's/^assets: //p')
case "$assets" in
  *missing*) ABSENT=1; echo "raysift bench: real scenes absent ($assets): running on the built-in procedural stand-ins" ;;
  *) ABSENT=0 ;;
esac

stamp "1/8 SIMD efficiency (paper's Table 1): ${EFF_RES}x${EFF_RES}, $EFF_SPP spp"
# shellcheck disable=SC2086
"$B/rsbench-efficiency" "$OUT/efficiency.csv" "$EFF_RES" "$EFF_SPP" "$EFF_STRIDE" $SCENES > "$OUT/efficiency.txt"
# the shading stage alone: the scalar twin against the SPMD (omp simd) stages
# shellcheck disable=SC2086
"$B/rsbench-shading" "$OUT/shading.csv" "$SH_RES" "$EFF_SPP" "$RUNS" $SCENES > "$OUT/shading.txt"
# one node's filter by vector extensions and by omp simd alone
"$B/rsbench-filter" "$OUT/filter.csv" "$SH_RES" "$RUNS" "$MPI_SCENE" > "$OUT/filter.txt"
stamp "2/8 throughput against Embree: ${TP_RES}x${TP_RES} camera rays and their bounces, median of $RUNS"
# shellcheck disable=SC2086
"$B/rsbench-throughput" "$OUT/throughput.csv" "$TP_RES" "$RUNS" $SCENES > "$OUT/throughput.txt"
stamp "3/8 speed against error"
"$B/rsbench-error" "$OUT/error.csv" "$OUT/error_holes.csv" "$ERR_K" "$ERR_RAYS" "$ERR_RES" "$RUNS" conference > "$OUT/error.txt"
stamp "4/8 memory and build"
# shellcheck disable=SC2086
"$B/rsbench-memory" "$OUT/memory.csv" "$RUNS" $SCENES > "$OUT/memory.txt"
stamp "5/8 scaling: forests up to $(echo $SCALE_N | awk '{print $NF}') triangles, $SCALE_RAYS random rays"
# shellcheck disable=SC2086
"$B/rsbench-scaling" "$OUT/scaling_triangles.csv" "$OUT/scaling_stream.csv" "$OUT/scaling_length.csv" "$SCALE_RAYS" "$TP_RES" "$RUNS" "$LEN_SCENE" $SCALE_N > "$OUT/scaling.txt"
stamp "6/8 pictures"
for s in $SCENES; do
  name=$(echo "$s" | tr ':' '_')
  "$BUILD/raysift" render --scene "$s" --res "$PIC_RES" --spp "$PIC_SPP" --out "$OUT/render_$name.png" --quiet 2>/dev/null ||
  { m=$(sed -n 's/^fallback //p' "scenes/$s.scene" 2>/dev/null); [ -n "$m" ] && "$BUILD/raysift" render --scene "$m" --res "$PIC_RES" --spp "$PIC_SPP" --out "$OUT/render_$name.png" --quiet; } || true
done
"$BUILD/raysift" render --scene "$LEN_SCENE" --res "$PIC_RES" --spp 1 --out "$OUT/render_tmp.png" --heatmap-out "$OUT/heatmap_$LEN_SCENE.png" --quiet 2>/dev/null || true
rm -f "$OUT/render_tmp.png"

stamp "7/8 Python: the raysift package against embreex and trimesh, ${PY_RES}x${PY_RES} bounce rays"
# the package installed the README's way into the venv make test uses (tools/pyenv.sh)
sh tools/pyenv.sh "$BUILD/venv"
"$BUILD/venv/bin/python" -m pip install -q --disable-pip-version-check ./python
# shellcheck disable=SC2086
"$BUILD/venv/bin/python" bench/python.py "$OUT/python.csv" "$OUT/python.md" "$BUILD/raysift" "$PY_RES" "$RUNS" $PY_SCENES

stamp "8/8 distributed: raysift-mpi, ranks x threads on this machine, ${MPI_RES}x${MPI_RES} at $MPI_SPP spp"
sh bench/distributed.sh "$BUILD" "$OUT" "$MPI_SCENE" "$MPI_RES" "$MPI_SPP" "$MPI_RUNS" "$MPI_CONFIGS"

# diffuse closest hit: per scene the best raysift backend and the best Embree call at 2
# threads (rbest, ebest), and every backend's Mrays/s at each thread count (v)
THREADS_AWK='NR > 1 && $2 == "diffuse" && $3 == "closest" { gsub(/"/, "", $1); s = $1;
    if (!(s in seen)) { seen[s] = 1; order[++n] = s }
    v[$4, s, $5] = $7; rounds[$4, s, $5] = $15; if (!(($4, s) in bk)) { bk[$4, s] = 1; names[s] = names[s] " " $4 } }
  function paired(b, s,   a1, a2, k, m, i, j, x, g) { k = split(rounds[b, s, 1], a1, ";"); split(rounds[b, s, 2], a2, ";"); m = 0;
    for (i = 1; i <= k; i++) if (a1[i] > 0) { x = a2[i] / a1[i]; for (j = ++m; j > 1 && g[j - 1] > x; j--) g[j] = g[j - 1]; g[j] = x }
    if (m == 0) return "-";
    return sprintf("%.2f (%.2f..%.2f)", m % 2 ? g[(m + 1) / 2] : (g[m / 2] + g[m / 2 + 1]) / 2, g[1], g[m]) }
  function pick(s, prefix,   k, m, b, best) { m = split(names[s], k, " "); best = 0; b = "";
    for (i2 = 1; i2 <= m; i2++) if (index(k[i2], prefix) == 1 && ((k[i2], s, 1) in v) && v[k[i2], s, 2] > best) { best = v[k[i2], s, 2]; b = k[i2] }
    return b }
  function picks(   i, s) { for (i = 1; i <= n; i++) { s = order[i]; rb[s] = pick(s, "raysift"); eb[s] = pick(s, "embree");
    rbest[s] = v[rb[s], s, 2]; ebest[s] = v[eb[s], s, 2] } }'

# ---- plots (gnuplot, pngcairo) ----
PLOT_NOTE=""
if command -v gnuplot >/dev/null 2>&1; then
  # holes per million over every hard case (column 7), zero drawn at the floor 0.1; Mrays/s (column 14)
  awk -F, 'NR > 1 { gsub(/"/, "", $1); h = $7 > 0.1 ? $7 : 0.1; print h, $14, "\"" $1 "\"" }' "$OUT/error.csv" > "$OUT/error.dat"
  gnuplot <<EOF
set terminal pngcairo size 900,560 font "sans,11"
set datafile separator whitespace
set output "$OUT/speed_vs_error.png"
set title "Speed against error: holes on exact vertex, edge, grazing and grid rays; speed on diffuse rays"
set xlabel "holes per million must-hit rays (log; 0 drawn at 0.1)"
set ylabel "Mrays/s, diffuse rays, 2 threads (log)"
set logscale xy
set grid
set key off
set xrange [0.05:*]
set arrow from 0.1, graph 0 to 0.1, graph 1 nohead dt 2 lc rgb "#888888"
plot "$OUT/error.dat" using 1:2 with points pt 7 ps 1.6, "" using 1:2:3 with labels offset 0,1 font "sans,9"
unset arrow
unset logscale
set datafile separator ","
set output "$OUT/scaling_triangles.png"
set title "Time per random ray against scene size (procedural forest), 2 threads"
set xlabel "triangles"; set ylabel "ns per ray"; set logscale x; set key top left; unset xrange
plot "$OUT/scaling_triangles.csv" every ::1 using 1:2 with linespoints lw 2 title "raysift wide (default width, the scene's stream size)", \
     "" every ::1 using 1:3 with linespoints lw 2 title "Embree best call"
set output "$OUT/scaling_stream.png"
set title "Triangles x stream size: time per random ray, raysift wide, 2 threads"
plot for [ss in "16384 65536 262144 1048576"] "$OUT/scaling_stream.csv" every ::1 using 1:(\$2 == ss+0 ? \$3 : 1/0) with linespoints lw 2 title sprintf("stream %s", ss), \
     "$OUT/scaling_triangles.csv" every ::1 using 1:2 with linespoints lw 3 dt 2 title "the scene's stream size"
set output "$OUT/scaling_length.png"
set title "Time per diffuse ray against stream length (raysift wide, default width, 1 thread)"
set xlabel "rays per stream"; set ylabel "ns per ray"; set logscale x 4
plot "$OUT/scaling_length.csv" every ::1 using 1:2 with linespoints lw 2 title "raysift wide (default width)"
EOF
  # threads: diffuse closest, raysift's and Embree's best at 2 threads, each at 1 and 2 threads
  awk -F, "$THREADS_AWK"'END { picks(); for (i = 1; i <= n; i++) { s = order[i]; printf "%d \"%s\" %s %s %s %s\n", i - 1, s, v[rb[s], s, 1], rbest[s], v[eb[s], s, 1], ebest[s] } }' \
      "$OUT/throughput.csv" > "$OUT/threads.dat"
  gnuplot <<EOF
set terminal pngcairo size 900,520 font "sans,11"
set output "$OUT/scaling_threads.png"
set title "Diffuse rays, closest hit: 1 and 2 threads"
set ylabel "Mrays/s"; set style data histograms; set style histogram clustered gap 1; set style fill solid 0.8
set xtics rotate by -20; set grid y; set key top right
plot "$OUT/threads.dat" using 3:xtic(2) title "raysift best, 1 thread", "" using 4 title "raysift best, 2 threads", \
     "" using 5 title "Embree best, 1 thread", "" using 6 title "Embree best, 2 threads"
EOF
else
  PLOT_NOTE="(gnuplot not found: no plots)"
fi

# ---- the report ----
cpu=$(sed -n 's/^model name[[:space:]]*: //p' /proc/cpuinfo | head -n 1)
isa=$(grep -o -w -E 'avx512f|avx512vl|avx2|avx|sse4_2' /proc/cpuinfo | sort -u | tr '\n' ' ')
R="$OUT/REPORT.md"
{
echo "# raysift benchmark report"
echo
echo "Written by \`make bench$( [ "$MODE" = quick ] && echo ' QUICK=1')\` on $(date -u '+%Y-%m-%d %H:%M UTC') in $(( $(date +%s) - T0 )) s. Every number below comes from this run; nothing is pasted by hand. $PLOT_NOTE"
echo
echo "- machine: $cpu, $(nproc) cores; ISA: $isa"
echo "- compiler: $(${CC:-gcc} --version | head -n 1); kernels: \`-O3 -march=${ARCH:-native} -ffp-contract=off\`"
echo "- $("$BUILD/raysift" version)"
if [ "$ABSENT" = 1 ]; then echo "- **real scenes absent**: every scene below is a procedural stand-in (named in each row)"; fi
echo "- scenes: cornellbox-glossy stands in for the paper's erw6, conference is the McGuire revision of Grynberg & Ward's room (331,179 triangles, with its invisible miniature), the outdoor forest is procedural (the paper's fairy forest could not be obtained), plus sibenik and dragon (see ../shared/scenes/README.md)."
echo
echo "## 1. SIMD efficiency of the diffuse bounce rays (the paper's Table 1)"
echo
echo "Traversal / intersection efficiency in percent, bounce rays only (primary rays excluded), ${EFF_RES}x${EFF_RES}, $EFF_SPP spp, one diffuse bounce per primary hit; $( [ "$EFF_STRIDE" -gt 1 ] && echo "every ${EFF_STRIDE}nd 64x64 region of the image rendered (the same pixels for every configuration); ")definitions in docs/performance.md. Any cell can be reproduced with \`raysift render --scene S --res $EFF_RES --spp $EFF_SPP --kernel wide|stream|packet --width W --tile T --region-stride $EFF_STRIDE --stats\` (the \"[bounce rays]\" block). Paper: Wald et al. 2007, Table 1 (erw6 / conference / fairy forest). Our packets use independent random numbers per pixel; the paper's bounce packets were far more coherent, which its packet figures reflect. The wide kernel tests every child of a W-ary node at once (4, 8 or 16 boxes per visit; the binary kernels two), so its rows count more box lanes per ray: the work per ray of every row is in section 4."
echo
awk -F, 'NR > 1 { gsub(/"/, "", $1); k = $3 " W=" $5; if (!(k in seen)) { seen[k] = 1; order[++n] = k }
    if (!($1 in sseen)) { sseen[$1] = 1; sorder[++m] = $1 }
    v[k, $1] = sprintf("%.0f/%.0f", $8, $9) }
  END {
    paper["packet 2x2 W=4"] = "92/85, 89/72, 71/53"; paper["stream 32x32 W=4"] = "99/99, 98/92, 95/84"; paper["stream 64x64 W=4"] = "99/99, 99/95, 97/90"
    paper["packet 4x4 W=16"] = "86/70, 69/42, 40/21"; paper["stream 32x32 W=16"] = "99/96, 91/70, 79/49"; paper["stream 64x64 W=16"] = "99/98, 95/80, 88/63"; paper["wide 64x64 W=16"] = "(stream 64x64) 99/98, 95/80, 88/63"
    printf "| configuration |"; for (j = 1; j <= m; j++) printf " %s |", sorder[j]; printf " paper (erw6, conf, fairy) |\n"
    printf "|---|"; for (j = 1; j <= m; j++) printf "---|"; printf "---|\n"
    for (i = 1; i <= n; i++) { k = order[i]; printf "| %s |", k; for (j = 1; j <= m; j++) printf " %s |", v[k, sorder[j]];
      printf " %s |\n", (k in paper) ? paper[k] : "" } }' "$OUT/efficiency.csv"
echo
echo "Shading stage alone (bench/shading.c, issue 20): stage 1 (one diffuse bounce per hit) and stage 2 (radiance) of ${SH_RES}x${SH_RES} pixels at $EFF_SPP spp in 64x64-pixel tiles, traced beforehand, one thread, Msamples/s median of $RUNS (min..max): the scalar twin (\`driver/shade_ref.c\`, one hit at a time: the stage before issue 20) against the SPMD stages (\`driver/shade.c\`: \`#pragma omp simd\` loops over SoA blocks, checked vectorised by \`make test-simd\`). Same bits: the two stages' radiance compared. Shading efficiency: the twin counts one W-wide operation per W hits of one material (the paper's notion: lanes a material group could fill), the SPMD stages the lanes their vector loops carry (hits over whole 16-lane blocks)."
echo
echo "| scene | samples | stage | Msamples/s | min..max | shading efficiency % | same bits |"
echo "|---|---|---|---|---|---|---|"
awk -F, 'NR > 1 { gsub(/"/, "", $1); printf "| %s | %s | %s | %s | %s..%s | %s | %s |\n", $1, $2, $4, $5, $6, $7, $8, $9 }' "$OUT/shading.csv"
echo
echo "One node's stream filter by hand and by the compiler (bench/filter.c, kernels/trace/filter_omp.c): the slab test of a substream against one box and the compaction of its survivors, written with GCC vector extensions (as the kernels filter: gathers, vcompress) and once more as plain C under \`#pragma omp simd simdlen(W)\` alone (a test loop writing flags, then the compaction as an OpenMP scan). $(sed -n 2p "$OUT/filter.csv" | cut -d, -f2) diffuse bounce rays of $(sed -n 2p "$OUT/filter.csv" | cut -d, -f1 | tr -d '"'), each against the 8 octants of the scene's box and each octant's survivors against its 8 octants; one thread, million ray tests per second, median of $RUNS (min..max); same output: both forms kept the same rays in the same order. Generated code and what it means: docs/performance.md."
echo
echo "| W | form | Mtests/s | min..max | same output |"
echo "|---|---|---|---|---|"
awk -F, 'NR > 1 { printf "| %s | %s | %s | %s..%s | %s |\n", $3, $4, $5, $6, $7, $9 }' "$OUT/filter.csv"
echo
echo "## 2. Throughput against Embree"
echo
echo "Mrays/s, same rays, same process, ${TP_RES}x${TP_RES} camera rays (1 spp, laid out in 4x4 pixel blocks so that consecutive rays form 2x2, 4x2 and 4x4 packets) and one diffuse bounce per hit; median of $RUNS timed runs after a warm-up, min..max beside, every row of a scene's ray set and query (both libraries, both thread counts) timed in the same rounds, each round running every row once, in turn (forward, then backward: this machine's speed drifts over seconds, and rows timed one after another would compare different moments); every result checked against the double-precision reference after timing (\"ok\": no wrong triangle on a clear hit, no lost hit, no false hit). Raysift's stream and wide kernels split a call's rays into equal streams of at most the scene's stream size (rs_scene_info.stream_size: a stream's workspace at most an eighth of the triangles' and binary tree's bytes, half of them for a scene larger than the last-level cache, 16,384 to 1,048,576 rays; \`raysift info SCENE\` prints it), as many as a multiple of the threads; wide8-single is the wide kernel's single-ray phase alone (every ray one at a time from the root; the default never switches). widepacket: packets over the wide tree. Embree: rtcIntersect1, rtcIntersect4/8/16 (incoherent), 4c/8c/16c (coherent flag), rtcIntersect1M; any hit uses the plain rtcOccluded counterparts (no filter). Every Embree row is timed through the yardstick (\`driver/embree_plain.c\`, \`raysift trace --kernel embree-plain\`): the timed loop only fills Embree's ray structs from the SoA arrays, calls, and copies the answer out, with flush-to-zero and denormals-are-zero set once per thread; the rays were checked once beforehand to be fit for Embree. The team: both libraries run in an OpenMP team of the row's thread count taking chunks dynamically: Embree's calls and raysift's packet kernels chunks of 1,024 rays, raysift's stream and wide kernels whole streams (equal, of at most the scene's stream size, as many as a multiple of the threads); one thread runs on the calling thread. \"pack\" beside an Embree row is the self-check: the same timed loop with the Embree call left out, as a share of the row's time. The validated path (raysift's ray rule, direction scaling: \`--kernel embree\`) serves the tests only."
echo
if ! grep -q "W=16" "$OUT/throughput.txt" 2>/dev/null && ! grep -q ',raysift-[a-z]*16,' "$OUT/throughput.csv"; then
  echo "This build has no 512-bit vectors (\`raysift trace --help\` names the default width): the 16-lane kernels would run as GCC's emulation of 16-lane vectors, so they are not timed here (section 1 still counts their SIMD efficiency)."
  echo
fi
echo "### Best raysift kernel against Embree's best call (2 threads)"
echo
echo "Ratio: the medians' ratio; spread: slowest raysift run over fastest Embree run .. fastest over slowest (the same $RUNS runs, unpaired: the widest the runs allow); per round: the two rows' ratio in each of the $RUNS rounds (both rows ran in every round, seconds apart: the paired comparison), lowest..highest."
echo
echo "| scene | rays | query | raysift best | Mrays/s | Embree best | Mrays/s | ratio | spread | per round |"
echo "|---|---|---|---|---|---|---|---|---|---|"
# the best row of each library per scene, ray set and query at 2 threads; $15: its Mrays/s
# round by round (';' between), paired with the rival's by round index
BEST_AWK='NR > 1 && $5 == 2 { gsub(/"/, "", $1); k = $1 "|" $2 "|" $3;
    if (!(k in seen)) { seen[k] = 1; order[++n] = k }
    if ($4 ~ /^raysift/) { if ($7 > rs[k]) { rs[k] = $7; rn[k] = $4; rlo[k] = $8; rhi[k] = $9; rr[k] = $15 } }
    else if ($7 > em[k]) { em[k] = $7; en[k] = $4; elo[k] = $8; ehi[k] = $9; er[k] = $15 } }
  function paired(k, want,    a, b, na, nb, q, x, lo, hi) {
    na = split(rr[k], a, ";"); nb = split(er[k], b, ";"); lo = hi = -1;
    for (q = 1; q <= na && q <= nb; q++) if (b[q] > 0) { x = a[q] / b[q]; if (lo < 0 || x < lo) lo = x; if (x > hi) hi = x }
    return want == "lo" ? lo : hi }'
awk -F, "$BEST_AWK"'
  END { for (i = 1; i <= n; i++) { k = order[i]; split(k, p, "|"); lo = paired(k, "lo");
    printf "| %s | %s | %s | %s | %.2f | %s | %.2f | **%.2f** | %.2f..%.2f | %s |\n", p[1], p[2], p[3], rn[k], rs[k], en[k], em[k],
      (em[k] > 0 ? rs[k] / em[k] : 0), (ehi[k] > 0 ? rlo[k] / ehi[k] : 0), (elo[k] > 0 ? rhi[k] / elo[k] : 0),
      (lo >= 0 ? sprintf("%.2f..%.2f", lo, paired(k, "hi")) : "") } }' "$OUT/throughput.csv"
echo
echo "### Targets (issues 7 and 16): raysift's best at >= 1.0x Embree's best called plainly (aim 1.3x), 2 threads"
echo
echo "The floor is also checked round by round (issue 16: at least 1.0x in every run): the lowest of the paired per-round ratios above."
echo
echo "| scene | rays | query | ratio | >= 1.0 | >= 1.3 | >= 1.0 in every round |"
echo "|---|---|---|---|---|---|---|"
awk -F, "$BEST_AWK"'
  END { for (i = 1; i <= n; i++) { k = order[i]; split(k, p, "|"); r = em[k] > 0 ? rs[k] / em[k] : 0; lo = paired(k, "lo");
    printf "| %s | %s | %s | %.2f | %s | %s | %s |\n", p[1], p[2], p[3], r,
      (r >= 1.0 ? "met" : sprintf("missed by %.0f%%", 100 * (1 - r))), (r >= 1.3 ? "met" : sprintf("%.0f%% short", 100 * (1.3 - r) / 1.3)),
      (lo < 0 ? "" : lo >= 1.0 ? sprintf("met (lowest %.2f)", lo) : sprintf("missed (lowest %.2f)", lo)) } }' "$OUT/throughput.csv"
echo
echo "### Every configuration"
echo
echo "| scene | rays | query | backend | threads | Mrays/s | min..max | check | pack |"
echo "|---|---|---|---|---|---|---|---|---|"
awk -F, 'NR > 1 { gsub(/"/, "", $1); verdict = ($10 == 0 && $11 == 0 && $12 == 0) ? "ok" : "MISMATCH";
    pack = $14 >= 0 ? sprintf("%.1f %%", 100 * $14) : "";
    printf "| %s | %s | %s | %s | %s | %.2f | %.2f..%.2f | %s | %s |\n", $1, $2, $3, $4, $5, $7, $8, $9, verdict, pack }' "$OUT/throughput.csv"
echo
echo "## 3. Speed against error"
echo
echo "Holes: rays that must hit a closed mesh and miss it, per million, by kind (bench/error.c): **vertex near**, exactly through a shared vertex of a UV sphere ($ERR_K x $(( ERR_K - 1 )) x 2 triangles; poles where $ERR_K triangles meet) or of a bipyramid (apexes where $ERR_K triangles meet), float origin 4 triangle sizes away with origin + direction = the vertex exactly; **vertex far**, at vertices from 1000 sizes (the direction rounded); **edge**, at edge points from 1000 sizes; **grazing**, exactly through vertices and edge points of the bipyramid at 0.5..3 degrees from the plane; **grid**, exactly through vertices and edges of a 32^3 integer-grid cube, oblique and axis-aligned. Each with the mesh at the origin and at 1e4, 1e5, 1e6 and 1e7 from it (grid up to 1e6), $ERR_RAYS rays per kind and distance. Wrong prim and t error: on the diffuse bounce rays of the named scene against the double-precision reference, clear interior hits only. Self-hits: bounce rays that hit their own source triangle again, with the renderer's offset and with the origin put back on the surface (no offset). Throughput: the offset bounce rays (${ERR_RES}x${ERR_RES} camera rays' bounces), 2 threads; raysift's wide kernel at the default width with 16,384-ray streams, Embree's plain rtcIntersect16 (its own default and robust scenes)."
echo
echo "| variant | vertex near holes/M | vertex far | edge | grazing | grid | all | wrong prim /M | self-hits/M offset | no offset | t error p50 | p99 | max | Mrays/s |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
awk -F, 'NR > 1 { printf "| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %.2f |\n", $1, $2, $3, $4, $5, $6, $7, $8, $9, $10, $11, $12, $13, $14 }' "$OUT/error.csv"
echo
echo "Holes per million by distance from the origin (vertex near; every kind and distance in error_holes.csv):"
echo
awk -F, 'NR > 1 && $2 == "vertex near" { if (!($1 in seen)) { seen[$1] = 1; order[++n] = $1 } if (!($3 in so)) { so[$3] = 1; offs[++m] = $3 } v[$1, $3] = $6 }
  END { printf "| variant |"; for (j = 1; j <= m; j++) printf " %s |", offs[j]; printf "\n|---|"; for (j = 1; j <= m; j++) printf "---|"; printf "\n";
    for (i = 1; i <= n; i++) { printf "| %s |", order[i]; for (j = 1; j <= m; j++) printf " %s |", v[order[i], offs[j]]; printf "\n" } }' "$OUT/error_holes.csv"
echo
[ -f "$OUT/speed_vs_error.png" ] && echo "![speed against error](speed_vs_error.png)" && echo
echo "## 4. Work and cost"
echo
echo "Work per diffuse bounce ray (box tests, triangle tests, node visits: active lanes only, docs/performance.md) beside the efficiency, so that efficiency is not bought with extra work; \"single ray\" is the scalar kernel on the same rays."
echo
echo "| scene | configuration | box tests/ray | triangle tests/ray | node visits/ray | traversal % | intersection % |"
echo "|---|---|---|---|---|---|---|"
awk -F, 'NR > 1 { gsub(/"/, "", $1); printf "| %s | %s W=%s | %.1f | %.2f | %.1f | %.1f | %.1f |\n", $1, $3, $5, $10, $11, $12, $8, $9 }' "$OUT/efficiency.csv"
echo
echo "Memory and build (bench/memory.c), 2 threads, median of $RUNS builds (min..max): raysift's time until the scene is traceable by the default kernel (rs_scene_create, then the wide tree its first call would build: rs_scene_prepare) and what the scene holds then (rs_scene_info.held_bytes: the triangles once, their indices, the wide tree; the binary tree is dropped until a binary kernel asks for it, when it is rebuilt: +23 bytes per triangle), with the process's resident-set growth around it as a rough check (it is lower where the allocator reuses memory the scene load freed, and higher for small scenes, by page and allocator granularity); Embree's HIGH-quality build and the bytes its memory monitor reports (its own copies of the vertices and indices included). SAH cost: raysift's binary tree, root area normalised (Embree's API does not expose its tree's). Workspace: the stream and wide kernels' per ray in flight and per thread, allocated by each call and freed before it returns (the scene's stream size of rays per thread: section 5)."
echo
echo "| scene | triangles | raysift ready s | min..max | Embree build s | min..max | raysift bytes/tri | RSS check | Embree bytes/tri | raysift SAH | workspace bytes/ray |"
echo "|---|---|---|---|---|---|---|---|---|---|---|"
awk -F, 'NR > 1 { gsub(/"/, "", $1); printf "| %s | %s | %.3f | %.3f..%.3f | %.3f | %.3f..%.3f | %.1f | %.1f | %.1f | %.1f | %s |\n", $1, $2, $4, $5, $6, $11, $12, $13, $8, $9, $14, $10, $15 }' "$OUT/memory.csv"
echo
echo "Targets (issue 16): raysift's bytes at most Embree's, its time to ready at most Embree's build:"
echo
echo "| scene | bytes: raysift / Embree | memory | ready time: raysift / Embree | build |"
echo "|---|---|---|---|---|"
awk -F, 'NR > 1 { gsub(/"/, "", $1); m = $14 > 0 ? $8 / $14 : 0; b = $11 > 0 ? $4 / $11 : 0;
    printf "| %s | %.2f | %s | %.2f | %s |\n", $1, m, (m <= 1 ? "met" : "missed"), b, (b <= 1 ? "met" : "missed") }' "$OUT/memory.csv"
echo
echo "## 5. Scaling"
echo
echo "Procedural forests, $SCALE_RAYS random rays (\`raysift rays --kind random\`: origins uniform in the scene box, directions uniform), 2 threads, median of $RUNS (every row of a forest timed in the same rounds): raysift's wide kernel at the default width with the scene's stream size (rs_scene_info.stream_size: a stream's workspace at most an eighth of the triangles' and binary tree's bytes, half of them for a scene larger than the last-level cache, 16,384 to 1,048,576 rays) against Embree's best incoherent call; ready: raysift's create + wide tree (what a first call pays), against Embree's HIGH build; bytes: held by raysift's scene once ready, Embree's memory monitor."
echo
echo "| forest triangles | raysift ns/ray | stream size | Embree best ns/ray | Embree call | ratio (Embree time / raysift time) | raysift ready s | Embree build s | raysift MB | Embree MB |"
echo "|---|---|---|---|---|---|---|---|---|---|"
awk -F, 'NR > 1 { printf "| %s | %.1f | %s | %.1f | %s | %.2f | %.2f | %.2f | %.0f | %.0f |\n", $1, $2, $6, $3, $4, ($2 > 0 ? $3 / $2 : 0), $7, $8, $9 / 1e6, $10 / 1e6 }' "$OUT/scaling_triangles.csv"
echo
echo "Triangles x stream size (raysift wide, ns per random ray, 2 threads; a stream is also at most the call's rays over the threads, so the largest sizes coincide when the rays are few):"
echo
awk -F, 'NR > 1 { if (!($1 in st)) { st[$1] = 1; tr[++n] = $1 } if (!($2 in ss)) { ss[$2] = 1; sz[++m] = $2 } v[$1, $2] = $3 }
  END { printf "| forest triangles |"; for (j = 1; j <= m; j++) printf " stream %s |", sz[j]; printf "\n|---|"; for (j = 1; j <= m; j++) printf "---|"; printf "\n";
    for (i = 1; i <= n; i++) { printf "| %s |", tr[i]; for (j = 1; j <= m; j++) printf " %.1f |", v[tr[i], sz[j]]; printf "\n" } }' "$OUT/scaling_stream.csv"
echo
echo "Threads, diffuse closest hit (from section 2): the best raysift backend and the best Embree call at 2 threads among those timed at both thread counts, each at 1 and 2 threads. Gain: the 2-thread median over the 1-thread median; per round: the median of the two rows' ratio within each round (they run in the same rounds, seconds apart), lowest..highest beside it. Target (issue 16): raysift's 2-thread gain at least Embree's (judged on the gain). Model: a call's rays go to the threads as whole streams (stream and wide kernels) or 1,024-ray chunks (packet kernels), taken dynamically; no counter, lock or shared write on the hot path (the statistics variant adds each thread's counters once, atomically, at the end), so more threads stay busy while there are at least as many streams as threads; 16 or 64 threads need calls of at least that many streams (the stream size then shrinks to fit: equal streams, a multiple of the threads)."
echo
echo "| scene | raysift best | 1 thread | 2 threads | gain | per round | Embree best | 1 thread | 2 threads | gain | per round | target |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|"
awk -F, "$THREADS_AWK"'END { picks(); for (i = 1; i <= n; i++) { s = order[i]; r1 = v[rb[s], s, 1]; e1 = v[eb[s], s, 1];
    gr = r1 > 0 ? rbest[s] / r1 : 0; ge = e1 > 0 ? ebest[s] / e1 : 0;
    printf "| %s | %s | %.2f | %.2f | %.2f | %s | %s | %.2f | %.2f | %.2f | %s | %s |\n", s, rb[s], r1, rbest[s], gr, paired(rb[s], s), eb[s], e1, ebest[s], ge, paired(eb[s], s), (gr >= ge ? "met" : "missed") } }' "$OUT/throughput.csv"
echo
echo "| stream length | raysift wide ns/ray (1 thread, $LEN_SCENE diffuse rays) |"
echo "|---|---|"
awk -F, 'NR > 1 { printf "| %s | %.1f |\n", $1, $2 }' "$OUT/scaling_length.csv"
echo
for p in scaling_triangles scaling_stream scaling_length scaling_threads; do [ -f "$OUT/$p.png" ] && echo "![$p]($p.png)"; done
echo
echo "## 6. Pictures"
echo
echo "\`raysift render --res $PIC_RES --spp $PIC_SPP\` of each scene, and the traversal-cost heatmap (box tests of each pixel's single-ray traversal, blue few, red many):"
echo
for f in "$OUT"/render_*.png "$OUT"/heatmap_*.png; do [ -f "$f" ] && echo "![$(basename "$f" .png)]($(basename "$f"))"; done
echo
echo "## 7. Python: the raysift package against embreex and trimesh"
echo
echo "\`bench/python.py\` (issue 18's targets, on the conference's bounce rays: \`intersect\` at least 3x embreex's closest, \`occluded\` 2x embreex's occluded, \`intersect_all\` 30x trimesh's multiple hits, the trimesh adapter's \`intersects_first\` 5x trimesh's embreex one, each exact where those are not). The speed-up column: raysift's fastest call for that query over the row's."
echo
cat "$OUT/python.md"
echo
echo "## 8. Distributed: raysift-mpi"
echo
cat "$OUT/distributed.md"
echo
} > "$R"

stamp "wrote $R"
echo
sed -n '/^### Best raysift/,/^### Every/p' "$R" | sed '$d'
