/* Printing rs_stats counters as efficiency and work per ray. */
#ifndef RS_STATS_PRINT_H
#define RS_STATS_PRINT_H

#include <stdio.h>
#include "raysift.h"

/* key: value lines: traversal and intersection efficiency (percent, with the lane
   counts), and box tests, triangle tests and node visits per ray. */
void stats_print(FILE *f, const rs_stats *st);

#endif /* RS_STATS_PRINT_H */
