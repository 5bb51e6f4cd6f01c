#!/bin/sh
# make bench: runs the benchmark programs and writes bench/results/REPORT.md (+ CSV).
# usage: bench/run.sh BUILD_DIR quick|full
set -eu
BUILD=${1:-build}
MODE=${2:-full}
OUT=bench/results
mkdir -p "$OUT"
if [ "$MODE" = quick ]; then RES=128; RUNS=3; SCENES="cornellbox-glossy proc:forest:50000"
else RES=1024; RUNS=5; SCENES="cornellbox-glossy conference sibenik dragon proc:forest:174000"; fi

assets=$("$BUILD/raysift" scenes | sed -n 's/^assets: //p')
echo "raysift bench ($MODE): ${RES}x${RES} camera rays and their diffuse bounces, median of $RUNS runs"
case "$assets" in *missing*) echo "raysift bench: real scenes absent ($assets): using the built-in procedural stand-ins";; esac

# shellcheck disable=SC2086
"$BUILD/bench/rsbench-throughput" "$OUT/throughput.csv" "$RES" "$RUNS" $SCENES | tee "$OUT/throughput.txt"

cpu=$(sed -n 's/^model name[[:space:]]*: //p' /proc/cpuinfo | head -n 1)
isa=$(grep -o -w -E 'avx512f|avx2|sse4_2' /proc/cpuinfo | sort -u | tr '\n' ' ')
{
  echo "# raysift benchmark report"
  echo
  echo "Written by \`make bench$( [ "$MODE" = quick ] && echo ' QUICK=1')\` on $(date -u '+%Y-%m-%d %H:%M UTC'). Every number below comes from this run."
  echo
  echo "- machine: $cpu, $(nproc) cores; ISA flags: $isa"
  echo "- compiler: $(gcc --version | head -n 1); kernel flags: -O3 -march=${ARCH:-native} -ffp-contract=off"
  echo "- $("$BUILD/raysift" version)"
  echo "- rays: ${RES}x${RES} pinhole camera rays (1 spp) and one cosine-weighted diffuse bounce per hit; medians of $RUNS timed runs after a warm-up; min..max beside"
  echo "- check: after timing, every clear hit / clear miss compared with the double-precision reference (tests/exact_ref.c); any-hit checks hit/miss only"
  echo
  echo "## Throughput (Mrays/s)"
  echo
  echo "| scene | rays | query | backend | threads | Mrays/s | min..max | check |"
  echo "|---|---|---|---|---|---|---|---|"
  tail -n +2 "$OUT/throughput.csv" | awk -F, '{
      gsub(/"/, "", $1);
      verdict = ($10 == 0 && $11 == 0 && $12 == 0) ? "ok" : "MISMATCH";
      printf "| %s | %s | %s | %s | %s | %.2f | %.2f..%.2f | %s |\n", $1, $2, $3, $4, $5, $7, $8, $9, verdict }'
  echo
  echo "## Best raysift kernel against Embree's best call (2 threads)"
  echo
  echo "| scene | rays | query | raysift best | Embree best | ratio |"
  echo "|---|---|---|---|---|---|"
  tail -n +2 "$OUT/throughput.csv" | awk -F, '$5 == 2 { gsub(/"/, "", $1); k = $1 "|" $2 "|" $3;
      if ($4 ~ /^raysift/) { if ($7 > rs[k]) rs[k] = $7 } else { if ($7 > em[k]) { em[k] = $7; en[k] = $4 } }
      if (!(k in order)) { order[k] = ++n; keys[n] = k } }
      END { for (i = 1; i <= n; i++) { k = keys[i]; split(k, p, "|");
        printf "| %s | %s | %s | %.2f | %.2f (%s) | %.2f |\n", p[1], p[2], p[3], rs[k], em[k], en[k], rs[k] / em[k] } }'
} > "$OUT/REPORT.md"
echo "raysift bench: wrote $OUT/REPORT.md"
grep -A 20 "^## Best raysift" "$OUT/REPORT.md" | tail -n +3
