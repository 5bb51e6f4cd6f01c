/* RSRAYS01 / RSHITS01 files: the interface every raysift tool and outside program speaks.
 *
 * Little-endian. rays: magic "RSRAYS01", uint64 count, then count records of 8 float32
 * (ox oy oz dx dy dz tnear tfar). hits: magic "RSHITS01", uint64 count, then count
 * records of float32 t, float32 u, float32 v, uint32 prim (miss: prim 0xFFFFFFFF, t +inf).
 */
#ifndef RS_RAYFILE_H
#define RS_RAYFILE_H

#include <stddef.h>
#include "raysift.h"

/* A ray stream owned by the driver: SoA arrays, one allocation. */
typedef struct ray_buffer {
    size_t count;
    float *org_x, *org_y, *org_z, *dir_x, *dir_y, *dir_z, *tnear, *tfar;
    float *storage;
} ray_buffer;

/* Allocates count rays (uninitialised). Returns 0, or -1 when out of memory. */
int ray_buffer_alloc(ray_buffer *rb, size_t count);
void ray_buffer_free(ray_buffer *rb);
/* The library's view of the buffer (no copy). */
rs_rays ray_buffer_view(const ray_buffer *rb);
/* Sets ray i. */
void ray_buffer_set(ray_buffer *rb, size_t i, const float o[3], const float d[3], float tnear,
                    float tfar);

/* Reads a rays file. Returns 0; or -1 with a one-line reason in err (naming the file). */
int rayfile_read(const char *path, ray_buffer *rb, char *err, size_t errlen);
/* Writes a rays file atomically (temporary file, then rename): on failure nothing is left. */
int rayfile_write(const char *path, const ray_buffer *rb, char *err, size_t errlen);

/* The ray count of a rays file, checked as rayfile_read checks it (magic; the size is
   exactly the header and the count's records). Same error contract. */
int rayfile_count(const char *path, size_t *count, char *err, size_t errlen);
/* Reads rays [first, first + count) of a rays file (checked whole as above; a range past
   the end is an error). Same error contract. raysift-mpi's ranks read their slices so. */
int rayfile_read_range(const char *path, size_t first, size_t count, ray_buffer *rb, char *err, size_t errlen);

/* Reads a hits file into a new array (*hits, *count). Same error contract. */
int hitfile_read(const char *path, rs_hit **hits, size_t *count, char *err, size_t errlen);
/* Writes a hits file atomically. */
int hitfile_write(const char *path, const rs_hit *hits, size_t count, char *err, size_t errlen);

/* A hits file written by several processes (raysift-mpi): hitfile_create makes the
   temporary file beside path (its name into tmp) with the header and room for count
   records; each process hitfile_put's its records [first, first + count) at their
   offsets; hitfile_commit renames it into place if ok, else removes it (returns -1 with
   err only if ok and the rename failed). */
int hitfile_create(const char *path, size_t count, char *tmp, size_t tmplen, char *err, size_t errlen);
int hitfile_put(const char *tmp, const char *path, size_t first, const rs_hit *hits, size_t count, char *err,
                size_t errlen);
int hitfile_commit(const char *tmp, const char *path, int ok, char *err, size_t errlen);

#endif /* RS_RAYFILE_H */
