/* libFuzzer target: arbitrary bytes as an RSRAYS01 and as an RSHITS01 file. The readers
 * must accept exactly the well-formed files and reject the rest with a message. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "rayfile.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char path[64];
    snprintf(path, sizeof path, "/tmp/raysift-fuzz-%d.bin", (int)getpid());
    FILE *f = fopen(path, "wb");
    if (!f) return 0;
    fwrite(data, 1, size, f);
    fclose(f);
    char err[512];
    ray_buffer rb;
    int ok_rays = rayfile_read(path, &rb, err, sizeof err) == 0;
    int well = size >= 16 && memcmp(data, "RSRAYS01", 8) == 0;
    uint64_t n = 0;
    if (size >= 16) memcpy(&n, data + 8, 8);
    well = well && n <= (size - 16) / 32 && size == 16 + n * 32;
    if (ok_rays != well) abort(); /* accepted a bad file or rejected a good one */
    if (ok_rays) {
        if (rb.count != n) abort();
        ray_buffer_free(&rb);
    } else if (err[0] == 0) {
        abort(); /* a rejection must say why */
    }
    rs_hit *h;
    size_t hn;
    if (hitfile_read(path, &h, &hn, err, sizeof err) == 0) free(h);
    unlink(path);
    return 0;
}
