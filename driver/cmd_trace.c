/* raysift trace: rays file in, hits file out, through any kernel. */
#include "cli.h"
#include "../kernels/clock.h"
#include "embree_ref.h"
#include "cmd_trace.h"
#include "rayfile.h"
#include "stats_print.h"

#include <libgen.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static const char *const isects[] = { "watertight", "mt", NULL };
static const char *const bounds[] = { "robust", "fast", NULL };
static const char *const emodes[] = { "default", "robust", NULL };

static void usage(void)
{
    rs_options d;
    rs_options_default(&d);
    printf("usage: raysift trace --scene S --rays IN --out OUT [options]\n"
           "\n"
           "Traces every ray of the RSRAYS01 file IN against scene S and writes one RSHITS01\n"
           "record per ray to OUT (written atomically: on failure no OUT is left).\n"
           "\n"
           "  --scene S          a .glb/.gltf/.obj file, a manifest name (raysift scenes), or proc:SPEC\n"
           "  --rays IN          input rays (RSRAYS01)\n"
           "  --out OUT          output hits (RSHITS01)\n"
           "  --kernel K         wide (default: stream filtering over a W-ary tree) | stream\n"
           "                     (stream filtering over the binary tree) | packet (SIMD packets of\n"
           "                     W consecutive rays) | wide-packet (packets over the W-ary tree) |\n"
           "                     scalar (the reference) | embree (Embree 3 behind raysift's ray\n"
           "                     rule: invalid rays are misses, directions scaled; for checking)\n"
           "                     | embree-plain (Embree 3 called plainly, the bench's yardstick:\n"
           "                     rays handed over as they are, refused if Embree would reject one;\n"
           "                     any-hit reports prim 0, t 0)\n"
           "  --width W          SIMD width of wide/stream/packet: 4 | 8 | 16 (default %u: 16 where\n"
           "                     the library was built for AVX-512, else 8)\n"
           "  --stream-size N    rays per stream, 1..16777216 (default: the scene's, %d up to about\n"
           "                     200,000 triangles, more for larger scenes: raysift info)\n"
           "  --single-below N   wide: substreams under N rays go one ray at a time, 1..16777216\n"
           "                     (1: never; default %d) | always (single rays from the root)\n"
           "  --stats            print SIMD efficiency and work per ray (stdout)\n"
           "  --isect T          watertight (default, Woop et al. 2013) | mt (Moller-Trumbore)\n"
           "  --bounds B         robust (default, Ize 2013) | fast (non-conservative slab test)\n"
           "  --any-hit          stop at any hit (prim is some hit triangle), not the closest\n"
           "  --threads N        OpenMP threads, 1..256 (default 2)\n"
           "  --embree-mode M    default (default) | robust: Embree's RTC_SCENE_FLAG_ROBUST\n"
           "  --embree-call C    1 (default) | 4 | 8 | 16 | 4c | 8c | 16c | 1M: the Embree call\n"
           "                     (c = coherent flag); any-hit records the triangle only with 1\n"
           "  --repeat N         trace N times (1..1000, default 1); the summary gives the median\n"
           "                     time (the first run includes building a wide tree, if any)\n"
           "  --quiet            no summary line on stderr\n"
           "  --lenient          load what can be read of a damaged scene file (skipped parts\n"
           "                     counted, one warning per kind); default: refuse it\n"
           "\n"
           "Exit status: 0 on success, 2 on bad arguments or unreadable/unwritable files.\n",
           d.width, RS_STREAM_SIZE_DEFAULT, RS_SINGLE_BELOW_DEFAULT);
}

static void check_writable(const char *path)
{
    char buf[4096];
    snprintf(buf, sizeof buf, "%s", path);
    const char *dir = dirname(buf);
    if (access(dir, W_OK) != 0) cli_fail("trace", "%s: cannot write: directory %s is not writable", path, dir);
}

int trace_args_parse(int argc, char **argv, trace_args *ta)
{
    const char *scene = NULL, *in = NULL, *out = NULL;
    const cli_kernel *kern = cli_kernel_parse("trace", "wide", 1);
    int isect = 0, bnd = 0, any = 0, quiet = 0, emode = 0, ecall = EMBREE_1, stats = 0, lenient = 0;
    rs_options defaults;
    rs_options_default(&defaults);
    unsigned threads = 2, width = defaults.width, repeat = 1;
    size_t stream_size = 0, single_below = 0; /* 0: the scene's stream size */
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) { if (cli_rank == 0) usage(); return 1; }
        else if (!strcmp(a, "--scene")) scene = cli_value("trace", argc, argv, &i);
        else if (!strcmp(a, "--rays")) in = cli_value("trace", argc, argv, &i);
        else if (!strcmp(a, "--out")) out = cli_value("trace", argc, argv, &i);
        else if (!strcmp(a, "--kernel")) kern = cli_kernel_parse("trace", cli_value("trace", argc, argv, &i), 1);
        else if (!strcmp(a, "--isect")) isect = cli_choice("trace", a, cli_value("trace", argc, argv, &i), isects);
        else if (!strcmp(a, "--bounds")) bnd = cli_choice("trace", a, cli_value("trace", argc, argv, &i), bounds);
        else if (!strcmp(a, "--embree-mode")) emode = cli_choice("trace", a, cli_value("trace", argc, argv, &i), emodes);
        else if (!strcmp(a, "--embree-call")) {
            const char *v = cli_value("trace", argc, argv, &i);
            ecall = embree_call_parse(v);
            if (ecall < 0) cli_fail("trace", "--embree-call expects one of 1|4|8|16|4c|8c|16c|1M, got '%s'", v);
        }
        else if (!strcmp(a, "--any-hit")) any = 1;
        else if (!strcmp(a, "--stats")) stats = 1;
        else if (!strcmp(a, "--width")) {
            const char *v = cli_value("trace", argc, argv, &i);
            width = (unsigned)cli_uint("trace", a, v, 4, 16);
            if (width != 4 && width != 8 && width != 16) cli_fail("trace", "--width expects 4, 8 or 16, got '%s'", v);
        }
        else if (!strcmp(a, "--stream-size")) stream_size = (size_t)cli_uint("trace", a, cli_value("trace", argc, argv, &i), 1, 16777216);
        else if (!strcmp(a, "--single-below")) {
            const char *v = cli_value("trace", argc, argv, &i);
            single_below = !strcmp(v, "always") ? SIZE_MAX : (size_t)cli_uint("trace", a, v, 1, 16777216);
        }
        else if (!strcmp(a, "--threads")) threads = (unsigned)cli_uint("trace", a, cli_value("trace", argc, argv, &i), 1, 256);
        else if (!strcmp(a, "--repeat")) repeat = (unsigned)cli_uint("trace", a, cli_value("trace", argc, argv, &i), 1, 1000);
        else if (!strcmp(a, "--quiet")) quiet = 1;
        else if (!strcmp(a, "--lenient")) lenient = 1;
        else cli_fail("trace", "unknown option '%s' (see 'raysift trace --help')", a);
    }
    if (!scene || !in || !out) cli_fail("trace", "--scene, --rays and --out are required (see 'raysift trace --help')");
    const int is_embree = kern->lib < 0;
    if (stats && is_embree) cli_fail("trace", "--stats is not available for --kernel %s", kern->name);
    check_writable(out);

    *ta = (trace_args){ scene, in, out, kern, isect, bnd, any, quiet, emode, ecall, stats, lenient,
                        threads, width, repeat, stream_size, single_below };
    return 0;
}

unsigned trace_args_load_flags(const trace_args *a)
{
    return (a->quiet ? SCENE_QUIET : 0u) | (a->lenient ? SCENE_LENIENT : 0u);
}

void trace_args_options(const trace_args *a, rs_options *opt, rs_stats *st)
{
    rs_options_default(opt);
    opt->kernel = (rs_kernel)a->kern->lib;
    opt->width = a->width;
    opt->single_below = a->single_below;
    opt->stream_size = a->stream_size;
    opt->stats = a->stats ? st : NULL;
    opt->isect = a->isect ? RS_ISECT_MOLLER_TRUMBORE : RS_ISECT_WATERTIGHT;
    opt->robust_bounds = a->bnd == 0;
    opt->threads = a->threads;
}

rs_status trace_args_run(const trace_args *a, const rs_scene *s, const embree_ref *e, const rs_rays *rays,
                         size_t n, rs_hit *hits, rs_stats *st)
{
    if (e && a->kern->embree_plain) {
        embree_plain_trace(e, rays, n, hits, a->any, (embree_call)a->ecall, a->threads, 0);
        return RS_OK;
    }
    if (e) {
        embree_ref_trace(e, rays, n, hits, a->any, (embree_call)a->ecall, a->threads);
        return RS_OK;
    }
    rs_options opt;
    trace_args_options(a, &opt, st);
    return a->any ? rs_trace_any(s, rays, n, hits, &opt) : rs_trace_closest(s, rays, n, hits, &opt);
}

void trace_args_summary(const trace_args *a, size_t n, size_t nhits, double dt, const char *extra)
{
    if (a->quiet) return;
    const int is_embree = a->kern->lib < 0;
    char wdesc[32] = "";
    if (!is_embree && a->kern->lib != RS_KERNEL_SCALAR) snprintf(wdesc, sizeof wdesc, " W=%u", a->width);
    else if (is_embree) snprintf(wdesc, sizeof wdesc, " %s", embree_call_name((embree_call)a->ecall));
    fprintf(stderr, "raysift trace: %zu rays, %zu hits, %.3f s, %.2f Mrays/s (%s%s%s, %u threads%s)\n",
            n, nhits, dt, dt > 0 ? n / dt * 1e-6 : 0.0, a->kern->name, wdesc, a->any ? " any-hit" : "", a->threads, extra);
}

int cmd_trace(int argc, char **argv)
{
    trace_args a;
    if (trace_args_parse(argc, argv, &a)) return 0;
    const int is_embree = a.kern->lib < 0;
    char err[1024];
    ray_buffer rb;
    if (rayfile_read(a.in, &rb, err, sizeof err) != 0) cli_fail("trace", "%s", err);
    scene_data sd;
    rs_scene *s = NULL;
    embree_ref *e = NULL;
    if (a.kern->embree_plain) {
        rs_rays v = ray_buffer_view(&rb);
        size_t bad = embree_plain_first_unfit(&v, rb.count);
        if (bad < rb.count)
            cli_fail("trace", "%s: ray %zu is unfit for --kernel embree-plain (NaN/Inf, a zero or huge direction, or tnear < 0); use --kernel embree", a.in, bad);
    }
    if (is_embree) {
        if (scene_load(a.scene, &sd, trace_args_load_flags(&a), err, sizeof err) != 0) cli_fail("trace", "%s", err);
        rs_mesh m = scene_data_mesh(&sd);
        e = embree_ref_create(&m, a.emode == 1, a.any && !a.kern->embree_plain, a.threads, err, sizeof err);
        if (!e) cli_fail("trace", "%s: %s", a.scene, err);
    } else {
        s = cli_load_scene("trace", a.scene, &sd, a.threads, trace_args_load_flags(&a));
    }
    rs_hit *hits = malloc((rb.count ? rb.count : 1) * sizeof *hits);
    if (!hits) cli_fail("trace", "%s: out of memory for %zu hits", a.in, rb.count);
    rs_rays rays = ray_buffer_view(&rb);
    rs_stats st;
    double *times = malloc(a.repeat * sizeof *times);
    if (!times) cli_fail("trace", "out of memory");
    for (unsigned rep = 0; rep < a.repeat; rep++) {
        memset(&st, 0, sizeof st); /* counters: one run's worth */
        double t0 = rs_clock_seconds();
        rs_status rc = trace_args_run(&a, s, e, &rays, rb.count, hits, &st);
        if (rc != RS_OK) cli_fail("trace", "trace failed: %s", rs_status_string(rc));
        times[rep] = rs_clock_seconds() - t0;
    }
    for (unsigned i = 1; i < a.repeat; i++) /* insertion sort: median */
        for (unsigned j = i; j > 0 && times[j - 1] > times[j]; j--) {
            double x = times[j]; times[j] = times[j - 1]; times[j - 1] = x;
        }
    double dt = times[a.repeat / 2];
    free(times);
    if (hitfile_write(a.out, hits, rb.count, err, sizeof err) != 0) cli_fail("trace", "%s", err);
    size_t nh = 0;
    for (size_t i = 0; i < rb.count; i++) nh += hits[i].prim != RS_INVALID;
    trace_args_summary(&a, rb.count, nh, dt, "");
    if (a.stats) stats_print(stdout, &st);
    free(hits);
    ray_buffer_free(&rb);
    rs_scene_destroy(s);
    embree_ref_destroy(e);
    scene_data_free(&sd);
    return 0;
}
