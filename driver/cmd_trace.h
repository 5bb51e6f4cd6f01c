/* raysift trace's options and its pieces, shared by raysift and raysift-mpi (driver/mpi/),
 * so that both take exactly the same options and write exactly the same hits. */
#ifndef RS_CMD_TRACE_H
#define RS_CMD_TRACE_H

#include "cli.h"
#include "embree_ref.h"

typedef struct trace_args {
    const char *scene, *in, *out;
    const cli_kernel *kern;
    int isect, bnd, any, quiet, emode, ecall, stats, lenient;
    unsigned threads, width, repeat;
    size_t stream_size, single_below;   /* 0: the scene's / the default */
} trace_args;

/* Parses raysift trace's options into *a (a failure names the option, exit status 2).
   Returns 1 if --help was asked (the usage is printed on stdout), else 0. */
int trace_args_parse(int argc, char **argv, trace_args *a);

/* The scene-load flags the options ask for (SCENE_QUIET, SCENE_LENIENT). */
unsigned trace_args_load_flags(const trace_args *a);

/* The library options of the run (a library kernel; threads as given, stats into st). */
void trace_args_options(const trace_args *a, rs_options *opt, rs_stats *st);

/* One trace of n rays into hits: Embree (e) or the library (s) as the options say.
   Returns RS_OK or the library's status. */
rs_status trace_args_run(const trace_args *a, const rs_scene *s, const embree_ref *e, const rs_rays *rays,
                         size_t n, rs_hit *hits, rs_stats *st);

/* The summary line on stderr (unless quiet): rays, hits, the time dt, the kernel;
   extra is appended inside the parentheses ("" in raysift). */
void trace_args_summary(const trace_args *a, size_t n, size_t nhits, double dt, const char *extra);

#endif /* RS_CMD_TRACE_H */
