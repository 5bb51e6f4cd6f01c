/* RSRAYS01 / RSHITS01 reading and writing, with complete validation: wrong magic, a count
 * that does not match the file's size, truncation and I/O errors are all one-line errors.
 * Output goes to a temporary file beside the target and is renamed into place only when
 * complete, so a failed write never leaves a partial file. */
#include "rayfile.h"

#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#if __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
#error "raysift's file readers assume a little-endian host"
#endif

#define RAYS_MAGIC "RSRAYS01"
#define HITS_MAGIC "RSHITS01"
#define HEADER_BYTES 16u

int ray_buffer_alloc(ray_buffer *rb, size_t count)
{
    memset(rb, 0, sizeof *rb);
    if (count > SIZE_MAX / (8 * sizeof(float)) - 1) return -1;
    float *p = malloc((count ? count : 1) * 8 * sizeof(float));
    if (!p) return -1;
    rb->storage = p;
    rb->count = count;
    float **a[8] = { &rb->org_x, &rb->org_y, &rb->org_z, &rb->dir_x,
                     &rb->dir_y, &rb->dir_z, &rb->tnear, &rb->tfar };
    for (int k = 0; k < 8; k++) *a[k] = p + (size_t)k * count;
    return 0;
}

void ray_buffer_free(ray_buffer *rb)
{
    free(rb->storage);
    memset(rb, 0, sizeof *rb);
}

rs_rays ray_buffer_view(const ray_buffer *rb)
{
    rs_rays r = { rb->org_x, rb->org_y, rb->org_z, rb->dir_x, rb->dir_y, rb->dir_z, rb->tnear, rb->tfar };
    return r;
}

void ray_buffer_set(ray_buffer *rb, size_t i, const float o[3], const float d[3], float tnear,
                    float tfar)
{
    rb->org_x[i] = o[0]; rb->org_y[i] = o[1]; rb->org_z[i] = o[2];
    rb->dir_x[i] = d[0]; rb->dir_y[i] = d[1]; rb->dir_z[i] = d[2];
    rb->tnear[i] = tnear; rb->tfar[i] = tfar;
}

/* Opens path and checks magic and that the size is exactly header + count*record. */
static FILE *open_checked(const char *path, const char *magic, size_t record, uint64_t *count,
                          char *err, size_t errlen)
{
    FILE *f = fopen(path, "rb");
    if (!f) { snprintf(err, errlen, "%s: cannot open: %s", path, strerror(errno)); return NULL; }
    struct stat st;
    if (fstat(fileno(f), &st) != 0 || !S_ISREG(st.st_mode)) {
        snprintf(err, errlen, "%s: not a regular file", path);
        fclose(f);
        return NULL;
    }
    unsigned char h[HEADER_BYTES];
    if (fread(h, 1, HEADER_BYTES, f) != HEADER_BYTES) {
        snprintf(err, errlen, "%s: truncated header (%lld bytes; a %s file starts with 16)", path,
                 (long long)st.st_size, magic);
        fclose(f);
        return NULL;
    }
    if (memcmp(h, magic, 8) != 0) {
        snprintf(err, errlen, "%s: wrong magic (expected \"%s\")", path, magic);
        fclose(f);
        return NULL;
    }
    memcpy(count, h + 8, 8);
    uint64_t body = (uint64_t)st.st_size - HEADER_BYTES;
    if (*count > body / record || body != *count * record) {
        snprintf(err, errlen, "%s: header says %llu records of %zu bytes but the file has %llu bytes after the header%s",
                 path, (unsigned long long)*count, record, (unsigned long long)body,
                 body < *count * record || *count > body / record ? " (truncated)" : " (trailing data)");
        fclose(f);
        return NULL;
    }
    return f;
}

/* Rays [first, first + *count) of the checked file (*count = SIZE_MAX: to the end). */
static int read_rays(const char *path, size_t first, size_t count, ray_buffer *rb, char *err, size_t errlen)
{
    uint64_t n;
    memset(rb, 0, sizeof *rb);
    FILE *f = open_checked(path, RAYS_MAGIC, 32, &n, err, errlen);
    if (!f) return -1;
    if (count == SIZE_MAX) count = first <= n ? (size_t)n - first : 0;
    if (first > n || count > n - first) {
        snprintf(err, errlen, "%s: rays %zu..%zu asked of a file of %llu", path, first, first + count, (unsigned long long)n);
        fclose(f);
        return -1;
    }
    if (count > SIZE_MAX / 64 || ray_buffer_alloc(rb, count) != 0) {
        snprintf(err, errlen, "%s: %zu rays do not fit in memory", path, count);
        fclose(f);
        return -1;
    }
    if (first > 0 && fseeko(f, (off_t)(HEADER_BYTES + 32 * (uint64_t)first), SEEK_SET) != 0) {
        snprintf(err, errlen, "%s: cannot seek to ray %zu: %s", path, first, strerror(errno));
        fclose(f);
        ray_buffer_free(rb);
        return -1;
    }
    enum { CHUNK = 4096 };
    float buf[CHUNK * 8];
    size_t done = 0;
    while (done < count) {
        size_t k = count - done < CHUNK ? count - done : CHUNK;
        if (fread(buf, 32, k, f) != k) {
            snprintf(err, errlen, "%s: read error after %zu rays", path, first + done);
            fclose(f);
            ray_buffer_free(rb);
            return -1;
        }
        for (size_t i = 0; i < k; i++) {
            const float *r = buf + 8 * i;
            ray_buffer_set(rb, done + i, r, r + 3, r[6], r[7]);
        }
        done += k;
    }
    fclose(f);
    return 0;
}

int rayfile_read(const char *path, ray_buffer *rb, char *err, size_t errlen)
{
    return read_rays(path, 0, SIZE_MAX, rb, err, errlen);
}

int rayfile_count(const char *path, size_t *count, char *err, size_t errlen)
{
    uint64_t n;
    FILE *f = open_checked(path, RAYS_MAGIC, 32, &n, err, errlen);
    if (!f) return -1;
    fclose(f);
    *count = (size_t)n;
    return 0;
}

int rayfile_read_range(const char *path, size_t first, size_t count, ray_buffer *rb, char *err, size_t errlen)
{
    return read_rays(path, first, count, rb, err, errlen);
}

int hitfile_read(const char *path, rs_hit **hits, size_t *count, char *err, size_t errlen)
{
    uint64_t n;
    *hits = NULL;
    *count = 0;
    FILE *f = open_checked(path, HITS_MAGIC, 16, &n, err, errlen);
    if (!f) return -1;
    rs_hit *h = n <= SIZE_MAX / sizeof(rs_hit) ? malloc((n ? n : 1) * sizeof(rs_hit)) : NULL;
    if (!h) {
        snprintf(err, errlen, "%s: %llu hits do not fit in memory", path, (unsigned long long)n);
        fclose(f);
        return -1;
    }
    if (fread(h, sizeof(rs_hit), (size_t)n, f) != (size_t)n) {
        snprintf(err, errlen, "%s: read error", path);
        fclose(f);
        free(h);
        return -1;
    }
    fclose(f);
    *hits = h;
    *count = (size_t)n;
    return 0;
}

/* Temporary file in the target's directory, so that rename() is atomic. */
static FILE *open_temp(const char *path, char *tmp, size_t tmplen, char *err, size_t errlen)
{
    int w = snprintf(tmp, tmplen, "%s.tmp.XXXXXX", path);
    if (w < 0 || (size_t)w >= tmplen) { snprintf(err, errlen, "%s: path too long", path); return NULL; }
    int fd = mkstemp(tmp);
    if (fd < 0) { snprintf(err, errlen, "%s: cannot write: %s", path, strerror(errno)); return NULL; }
    mode_t mask = umask(0);
    umask(mask);
    if (fchmod(fd, 0666 & ~mask) != 0) { /* keep mkstemp's 0600 */ }
    FILE *f = fdopen(fd, "wb");
    if (!f) { close(fd); unlink(tmp); snprintf(err, errlen, "%s: cannot write", path); }
    return f;
}

static int finish_temp(FILE *f, const char *tmp, const char *path, int ok, char *err, size_t errlen)
{
    if (fflush(f) != 0) ok = 0;
    if (fclose(f) != 0) ok = 0;
    if (ok) {
        if (rename(tmp, path) == 0) return 0;
        snprintf(err, errlen, "%s: cannot write: %s", path, strerror(errno));
    } else {
        snprintf(err, errlen, "%s: write failed (disk full?)", path);
    }
    unlink(tmp);
    return -1;
}

int rayfile_write(const char *path, const ray_buffer *rb, char *err, size_t errlen)
{
    char tmp[4096];
    FILE *f = open_temp(path, tmp, sizeof tmp, err, errlen);
    if (!f) return -1;
    uint64_t n = rb->count;
    int ok = fwrite(RAYS_MAGIC, 1, 8, f) == 8 && fwrite(&n, 8, 1, f) == 1;
    for (size_t i = 0; ok && i < rb->count; i++) {
        float r[8] = { rb->org_x[i], rb->org_y[i], rb->org_z[i], rb->dir_x[i],
                       rb->dir_y[i], rb->dir_z[i], rb->tnear[i], rb->tfar[i] };
        ok = fwrite(r, sizeof r, 1, f) == 1;
    }
    return finish_temp(f, tmp, path, ok, err, errlen);
}

int hitfile_write(const char *path, const rs_hit *hits, size_t count, char *err, size_t errlen)
{
    char tmp[4096];
    FILE *f = open_temp(path, tmp, sizeof tmp, err, errlen);
    if (!f) return -1;
    uint64_t n = count;
    int ok = fwrite(HITS_MAGIC, 1, 8, f) == 8 && fwrite(&n, 8, 1, f) == 1 &&
             (count == 0 || fwrite(hits, sizeof(rs_hit), count, f) == count);
    return finish_temp(f, tmp, path, ok, err, errlen);
}

int hitfile_create(const char *path, size_t count, char *tmp, size_t tmplen, char *err, size_t errlen)
{
    FILE *f = open_temp(path, tmp, tmplen, err, errlen);
    if (!f) return -1;
    uint64_t n = count;
    int ok = fwrite(HITS_MAGIC, 1, 8, f) == 8 && fwrite(&n, 8, 1, f) == 1 && fflush(f) == 0 &&
             ftruncate(fileno(f), (off_t)(HEADER_BYTES + sizeof(rs_hit) * n)) == 0;
    if (fclose(f) != 0) ok = 0;
    if (!ok) {
        snprintf(err, errlen, "%s: write failed (disk full?)", path);
        unlink(tmp);
        return -1;
    }
    return 0;
}

int hitfile_put(const char *tmp, const char *path, size_t first, const rs_hit *hits, size_t count, char *err,
                size_t errlen)
{
    int fd = open(tmp, O_WRONLY);
    if (fd < 0) { snprintf(err, errlen, "%s: cannot write: %s", path, strerror(errno)); return -1; }
    const char *p = (const char *)hits;
    size_t left = count * sizeof(rs_hit);
    off_t at = (off_t)(HEADER_BYTES + sizeof(rs_hit) * (uint64_t)first);
    while (left > 0) {
        ssize_t w = pwrite(fd, p, left, at);
        if (w <= 0) {
            snprintf(err, errlen, "%s: write failed (disk full?)", path);
            close(fd);
            return -1;
        }
        p += w;
        at += w;
        left -= (size_t)w;
    }
    if (close(fd) != 0) { snprintf(err, errlen, "%s: write failed (disk full?)", path); return -1; }
    return 0;
}

int hitfile_commit(const char *tmp, const char *path, int ok, char *err, size_t errlen)
{
    if (ok && rename(tmp, path) == 0) return 0;
    if (ok) snprintf(err, errlen, "%s: cannot write: %s", path, strerror(errno));
    unlink(tmp);
    return ok ? -1 : 0;
}
