/* raysift-mpi render: raysift render's options, the tiles dealt to the ranks on demand
 * (render_deal.h), the image gathered at rank 0, which writes it and the extra outputs.
 * Each pixel depends only on its own samples (render.h), so the image is the same bytes
 * as raysift render's for any number of ranks and threads. */
#include "mpi_cmd.h"
#include "cli.h"
#include "cmd_render.h"
#include "job.h"
#include "render_deal.h"

#include <stdio.h>
#include <string.h>

int mpi_render(int argc, char **argv)
{
    job_self.cmd = "render";
    render_args a;
    int help = render_args_parse(argc, argv, &a);
    job_agree(1, NULL);
    if (help) return 0;
    job_check_binding(a.c.threads, a.quiet);
    const int root = job_self.rank == 0;
    if (!root) { /* rank 0 speaks for the job */
        a.quiet = 1;
        a.c.progress = 0;
    }
    char err[1024] = "";
    scene_data sd;
    memset(&sd, 0, sizeof sd);
    if (!a.quiet) fprintf(stderr, "raysift render: loading %s and building the BVH on each of %d ranks\n", a.scene, job_self.size);
    rs_scene *s = NULL;
    if (job_fault("load")) snprintf(err, sizeof err, "%s: fault injected while loading (RAYSIFT_MPI_FAULT)", a.scene);
    else s = cli_try_load_scene("render", a.scene, &sd, a.c.threads, render_args_load_flags(&a), err, sizeof err);
    job_agree(s != NULL, err);
    render_args_camera(&a, &sd);
    embree_ref *e = NULL;
    int ok = 1;
    if (a.c.kernel == RK_EMBREE) {
        rs_mesh m = scene_data_mesh(&sd);
        char eerr[900];
        e = embree_ref_create(&m, 0, 0, a.c.threads, eerr, sizeof eerr);
        if (!e) { ok = 0; snprintf(err, sizeof err, "%s: %s", a.scene, eerr); }
    }
    mpi_deal d;
    render_deal ops;
    if (ok && mpi_deal_init(&d, &a.c, &ops) != 0) { ok = 0; snprintf(err, sizeof err, "out of memory for the tile messages"); }
    job_agree(ok, err);
    a.c.deal = &ops;
    if (!a.quiet)
        fprintf(stderr, "raysift render: %dx%d, %d spp, %dx%d tiles, %s W=%u, %d ranks x %u threads\n", a.c.w, a.c.h,
                a.c.spp, a.c.tile, a.c.tile, a.kernel_name, a.c.width, job_self.size, a.c.threads);
    render_result r;
    ok = render(s, e, &sd, &a.c, &r, err, sizeof err) == 0;
    if (ok && d.faulted) {
        ok = 0;
        snprintf(err, sizeof err, "fault injected at its first tile (RAYSIFT_MPI_FAULT)");
        render_result_free(&r);
    }
    job_agree(ok, err);
    /* the counters, summed over the ranks (the ray counts came with the pixels) */
    const int nstats = (int)(sizeof(rs_stats) / sizeof(uint64_t));
    rs_stats ps = r.primary, bs = r.bounce;
    MPI_Reduce(&ps, &r.primary, nstats, MPI_UINT64_T, MPI_SUM, 0, MPI_COMM_WORLD);
    MPI_Reduce(&bs, &r.bounce, nstats, MPI_UINT64_T, MPI_SUM, 0, MPI_COMM_WORLD);
    if (root) {
        if (job_fault("write")) cli_fail("render", "%s: fault injected while writing (RAYSIFT_MPI_FAULT)", a.out);
        render_write_outputs(&a, s, &r);
    }
    job_agree(1, NULL);
    render_result_free(&r);
    mpi_deal_free(&d);
    embree_ref_destroy(e);
    rs_scene_destroy(s);
    scene_data_free(&sd);
    return 0;
}
