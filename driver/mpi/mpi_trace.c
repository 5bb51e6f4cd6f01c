/* raysift-mpi trace: raysift trace's options; each rank reads its slice of the rays file,
 * traces it and writes its hits at their offsets into one temporary RSHITS01 file, which
 * rank 0 renames into place only when every rank succeeded.
 *
 * The slices are whole streams of the single-process run: rs_trace_closest splits its n
 * rays into streams of one size (raysift.h, rs_options.stream_size), and since ties
 * between triangles (and any hit's triangle) can depend on which rays share a stream,
 * each rank traces exactly those streams, one library call per stream, so the records
 * are the same bytes as raysift trace's. Packet kernels, the scalar kernel and Embree take
 * the rays in chunks of 1,024 from the first (packets never straddle them): their slices
 * are whole chunks. */
#include "mpi_cmd.h"
#include "cmd_trace.h"
#include "job.h"
#include "rayfile.h"
#include "stats_print.h"
#include "../../kernels/clock.h"

#include <mpi.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Rays per slice unit: a stream of the single-process call (stream and wide kernels),
   else 1,024 (a multiple of every packet width, and Embree's chunk). */
static size_t slice_unit(const trace_args *a, const rs_scene *s, size_t n)
{
    if (a->kern->lib != RS_KERNEL_STREAM && a->kern->lib != RS_KERNEL_WIDE) return 1024;
    rs_scene_info info;
    rs_scene_get_info(s, &info);
    const size_t max_stream = a->stream_size ? a->stream_size : info.stream_size;
    const size_t nthreads = a->threads > 1 ? a->threads : 1;
    size_t nstreams = n > 0 ? (n - 1) / max_stream + 1 : 1;
    nstreams = (nstreams + nthreads - 1) / nthreads * nthreads;
    size_t ss = (n + nstreams - 1) / nstreams;
    return ss ? ss : 1;
}

/* One run over this rank's rays [0, n) (global first ray `first`): the stream kernels one
   library call per stream over the threads, the others one call over the threads. */
static rs_status run_slice(const trace_args *a, const rs_scene *s, const embree_ref *e, const rs_rays *rays,
                           size_t n, size_t unit, rs_hit *hits, rs_stats *st)
{
    if (e || (a->kern->lib != RS_KERNEL_STREAM && a->kern->lib != RS_KERNEL_WIDE))
        return trace_args_run(a, s, e, rays, n, hits, st);
    const long nunits = (long)((n + unit - 1) / unit);
    rs_status status = RS_OK;
#pragma omp parallel num_threads(a->threads)
    {
        rs_stats local;
        memset(&local, 0, sizeof local);
        rs_options opt;
        trace_args_options(a, &opt, &local);
        opt.threads = 1;
        opt.stream_size = unit;
#pragma omp for schedule(dynamic, 1)
        for (long u = 0; u < nunits; u++) {
            size_t b = (size_t)u * unit, len = b + unit < n ? unit : n - b;
            rs_rays r = { rays->org_x + b, rays->org_y + b, rays->org_z + b, rays->dir_x + b,
                          rays->dir_y + b, rays->dir_z + b, rays->tnear + b, rays->tfar + b };
            rs_status rc = a->any ? rs_trace_any(s, &r, len, hits + b, &opt) : rs_trace_closest(s, &r, len, hits + b, &opt);
            if (rc != RS_OK) {
#pragma omp atomic write
                status = rc;
            }
        }
        if (a->stats) {
#pragma omp critical(mpi_trace_stats)
            {
                uint64_t *x = (uint64_t *)st, *y = (uint64_t *)&local;
                for (size_t k = 0; k < sizeof(rs_stats) / sizeof(uint64_t); k++) x[k] += y[k];
            }
        }
    }
    return status;
}

int mpi_trace(int argc, char **argv)
{
    job_self.cmd = "trace";
    trace_args a;
    int help = trace_args_parse(argc, argv, &a);
    job_agree(1, NULL);
    if (help) return 0;
    job_check_binding(a.threads, a.quiet);
    const int root = job_self.rank == 0, is_embree = a.kern->lib < 0;
    if (!root) a.quiet = 1;
    char err[1024] = "";

    /* the file's ray count, the same on every rank */
    size_t n = 0;
    int ok = rayfile_count(a.in, &n, err, sizeof err) == 0;
    job_agree(ok, err);
    uint64_t n64 = n, nmax = 0;
    MPI_Allreduce(&n64, &nmax, 1, MPI_UINT64_T, MPI_MAX, MPI_COMM_WORLD);
    snprintf(err, sizeof err, "%s: holds %zu rays here, %llu on another rank (not one shared file?)", a.in, n,
             (unsigned long long)nmax);
    job_agree(n64 == nmax, err);

    /* the scene (the stream kernels' slices follow its stream size), then the slice */
    scene_data sd;
    memset(&sd, 0, sizeof sd);
    rs_scene *s = NULL;
    embree_ref *e = NULL;
    ok = 1;
    if (job_fault("load")) {
        ok = 0;
        snprintf(err, sizeof err, "%s: fault injected while loading (RAYSIFT_MPI_FAULT)", a.scene);
    } else if (is_embree) {
        if (scene_load(a.scene, &sd, trace_args_load_flags(&a), err, sizeof err) != 0) ok = 0;
        else {
            rs_mesh m = scene_data_mesh(&sd);
            char eerr[900];
            e = embree_ref_create(&m, a.emode == 1, a.any && !a.kern->embree_plain, a.threads, eerr, sizeof eerr);
            if (!e) { ok = 0; snprintf(err, sizeof err, "%s: %s", a.scene, eerr); }
        }
    } else {
        s = cli_try_load_scene("trace", a.scene, &sd, a.threads, trace_args_load_flags(&a), err, sizeof err);
        ok = s != NULL;
    }
    job_agree(ok, err);
    const size_t unit = slice_unit(&a, s, n), nunits = (n + unit - 1) / unit;
    const size_t u0 = nunits * (size_t)job_self.rank / (size_t)job_self.size;
    const size_t u1 = nunits * (size_t)(job_self.rank + 1) / (size_t)job_self.size;
    const size_t first = u0 * unit < n ? u0 * unit : n, last = u1 * unit < n ? u1 * unit : n, count = last - first;
    ray_buffer rb;
    memset(&rb, 0, sizeof rb);
    ok = 1;
    if (job_fault("read")) { ok = 0; snprintf(err, sizeof err, "%s: fault injected while reading (RAYSIFT_MPI_FAULT)", a.in); }
    else ok = rayfile_read_range(a.in, first, count, &rb, err, sizeof err) == 0;
    rs_hit *hits = ok ? malloc((count ? count : 1) * sizeof *hits) : NULL;
    if (ok && !hits) { ok = 0; snprintf(err, sizeof err, "%s: out of memory for %zu hits", a.in, count); }
    job_agree(ok, err);
    rs_rays rays = ray_buffer_view(&rb);
    if (a.kern->embree_plain) { /* the first unfit ray of the whole file, as raysift trace names it */
        size_t bad = embree_plain_first_unfit(&rays, count);
        uint64_t mine = bad < count ? (uint64_t)(first + bad) : UINT64_MAX, lowest = 0;
        MPI_Allreduce(&mine, &lowest, 1, MPI_UINT64_T, MPI_MIN, MPI_COMM_WORLD);
        snprintf(err, sizeof err, "%s: ray %llu is unfit for --kernel embree-plain (NaN/Inf, a zero or huge direction, or tnear < 0); use --kernel embree",
                 a.in, (unsigned long long)lowest);
        job_agree(lowest == UINT64_MAX, err);
    }

    rs_stats st;
    memset(&st, 0, sizeof st);
    double *times = malloc(a.repeat * sizeof *times);
    job_agree(times != NULL, "out of memory");
    ok = 1;
    for (unsigned rep = 0; rep < a.repeat; rep++) { /* every rank makes every run's collectives */
        memset(&st, 0, sizeof st); /* counters: one run's worth */
        MPI_Barrier(MPI_COMM_WORLD);
        double t0 = rs_clock_seconds();
        rs_status rc = ok ? run_slice(&a, s, e, &rays, count, unit, hits, &st) : RS_OK;
        double dt = rs_clock_seconds() - t0;
        if (rc != RS_OK) { ok = 0; snprintf(err, sizeof err, "trace failed: %s", rs_status_string(rc)); }
        MPI_Allreduce(&dt, &times[rep], 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD); /* the slowest rank's */
    }
    job_agree(ok, err);
    for (unsigned i = 1; i < a.repeat; i++) /* insertion sort: median */
        for (unsigned j = i; j > 0 && times[j - 1] > times[j]; j--) {
            double x = times[j]; times[j] = times[j - 1]; times[j - 1] = x;
        }
    const double dt = times[a.repeat / 2];
    free(times);

    /* the hits: one temporary file, every rank's records at their offsets, then the rename */
    char tmp[4096] = "";
    ok = !root || hitfile_create(a.out, n, tmp, sizeof tmp, err, sizeof err) == 0;
    if (root && ok) job_temp(tmp);
    job_agree(ok, err);
    MPI_Bcast(tmp, (int)sizeof tmp, MPI_CHAR, 0, MPI_COMM_WORLD);
    job_temp(tmp); /* every rank: whichever survives a killed rank removes it */
    if (job_fault("write")) { ok = 0; snprintf(err, sizeof err, "%s: fault injected while writing (RAYSIFT_MPI_FAULT)", a.out); }
    else ok = hitfile_put(tmp, a.out, first, hits, count, err, sizeof err) == 0;
    job_agree(ok, err);
    ok = !root || hitfile_commit(tmp, a.out, 1, err, sizeof err) == 0;
    job_agree(ok, err);
    job_temp(NULL);

    uint64_t nh = 0, nh_all = 0;
    for (size_t i = 0; i < count; i++) nh += hits[i].prim != RS_INVALID;
    MPI_Reduce(&nh, &nh_all, 1, MPI_UINT64_T, MPI_SUM, 0, MPI_COMM_WORLD);
    rs_stats sum;
    memset(&sum, 0, sizeof sum);
    MPI_Reduce(&st, &sum, (int)(sizeof(rs_stats) / sizeof(uint64_t)), MPI_UINT64_T, MPI_SUM, 0, MPI_COMM_WORLD);
    if (root) {
        char extra[64];
        snprintf(extra, sizeof extra, " x %d ranks", job_self.size);
        trace_args_summary(&a, n, (size_t)nh_all, dt, extra);
        if (a.stats) stats_print(stdout, &sum);
    }
    free(hits);
    ray_buffer_free(&rb);
    rs_scene_destroy(s);
    embree_ref_destroy(e);
    scene_data_free(&sd);
    return 0;
}
