/* Warm-up plus median of N runs (see timing.h). */
#include "../kernels/clock.h"
#include "timing.h"

#include <stdlib.h>
#include <time.h>

static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

timing timing_of(double *s, int n)
{
    timing t = { 0, 0, 0, n };
    if (n < 1) return t;
    qsort(s, (size_t)n, sizeof *s, cmp);
    t.min = s[0];
    t.max = s[n - 1];
    t.median = n % 2 ? s[n / 2] : 0.5 * (s[n / 2 - 1] + s[n / 2]);
    return t;
}

timing time_runs(void (*fn)(void *), void *ctx, int runs)
{
    if (runs < 1) runs = 1;
    double *s = malloc((size_t)runs * sizeof *s);
    if (!s) return (timing){ 0, 0, 0, 0 };
    fn(ctx);
    for (int i = 0; i < runs; i++) {
        double t0 = rs_clock_seconds();
        fn(ctx);
        s[i] = rs_clock_seconds() - t0;
    }
    timing t = timing_of(s, runs);
    free(s);
    return t;
}

int time_interleaved(void (*const *fn)(void *), void *const *ctx, int k, int runs, timing *out)
{
    return time_interleaved_rounds(fn, ctx, k, runs, out, NULL);
}

int time_interleaved_rounds(void (*const *fn)(void *), void *const *ctx, int k, int runs, timing *out,
                            double *rounds)
{
    if (runs < 1) runs = 1;
    if (k < 1) return 0;
    double *s = malloc((size_t)k * (size_t)runs * sizeof *s);
    if (!s) {
        for (int i = 0; i < k; i++) out[i] = (timing){ 0, 0, 0, 0 };
        return -1;
    }
    for (int i = 0; i < k; i++) fn[i](ctx[i]);
    for (int r = 0; r < runs; r++)
        for (int q = 0; q < k; q++) {
            int i = r % 2 ? k - 1 - q : q;
            double t0 = rs_clock_seconds();
            fn[i](ctx[i]);
            s[(size_t)i * (size_t)runs + (size_t)r] = rs_clock_seconds() - t0;
        }
    if (rounds)
        for (size_t q = 0; q < (size_t)k * (size_t)runs; q++) rounds[q] = s[q];
    for (int i = 0; i < k; i++) out[i] = timing_of(s + (size_t)i * (size_t)runs, runs);
    free(s);
    return 0;
}
