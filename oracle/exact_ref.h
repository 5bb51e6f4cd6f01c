/* The double-precision reference: the exact ray/triangle answer for the same float inputs,
 * and a classification of each ray that says what a correct float kernel must report.
 *
 * Each triangle is tested in double (edge functions of the translated vertices, no
 * shearing), which is exact to about 1e-16 relative: far below every margin used here.
 * A ray is
 *   CLEAR_HIT   its nearest hit has every barycentric >= margin (clearly inside one
 *               triangle) and no other triangle comes within the margin of the ray
 *               at a distance below t*(1 + gap): every correct kernel must report that
 *               triangle, with t close to the exact t;
 *   CLEAR_MISS  no triangle comes within the margin of the ray in its segment: every
 *               correct kernel must miss;
 *   AMBIGUOUS   anything else (near an edge or vertex, near-coincident surfaces, a hit
 *               near tfar): rounding may legitimately decide either way.
 * A triangle whose exact t lies within its t bound of tnear (a secondary ray's own
 * surface, typically) is set aside as start_prim: a kernel may report it (a self-hit,
 * counted apart) or else must give the classification of the remaining triangles.
 * The margins come from the float error model explained at the top of exact_ref.c.
 */
#ifndef RS_EXACT_REF_H
#define RS_EXACT_REF_H

#include <stddef.h>
#include <stdint.h>
#include "raysift.h"

enum { CLEAR_MISS = 0, CLEAR_HIT = 1, AMBIGUOUS = 2 };

typedef struct exact_result {
    int cls;
    uint32_t prim;    /* CLEAR_HIT: the triangle */
    double t;         /* CLEAR_HIT: exact distance */
    double tol;       /* CLEAR_HIT: the t bound a float kernel must meet (see exact_ref.c) */
    uint32_t start_prim; /* a triangle at the start of the segment, or RS_INVALID */
} exact_result;

typedef struct exact_ref exact_ref;

/* Builds the reference over the caller's mesh (same contract as rs_scene_create: bad and
   zero-area triangles are ignored). Returns NULL when out of memory. */
exact_ref *exact_ref_create(const rs_mesh *mesh);
void exact_ref_destroy(exact_ref *r);
/* Classifies n rays (OpenMP over 2 threads). */
void exact_ref_classify(const exact_ref *r, const rs_rays *rays, size_t n, exact_result *out);

/* Checks hits against the classification: counts CLEAR_HIT rays with another prim or a
   t beyond tol (wrong), CLEAR_HIT rays missed (lost), CLEAR_MISS rays hit (false). */
typedef struct exact_score {
    size_t clear_hit, clear_miss, ambiguous;
    size_t wrong_prim, bad_t, lost, false_hit;
    size_t start_hits; /* rays that reported their start_prim (self-hits) */
    double max_t_err_rel; /* max |t - t*| / tol over CLEAR_HIT rays with the right prim */
} exact_score;
exact_score exact_score_hits(const exact_result *ref, const rs_hit *hits, size_t n);

#endif /* RS_EXACT_REF_H */
