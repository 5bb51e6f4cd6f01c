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
