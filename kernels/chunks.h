/* How a call's rays are cut for a team of threads when a chunk is not a stream: the
 * packet kernels' chunks (kernels/api.c) and, by the same rule, the Embree yardstick's
 * (driver/embree_plain.c), so that both libraries are scheduled alike. Header only: the
 * driver includes it as "../kernels/chunks.h". */
#ifndef RS_CHUNKS_H
#define RS_CHUNKS_H

#include <stddef.h>

/* The smallest chunk, and the multiple every chunk is of: a multiple of every packet's
   rays (64 at most, the frustum packet at W = 16), so that packets never straddle chunks
   and the records do not depend on the thread count. */
#define RS_CHUNK_QUANTUM 1024

/* Chunks each thread takes on average: enough that a thread running slower than the
   others (this VM's two cores did, by up to a third within one call: docs/performance.md,
   session 23, item 5) hands the rest of its share over to them, chunk by chunk (the team
   takes chunks in order as it frees up). */
#define RS_CHUNKS_PER_THREAD 16

/* Rays per chunk when n rays go to `threads` threads: n / (RS_CHUNKS_PER_THREAD x threads)
   rounded up to a multiple of RS_CHUNK_QUANTUM, at least RS_CHUNK_QUANTUM. Chunks of
   1,024 rays whatever the call cost raysift's frustum packets 3-25 % at 2 threads on 1M
   camera rays and Embree's coherent 16-wide calls up to 12 %: what costs is the two
   threads' pieces alternating in memory every 1,024 rays (round-robin static chunks of
   1,024 cost the same, so it is not the dispatch; fetching each chunk's first packets
   ahead did not recover it; docs/performance.md, session 23). */
static inline size_t rs_packet_chunk(size_t n, unsigned threads)
{
    const size_t per = (size_t)RS_CHUNKS_PER_THREAD * (threads > 1 ? threads : 1);
    const size_t c = (n / per + RS_CHUNK_QUANTUM - 1) / RS_CHUNK_QUANTUM * RS_CHUNK_QUANTUM;
    return c > RS_CHUNK_QUANTUM ? c : RS_CHUNK_QUANTUM;
}

#endif /* RS_CHUNKS_H */
