/* Efficiency and work per ray from rs_stats (see stats_print.h). */
#include "stats_print.h"

static double pct(uint64_t a, uint64_t b) { return b ? 100.0 * (double)a / (double)b : 0.0; }
static double per(uint64_t a, uint64_t n) { return n ? (double)a / (double)n : 0.0; }

void stats_print(FILE *f, const rs_stats *st)
{
    fprintf(f, "rays: %llu\n", (unsigned long long)st->rays);
    fprintf(f, "traversal efficiency: %.1f%% (%llu active of %llu issued lanes in %llu box operations)\n",
            pct(st->box_active, st->box_issued), (unsigned long long)st->box_active,
            (unsigned long long)st->box_issued, (unsigned long long)st->box_ops);
    fprintf(f, "intersection efficiency: %.1f%% (%llu active of %llu issued lanes in %llu triangle operations)\n",
            pct(st->tri_active, st->tri_issued), (unsigned long long)st->tri_active,
            (unsigned long long)st->tri_issued, (unsigned long long)st->tri_ops);
    fprintf(f, "box tests per ray: %.2f\n", per(st->box_active, st->rays));
    fprintf(f, "triangle tests per ray: %.2f\n", per(st->tri_active, st->rays));
    fprintf(f, "node visits per ray: %.2f\n", per(st->nodes_active, st->rays));
    if (st->shade_issued)
        fprintf(f, "shading efficiency: %.1f%% (%llu active of %llu issued lanes)\n",
                pct(st->shade_active, st->shade_issued), (unsigned long long)st->shade_active,
                (unsigned long long)st->shade_issued);
}
