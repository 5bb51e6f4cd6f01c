/* Large blocks (big_alloc.c): the scene's triangles and wide trees, a stream call's
 * workspace, rs_trace_all_list's packed records. */
#ifndef RS_BIG_ALLOC_H
#define RS_BIG_ALLOC_H

#include <stddef.h>

/* The size from which rs_big_alloc's blocks are 2 MiB aligned on huge pages. */
#define RS_BIG_ALLOC_FROM ((size_t)4 << 20)

/* A block of at least `bytes` bytes that free() releases, or NULL. From RS_BIG_ALLOC_FROM:
   2 MiB aligned and marked for transparent huge pages (one fault and one TLB entry per
   2 MiB instead of per 4 KiB page); smaller: malloc's (16-byte alignment). */
void *rs_big_alloc(size_t bytes);

#endif /* RS_BIG_ALLOC_H */
