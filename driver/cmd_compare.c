/* raysift compare: how two RSHITS01 files of the same rays differ. */
#include "cli.h"
#include "rayfile.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static void usage(void)
{
    printf("usage: raysift compare A.hits B.hits\n"
           "\n"
           "Compares two hits files record by record and prints: records, hit/miss\n"
           "disagreements, different prims among common hits (and how many of those are ties at\n"
           "the same t), bit-identical records, and the\n"
           "largest relative t difference among common hits with the same prim.\n"
           "Exit status 0 if the files have the same count (whatever the differences), 2 otherwise.\n");
}

int cmd_compare(int argc, char **argv)
{
    if (argc == 2 && (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h"))) { usage(); return 0; }
    if (argc != 3) cli_fail("compare", "expects two hits files (see 'raysift compare --help')");
    rs_hit *a, *b;
    size_t na, nb;
    char err[1024];
    if (hitfile_read(argv[1], &a, &na, err, sizeof err) != 0) cli_fail("compare", "%s", err);
    if (hitfile_read(argv[2], &b, &nb, err, sizeof err) != 0) cli_fail("compare", "%s", err);
    if (na != nb) cli_fail("compare", "%s has %zu records, %s has %zu", argv[1], na, argv[2], nb);
    size_t hitmiss = 0, prim = 0, same = 0, common = 0, ties = 0;
    double maxrel = 0;
    for (size_t i = 0; i < na; i++) {
        int ha = a[i].prim != RS_INVALID, hb = b[i].prim != RS_INVALID;
        same += memcmp(&a[i], &b[i], sizeof(rs_hit)) == 0;
        if (ha != hb) { hitmiss++; continue; }
        if (!ha) continue;
        common++;
        if (a[i].prim != b[i].prim) { prim++; ties += a[i].t == b[i].t; continue; }
        double r = fabs((double)a[i].t - b[i].t) / fmax(fabs((double)a[i].t), 1e-30);
        if (r > maxrel) maxrel = r;
    }
    printf("records: %zu\nidentical: %zu\nhit/miss differ: %zu\ncommon hits: %zu\nprim differs: %zu (%zu of them at the same t: ties)\nmax relative t difference (same prim): %.3g\n",
           na, same, hitmiss, common, prim, ties, maxrel);
    return 0;
}
