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

timing time_runs(void (*fn)(void *), void *ctx, int runs)
{
    timing t = { 0, 0, 0, runs };
    if (runs < 1) runs = t.runs = 1;
    double *s = malloc((size_t)runs * sizeof *s);
    fn(ctx);
    for (int i = 0; i < runs; i++) {
        double t0 = rs_clock_seconds();
        fn(ctx);
        s[i] = rs_clock_seconds() - t0;
    }
    qsort(s, (size_t)runs, sizeof *s, cmp);
    t.min = s[0];
    t.max = s[runs - 1];
    t.median = runs % 2 ? s[runs / 2] : 0.5 * (s[runs / 2 - 1] + s[runs / 2]);
    free(s);
    return t;
}
