/* Tiles dealt to the ranks on demand (raysift-mpi render): rank 0 holds the tile counter;
 * its render threads take tiles from it directly, and a dealer thread answers the other
 * ranks, whose threads ask for one tile at a time when they finish one (so slow nodes and
 * heavy tiles balance) and send each rendered tile's pixels back, which the dealer writes
 * into rank 0's image. Messages (one communicator of their own):
 *   ask     rank r -> 0   tag 1, one int
 *   tile    0 -> rank r   tag 2, one int64: the tile, or -1 when none is left
 *   pixels  rank r -> 0   tag 3, 24 + 36 * pixels bytes: int64 tile, uint64 primary and
 *                         bounce rays, then per pixel (render_tile_pixels order) rgb (3 float),
 *                         depth (float), prim (uint32), hit and prim signatures (2 uint64)
 *   done    rank r -> 0   tag 4, one int (1: rendered all it took; 0: failed)
 * MPI keeps each rank's messages in order, so its pixels arrive before its done. */
#ifndef RS_MPI_RENDER_DEAL_H
#define RS_MPI_RENDER_DEAL_H

#include <mpi.h>
#include <pthread.h>
#include "render.h"

typedef struct mpi_deal {
    const render_cfg *c;
    int rank, size;
    MPI_Comm comm;
    long next_tile, total;      /* rank 0: the counter (its threads and the dealer take from it) */
    render_result *out;
    pthread_t dealer;
    int dealer_running, dealer_failed;
    pthread_mutex_t lock;       /* other ranks: one thread at a time asks or sends */
    int exhausted;              /* other ranks: the dealer said none is left */
    int faulted;                /* the test switch failed this rank at its first tile */
    unsigned char *buf;         /* one tile's message (other ranks: under the lock) */
    uint32_t *pix;
    size_t bufsize;
    char err[256];
} mpi_deal;

/* Sets up d for render configuration c (the ranks of MPI_COMM_WORLD); ops is what
   c->deal is to point at. 0, or -1 when out of memory. */
int mpi_deal_init(mpi_deal *d, const render_cfg *c, render_deal *ops);
void mpi_deal_free(mpi_deal *d);

#endif /* RS_MPI_RENDER_DEAL_H */
