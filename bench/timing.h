/* Timing discipline of the bench: warm-up, then the median (with min and max) of
 * repeated runs, wall clock. */
#ifndef RS_BENCH_TIMING_H
#define RS_BENCH_TIMING_H

#include <stddef.h>

typedef struct timing {
    double median, min, max; /* seconds */
    int runs;
} timing;

/* Summary of n measured durations s[0..n) (sorted in place). */
timing timing_of(double *s, int n);

/* Runs fn(ctx) once to warm up, then runs times and summarises. */
timing time_runs(void (*fn)(void *), void *ctx, int runs);

#endif /* RS_BENCH_TIMING_H */
