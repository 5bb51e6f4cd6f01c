/* Work sharing inside one trace call: a thread that has run out of chunks waits for a
 * gift, and a thread still walking a stream gives away part of it (docs/design.md,
 * "Threads"). A stream kernel's walk checks rs_share_wanted between node visits (one
 * relaxed load of a line nobody writes until a thread runs out of work: no counter or lock
 * on the hot path) and, when someone waits, hands over the rays of its pending visits at
 * or above an index as a gift (kernels/trace/wide.c: make_gift) with visits of its own,
 * so no ray is ever in two threads' hands; the rays' records stay in the giver's
 * workspace, and the giver writes the stream's hits back once its gifts are done
 * (rs_share_wait). Without it a 2-thread call of two equal streams waited 8-10 % of its
 * time for the slower core (docs/performance.md, sessions 23 and 24).
 *
 * Protocol (C11 atomics): idle counts the team's threads that wait and hold no gift;
 * a giver takes the right to give (giving 0 -> 1), posts one gift into the empty box and
 * takes one waiter off idle (before the post, so idle == threads means nobody works and
 * no gift is outstanding: then every waiter leaves). */
#ifndef RS_SHARE_H
#define RS_SHARE_H

#include <stdatomic.h>
#include <stddef.h>
#include <stdint.h>

#include "raysift.h"

typedef struct rs_gift rs_gift;
/* A piece of work given away; the kernel that made it puts this first in its own struct. */
struct rs_gift {
    void (*run)(rs_gift *g, rs_stats *st); /* does the work, writes its hits, frees g */
};

/* Threads whose buffers a share keeps (the others' are freed). */
#define RS_SHARE_SLOTS 64

typedef struct rs_share {
    /* one cache line, which every walk reads between visits and which is written only
       when a thread runs out of work or a gift is made */
    _Alignas(64) atomic_int idle; /* threads waiting for work */
    atomic_int giving;      /* 1 while a thread prepares a gift */
    _Atomic(rs_gift *) box; /* a gift posted and not yet taken */
    int threads;            /* the team's size */
    /* from the next line on (each thread writes its slot at the end of each stream) */
    _Alignas(64) _Atomic(int32_t *) spare[RS_SHARE_SLOTS]; /* buffers kept, slot i by thread i
                                                              (rs_share_take_pool) */
} rs_share;

/* An empty share for a team of threads. */
void rs_share_init(rs_share *sh, int threads);

/* 1 when some thread waits for work (a hint: rs_share_begin decides). */
static inline int rs_share_wanted(rs_share *sh)
{
    return sh && atomic_load_explicit(&sh->idle, memory_order_relaxed) > 0;
}

/* Takes the right to give: 1 when the caller may now prepare a gift and must then call
   rs_share_post (with the gift, or NULL if it gives nothing after all); 0 otherwise. */
int rs_share_begin(rs_share *sh);

/* Posts g (not NULL) to a waiting thread, or gives nothing (NULL); ends rs_share_begin. */
void rs_share_post(rs_share *sh, rs_gift *g);

/* Called by each thread of the team once it has no chunk left: runs gifts as they come
   (counting into st) until every thread of the team waits. */
void rs_share_help(rs_share *sh, rs_stats *st);

/* Waits, as one more thread out of work (running gifts as they come), until *pending is 0:
   the gifts made from the caller's stream, whose records it holds, are done. */
void rs_share_wait(rs_share *sh, atomic_int *pending, rs_stats *st);

/* A buffer of ray indices that a thread of the call put back (warm: a fresh allocation
   costs its page faults, 5-7 us each on this VM), with its capacity in *cap, or NULL (then
   the caller allocates): the calling thread's own (own), or any other's, for a gift. */
int32_t *rs_share_take_pool(rs_share *sh, size_t *cap, int own);

/* Keeps p (cap entries) as the calling thread's, or frees it. */
void rs_share_put_pool(rs_share *sh, int32_t *p, size_t cap);

/* Frees the kept buffers (the call's end). */
void rs_share_free(rs_share *sh);

#endif /* RS_SHARE_H */
