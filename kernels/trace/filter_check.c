/* The filter primitive at one width, exported for the tests: both compaction paths. */
#include "filter.h"
#include "kernels.h"
#include "stats.h"

typedef struct key_ctx {
    const float *key;
    float threshold;
} key_ctx;

static vmask key_below(void *p, vint idx, vmask lanes)
{
    const key_ctx *c = p;
    (void)lanes;
    return vgather(c->key, idx) < c->threshold;
}

size_t RS_SYM(rs_filter_check)(const int32_t *in, size_t n, const float *key, float threshold,
                                    int32_t *out, int hardware)
{
    key_ctx c = { key, threshold };
    return hardware ? stream_filter(in, n, out, key_below, &c, 1)
                    : stream_filter(in, n, out, key_below, &c, 0);
}

int RS_SYM(rs_filter_has_hw)(void) { return RS_HW_COMPRESS; }
