/* Work sharing inside one trace call (share.h). */
#define _POSIX_C_SOURCE 200809L
#include <sched.h>
#include <time.h>
#include <stdlib.h>
#include <string.h>

#ifdef _OPENMP
#include <omp.h>
#else
static int omp_get_thread_num(void) { return 0; }
#endif

#include "share.h"

void rs_share_init(rs_share *sh, int threads)
{
    atomic_init(&sh->idle, 0);
    atomic_init(&sh->giving, 0);
    atomic_init(&sh->box, NULL);
    sh->threads = threads;
    for (int i = 0; i < RS_SHARE_SLOTS; i++) atomic_init(&sh->spare[i], NULL);
}

int rs_share_begin(rs_share *sh)
{
    int zero = 0;
    if (!atomic_compare_exchange_strong_explicit(&sh->giving, &zero, 1, memory_order_acquire,
                                                 memory_order_relaxed))
        return 0;
    /* only the holder of `giving` fills the box, so an empty box stays empty until the post;
       idle only the holder lowers */
    if (atomic_load_explicit(&sh->idle, memory_order_relaxed) > 0 &&
        atomic_load_explicit(&sh->box, memory_order_acquire) == NULL)
        return 1;
    atomic_store_explicit(&sh->giving, 0, memory_order_release);
    return 0;
}

void rs_share_post(rs_share *sh, rs_gift *g)
{
    if (g) {
        atomic_fetch_sub_explicit(&sh->idle, 1, memory_order_relaxed); /* before the post */
        atomic_store_explicit(&sh->box, g, memory_order_release);
    }
    atomic_store_explicit(&sh->giving, 0, memory_order_release);
}

/* A waiter's turn: spins (pause) for the first turns, then gives its core away, then
   sleeps 20 us a turn, so that a waiter never takes a core from a walker that shares it
   (more threads than cores, or two threads placed on one core) for long. */
static inline void relax(unsigned spins)
{
    if (spins < 1024) {
#if defined(__x86_64__) || defined(__i386__)
        __builtin_ia32_pause();
#endif
    } else if (spins < 2048) {
        sched_yield();
    } else {
        const struct timespec ts = { 0, 20000 };
        nanosleep(&ts, NULL);
    }
}

/* Takes the posted gift, if there is one, and runs it: 1 if it ran one. (Its giver took
   the taker off idle, so the taker counts itself idle again afterwards.) The box is read
   before it is taken: a waiter that wrote the share's line at every turn would take it
   from the walkers, which read it between node visits (the first cut, exchanging at every
   turn, had runs at a third of the speed: docs/performance.md, session 24). */
static int run_posted(rs_share *sh, rs_stats *st)
{
    if (atomic_load_explicit(&sh->box, memory_order_relaxed) == NULL) return 0;
    rs_gift *g = atomic_exchange_explicit(&sh->box, NULL, memory_order_acquire);
    if (!g) return 0;
    g->run(g, st);
    atomic_fetch_add_explicit(&sh->idle, 1, memory_order_acq_rel);
    return 1;
}

void rs_share_help(rs_share *sh, rs_stats *st)
{
    atomic_fetch_add_explicit(&sh->idle, 1, memory_order_acq_rel);
    for (unsigned spins = 0;; spins++) {
        if (run_posted(sh, st)) spins = 0;
        else if (atomic_load_explicit(&sh->idle, memory_order_acquire) == sh->threads) return;
        else relax(spins);
    }
}

void rs_share_wait(rs_share *sh, atomic_int *pending, rs_stats *st)
{
    if (atomic_load_explicit(pending, memory_order_acquire) == 0) return;
    atomic_fetch_add_explicit(&sh->idle, 1, memory_order_acq_rel);
    for (unsigned spins = 0; atomic_load_explicit(pending, memory_order_acquire) > 0; spins++)
        if (run_posted(sh, st)) spins = 0;
        else relax(spins);
    /* busy again (writing the stream's hits back); no gift is outstanding for it, so the
       others cannot all have been waiting with a gift of its still to come */
    atomic_fetch_sub_explicit(&sh->idle, 1, memory_order_acq_rel);
}

/* A kept buffer holds its capacity in its first bytes (a size_t). */
int32_t *rs_share_take_pool(rs_share *sh, size_t *cap, int own)
{
    const int me = omp_get_thread_num();
    for (int i = 0; i < RS_SHARE_SLOTS; i++) {
        if ((i == me) != own) continue;
        int32_t *p = atomic_exchange_explicit(&sh->spare[i], NULL, memory_order_acquire);
        if (p) {
            memcpy(cap, p, sizeof *cap);
            return p;
        }
        if (own) break;
    }
    return NULL;
}

void rs_share_put_pool(rs_share *sh, int32_t *p, size_t cap)
{
    if (!p) return;
    const int me = omp_get_thread_num();
    if (me < RS_SHARE_SLOTS && cap * sizeof(int32_t) >= sizeof cap) {
        memcpy(p, &cap, sizeof cap);
        int32_t *old = atomic_exchange_explicit(&sh->spare[me], p, memory_order_acq_rel);
        if (old) { /* the larger of the two stays */
            size_t oc;
            memcpy(&oc, old, sizeof oc);
            if (oc > cap) {
                int32_t *q = atomic_exchange_explicit(&sh->spare[me], old, memory_order_acq_rel);
                old = q; /* p, or NULL if a gift took it meanwhile */
            }
            free(old);
        }
        return;
    }
    free(p);
}

void rs_share_free(rs_share *sh)
{
    for (int i = 0; i < RS_SHARE_SLOTS; i++) free(atomic_exchange_explicit(&sh->spare[i], NULL, memory_order_acquire));
}
