/* The project's one clock: monotonic wall time in seconds, for build times (scene.c) and,
 * through "../kernels/clock.h", for every timing of the driver and the bench. A file that
 * includes it under -std=c11 defines _POSIX_C_SOURCE (199309L or later) first. */
#ifndef RS_CLOCK_H
#define RS_CLOCK_H

#include <time.h>

static inline double rs_clock_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

#endif /* RS_CLOCK_H */
