/* The vectorisation check's own test (make test-simd): an `omp simd` loop GCC cannot
 * vectorise without fast-math (sinf has no vector version it may use), which
 * tools/simd_check.py must report NOT vectorized, so the check is known to fail when a
 * marked loop stays scalar; and one it can, which it must report vectorized. */
#include <math.h>

void not_vectorizable(float *restrict out, const float *restrict in, int n)
{
#pragma omp simd
    for (int i = 0; i < n; i++) out[i] = sinf(in[i]);
}

void vectorizable(float *restrict out, const float *restrict in, int n)
{
#pragma omp simd
    for (int i = 0; i < n; i++) out[i] = 2.0f * in[i] + 1.0f;
}
