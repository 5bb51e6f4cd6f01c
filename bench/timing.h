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

/* The same for k rivals timed against each other: each fn[i](ctx[i]) runs once to warm
 * up, then `runs` rounds run every one of them once, in order in even rounds and in
 * reverse in odd ones, so that a change in the machine's speed during the measurement
 * (this VM's speed drifts by tens of percent over seconds) falls on all of them alike
 * rather than on whichever was timed at the time. out[i] summarises fn[i]'s runs.
 * Returns 0, or -1 (out[] zeroed) when out of memory. */
int time_interleaved(void (*const *fn)(void *), void *const *ctx, int k, int runs, timing *out);

/* time_interleaved, and each run's seconds kept in round order: rounds[i * runs + r] is
 * fn[i]'s time in round r (rounds: k * runs entries), so that two rivals can be compared
 * round by round, each pair of times taken within one round. */
int time_interleaved_rounds(void (*const *fn)(void *), void *const *ctx, int k, int runs, timing *out,
                            double *rounds);

#endif /* RS_BENCH_TIMING_H */
