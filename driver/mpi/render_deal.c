/* Tiles dealt to the ranks on demand (see render_deal.h). */
#include "render_deal.h"
#include "job.h"

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

enum { TAG_ASK = 1, TAG_TILE = 2, TAG_PIXELS = 3, TAG_DONE = 4 };
enum { HEAD_BYTES = 24, PIXEL_BYTES = 36 };

/* rank 0: the next selected tile, or -1 */
static long take(mpi_deal *d) { return render_tile_take(d->c, &d->next_tile); }

static size_t pack(mpi_deal *d, long t, const render_result *o, uint64_t primary, uint64_t bounce)
{
    size_t n = render_tile_pixels(d->c, t, d->pix);
    int64_t tt = t;
    unsigned char *p = d->buf;
    memcpy(p, &tt, 8);
    memcpy(p + 8, &primary, 8);
    memcpy(p + 16, &bounce, 8);
    p += HEAD_BYTES;
    for (size_t i = 0; i < n; i++, p += PIXEL_BYTES) {
        uint32_t q = d->pix[i];
        memcpy(p, o->rgb + 3 * (size_t)q, 12);
        memcpy(p + 12, o->depth + q, 4);
        memcpy(p + 16, o->prim + q, 4);
        memcpy(p + 20, o->hitsig + q, 8);
        memcpy(p + 28, o->primsig + q, 8);
    }
    return HEAD_BYTES + n * PIXEL_BYTES;
}

/* dealer: one rank's pixels into rank 0's image; 0, or -1 if the message is malformed */
static int unpack(mpi_deal *d, const unsigned char *p, size_t bytes, uint32_t *pix)
{
    int64_t t;
    uint64_t primary, bounce;
    if (bytes < HEAD_BYTES) return -1;
    memcpy(&t, p, 8);
    memcpy(&primary, p + 8, 8);
    memcpy(&bounce, p + 16, 8);
    if (t < 0 || t >= d->total) return -1;
    size_t n = render_tile_pixels(d->c, (long)t, pix);
    if (bytes != HEAD_BYTES + n * PIXEL_BYTES) return -1;
    p += HEAD_BYTES;
    render_result *o = d->out;
    for (size_t i = 0; i < n; i++, p += PIXEL_BYTES) {
        uint32_t q = pix[i];
        memcpy(o->rgb + 3 * (size_t)q, p, 12);
        memcpy(o->depth + q, p + 12, 4);
        memcpy(o->prim + q, p + 16, 4);
        memcpy(o->hitsig + q, p + 20, 8);
        memcpy(o->primsig + q, p + 28, 8);
    }
    __atomic_add_fetch(&o->primary_rays, primary, __ATOMIC_RELAXED);
    __atomic_add_fetch(&o->bounce_rays, bounce, __ATOMIC_RELAXED);
    __atomic_add_fetch(&o->tiles_done, 1, __ATOMIC_RELAXED);
    return 0;
}

/* rank 0's dealer thread: answers asks, takes pixels, until every other rank is done */
static void *dealer(void *arg)
{
    mpi_deal *d = arg;
    unsigned char *buf = malloc(d->bufsize);
    uint32_t *pix = malloc((size_t)d->c->tile * (size_t)d->c->tile * sizeof *pix);
    int finished = 0;
    if (!buf || !pix) d->dealer_failed = 1; /* still answers, so no rank waits forever */
    while (finished < d->size - 1) {
        int flag = 0;
        MPI_Status st;
        MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, d->comm, &flag, &st);
        if (!flag) {
            struct timespec ts = { 0, 50000 }; /* 50 us */
            nanosleep(&ts, NULL);
            continue;
        }
        int src = st.MPI_SOURCE;
        if (st.MPI_TAG == TAG_ASK) {
            int x;
            MPI_Recv(&x, 1, MPI_INT, src, TAG_ASK, d->comm, MPI_STATUS_IGNORE);
            int64_t t = take(d);
            MPI_Send(&t, 1, MPI_INT64_T, src, TAG_TILE, d->comm);
        } else if (st.MPI_TAG == TAG_PIXELS) {
            int bytes = 0;
            MPI_Get_count(&st, MPI_BYTE, &bytes);
            if (buf && bytes >= 0 && (size_t)bytes <= d->bufsize) {
                MPI_Recv(buf, bytes, MPI_BYTE, src, TAG_PIXELS, d->comm, MPI_STATUS_IGNORE);
                if (!pix || unpack(d, buf, (size_t)bytes, pix) != 0) d->dealer_failed = 1;
            } else { /* cannot hold it: receive and drop it, the render fails */
                unsigned char *tmp = bytes > 0 ? malloc((size_t)bytes) : NULL;
                MPI_Recv(tmp, bytes, MPI_BYTE, src, TAG_PIXELS, d->comm, MPI_STATUS_IGNORE);
                free(tmp);
                d->dealer_failed = 1;
            }
        } else if (st.MPI_TAG == TAG_DONE) {
            int ok;
            MPI_Recv(&ok, 1, MPI_INT, src, TAG_DONE, d->comm, MPI_STATUS_IGNORE);
            finished++;
        } else { /* not ours: drop it */
            MPI_Recv(NULL, 0, MPI_BYTE, src, st.MPI_TAG, d->comm, MPI_STATUS_IGNORE);
            d->dealer_failed = 1;
        }
    }
    free(buf);
    free(pix);
    return NULL;
}

static int op_start(void *ctx, render_result *out, char *err, size_t errlen)
{
    mpi_deal *d = ctx;
    d->out = out;
    if (d->rank == 0 && d->size > 1) {
        if (pthread_create(&d->dealer, NULL, dealer, d) != 0) {
            snprintf(err, errlen, "cannot start the tile dealer thread");
            return -1;
        }
        d->dealer_running = 1;
    }
    return 0;
}

static long op_next(void *ctx)
{
    mpi_deal *d = ctx;
    long t = -1;
    pthread_mutex_lock(&d->lock);
    if (!d->faulted && job_fault("tile")) d->faulted = 1; /* ":kill" ends here */
    if (d->faulted) d->exhausted = 1;
    if (!d->exhausted) {
        if (d->rank == 0) {
            pthread_mutex_unlock(&d->lock);
            t = take(d);
            return t;
        }
        int x = 0;
        int64_t tt;
        MPI_Send(&x, 1, MPI_INT, 0, TAG_ASK, d->comm);
        MPI_Recv(&tt, 1, MPI_INT64_T, 0, TAG_TILE, d->comm, MPI_STATUS_IGNORE);
        t = (long)tt;
        if (t < 0) d->exhausted = 1;
    }
    pthread_mutex_unlock(&d->lock);
    return t;
}

static void op_done(void *ctx, long t, const render_result *out, uint64_t primary, uint64_t bounce)
{
    mpi_deal *d = ctx;
    if (d->rank == 0) return; /* the pixels are in place */
    pthread_mutex_lock(&d->lock);
    size_t bytes = pack(d, t, out, primary, bounce);
    MPI_Send(d->buf, (int)bytes, MPI_BYTE, 0, TAG_PIXELS, d->comm);
    pthread_mutex_unlock(&d->lock);
}

static int op_finish(void *ctx, int ok, char *err, size_t errlen)
{
    mpi_deal *d = ctx;
    if (d->rank != 0) {
        MPI_Send(&ok, 1, MPI_INT, 0, TAG_DONE, d->comm);
        return 0;
    }
    if (d->dealer_running) pthread_join(d->dealer, NULL);
    d->dealer_running = 0;
    if (d->dealer_failed) {
        snprintf(err, errlen, "the tile dealer could not take a rank's pixels (out of memory or a malformed message)");
        return -1;
    }
    return 0;
}

int mpi_deal_init(mpi_deal *d, const render_cfg *c, render_deal *ops)
{
    memset(d, 0, sizeof *d);
    d->c = c;
    d->rank = job_self.rank;
    d->size = job_self.size;
    d->total = render_tile_count(c);
    size_t tpix = (size_t)c->tile * (size_t)c->tile;
    d->bufsize = HEAD_BYTES + tpix * PIXEL_BYTES;
    d->buf = malloc(d->bufsize);
    d->pix = malloc(tpix * sizeof *d->pix);
    if (!d->buf || !d->pix) { free(d->buf); free(d->pix); return -1; }
    pthread_mutex_init(&d->lock, NULL);
    MPI_Comm_dup(MPI_COMM_WORLD, &d->comm);
    *ops = (render_deal){ d, op_start, op_next, op_done, op_finish };
    return 0;
}

void mpi_deal_free(mpi_deal *d)
{
    if (d->comm != MPI_COMM_NULL && d->comm) MPI_Comm_free(&d->comm);
    pthread_mutex_destroy(&d->lock);
    free(d->buf);
    free(d->pix);
}
