/* Large blocks (big_alloc.h: the scene's triangles and wide trees, a stream call's
 * workspace, rs_trace_all_list's packed records): aligned to 2 MiB and marked for
 * transparent huge pages (madvise(MADV_HUGEPAGE), where the system has them in "madvise"
 * mode, as Debian's kernels do), so that their first touch costs one fault per 2 MiB
 * instead of one per 4 KiB page, and a walk over them one TLB entry per 2 MiB. */
#define _DEFAULT_SOURCE /* madvise */
#include <stdint.h>
#include <stdlib.h>
#include <sys/mman.h>

#include "big_alloc.h"

enum { HUGE_PAGE = 2 << 20 };

void *rs_big_alloc(size_t bytes)
{
    if (bytes < RS_BIG_ALLOC_FROM || bytes > SIZE_MAX - HUGE_PAGE) return malloc(bytes ? bytes : 1);
    const size_t size = (bytes + HUGE_PAGE - 1) / HUGE_PAGE * HUGE_PAGE;
    void *p = aligned_alloc(HUGE_PAGE, size);
    if (!p) return malloc(bytes); /* no aligned block to be had: a plain one */
#ifdef MADV_HUGEPAGE
    (void)madvise(p, size, MADV_HUGEPAGE); /* advice: refused, the block stays as it is */
#endif
    return p;
}
