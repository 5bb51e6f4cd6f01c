/* Double-precision reference classification (see exact_ref.h).
 *
 * Geometry of the margins. A float ray/triangle test (watertight, Moller-Trumbore or
 * Embree's) rounds the translated vertices v - o and the shear/cross products: its
 * decision is the exact decision for a ray moved sideways by about c*u*R, with u = 2^-24
 * and R = max |v_i - o|. So distances are measured where that perturbation lives: in the
 * plane perpendicular to the ray, where the ray is a point and the triangle its
 * projection. With eps = K_POS*u*R:
 *   - "clearly inside":    the projected point is inside, at distance >= eps from every
 *                          projected edge line;
 *   - "comes within eps":  the projected point is within eps of the projected triangle
 *                          (the 3D distance between ray line and triangle is <= eps).
 * t bound: tol = K_T*u*R*(1 + 1/|cos theta|)*kappa/|d| (theta between ray and normal, kappa
 * the triangle's longest edge squared over twice its area): a sideways move shifts the hit
 * along a tilted plane by 1/|cos theta| as much, and Moller-Trumbore's t loses accuracy on
 * slivers by about kappa.
 * The BVH boxes are padded by 2*eps of their own distance, so every triangle that comes
 * within eps of the ray is visited. */
#include "exact_ref.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "bvh/bvh.h"

/* Error-model constants: position margin eps = K_POS*u*R; t bound = K_T*u*R*(...); measured
   errors of every kernel here stay below 1/4 of these (test_agree prints the ratio). */
#define K_POS 16.0
#define K_T 8.0
#define U_FLOAT 0x1p-24

typedef struct tri_d {
    double v[3][3];
    uint32_t prim;
} tri_d;

struct exact_ref {
    rs_bvh bvh;
    tri_d *tris; /* in leaf order */
    size_t count;
};

static int coord_ok(float x) { return isfinite(x) && fabsf(x) <= RS_MAX_COORD; }

exact_ref *exact_ref_create(const rs_mesh *mesh)
{
    exact_ref *r = calloc(1, sizeof *r);
    if (!r) return NULL;
    size_t n = mesh->triangle_count;
    tri_d *all = malloc((n ? n : 1) * sizeof *all);
    rs_prim_bounds *pb = calloc(n ? n : 1, sizeof *pb);
    if (!all || !pb) { free(all); free(pb); free(r); return NULL; }
    size_t m = 0;
    for (size_t i = 0; i < n; i++) {
        int ok = 1;
        size_t id[3];
        for (int j = 0; j < 3; j++) {
            id[j] = mesh->indices ? mesh->indices[3 * i + j] : 3 * i + j;
            if (id[j] >= mesh->vertex_count) ok = 0;
        }
        if (!ok) continue;
        for (int j = 0; j < 3; j++)
            for (int k = 0; k < 3; k++) {
                float x = mesh->positions[3 * id[j] + k];
                ok &= coord_ok(x);
                all[m].v[j][k] = x;
            }
        if (!ok) continue;
        double e1[3], e2[3];
        for (int k = 0; k < 3; k++) { e1[k] = all[m].v[1][k] - all[m].v[0][k]; e2[k] = all[m].v[2][k] - all[m].v[0][k]; }
        double nx = e1[1] * e2[2] - e1[2] * e2[1], ny = e1[2] * e2[0] - e1[0] * e2[2], nz = e1[0] * e2[1] - e1[1] * e2[0];
        if (nx == 0 && ny == 0 && nz == 0) continue; /* zero area: never hit, by convention */
        all[m].prim = (uint32_t)i;
        for (int k = 0; k < 3; k++) {
            pb[m].bmin[k] = (float)fmin(all[m].v[0][k], fmin(all[m].v[1][k], all[m].v[2][k]));
            pb[m].bmax[k] = (float)fmax(all[m].v[0][k], fmax(all[m].v[1][k], all[m].v[2][k]));
        }
        m++;
    }
    rs_bvh_params p = { 4, 32, 2, 1.0f };
    if (rs_bvh_build(pb, m, &p, &r->bvh) != 0) { free(all); free(pb); free(r); return NULL; }
    free(pb);
    r->tris = malloc((m ? m : 1) * sizeof *r->tris);
    if (!r->tris) { free(all); rs_bvh_free(&r->bvh); free(r); return NULL; }
    for (size_t i = 0; i < m; i++) r->tris[i] = all[r->bvh.order[i]];
    r->count = m;
    free(all);
    return r;
}

void exact_ref_destroy(exact_ref *r)
{
    if (!r) return;
    rs_bvh_free(&r->bvh);
    free(r->tris);
    free(r);
}

static double dot3(const double *a, const double *b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
static void cross3(const double *a, const double *b, double *c)
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

typedef struct cand {
    double t, tol;
    uint32_t prim;
    int clear_inside;
} cand;

/* Distance from the origin to segment pq (2D vectors given in 3D, both perpendicular to
   the ray direction). */
static double seg_dist(const double *p, const double *q)
{
    double e[3] = { q[0] - p[0], q[1] - p[1], q[2] - p[2] };
    double ee = dot3(e, e), s = ee > 0 ? -dot3(p, e) / ee : 0;
    if (s < 0) s = 0;
    if (s > 1) s = 1;
    double x[3] = { p[0] + s * e[0], p[1] + s * e[1], p[2] + s * e[2] };
    return sqrt(dot3(x, x));
}

/* Tests one triangle; returns 1 and fills c if the ray comes within eps of it. */
static int test_tri(const tri_d *tr, const double *o, const double *d, double dn2, cand *c)
{
    double A[3][3], P[3][3], R = 0;
    for (int j = 0; j < 3; j++) {
        for (int k = 0; k < 3; k++) A[j][k] = tr->v[j][k] - o[k];
        double s = dot3(A[j], d) / dn2;
        for (int k = 0; k < 3; k++) P[j][k] = A[j][k] - s * d[k];
        double l = sqrt(dot3(A[j], A[j]));
        if (l > R) R = l;
    }
    double eps = K_POS * U_FLOAT * R;
    /* signed twice-areas of (origin, edge) in the projection, times |d| */
    double cbx[3], acx[3], bax[3];
    cross3(A[2], A[1], cbx);
    cross3(A[0], A[2], acx);
    cross3(A[1], A[0], bax);
    double U = dot3(d, cbx), V = dot3(d, acx), W = dot3(d, bax), det = U + V + W;
    double e1[3], e2[3], n[3];
    for (int k = 0; k < 3; k++) { e1[k] = tr->v[1][k] - tr->v[0][k]; e2[k] = tr->v[2][k] - tr->v[0][k]; }
    cross3(e1, e2, n);
    double dn = dot3(d, n), nn = sqrt(dot3(n, n)), dl = sqrt(dn2);
    double cosv = fabs(dn) / (nn * dl);
    int inside = det != 0 && ((U >= 0 && V >= 0 && W >= 0) || (U <= 0 && V <= 0 && W <= 0));
    double dist = 0;
    if (!inside) {
        double d0 = seg_dist(P[1], P[2]), d1 = seg_dist(P[2], P[0]), d2 = seg_dist(P[0], P[1]);
        dist = fmin(d0, fmin(d1, d2));
        if (dist > eps) return 0;
    }
    if (cosv < 1e-9) {
        /* (nearly) parallel and within eps: position along the ray is undefined */
        c->t = 0;
        c->tol = INFINITY;
        c->prim = tr->prim;
        c->clear_inside = 0;
        return 1;
    }
    /* shape factor: longest edge squared over twice the area (1/sin of the smallest angle,
       about): Moller-Trumbore's t degrades on slivers by that much */
    double l01 = dot3(e1, e1), l02 = dot3(e2, e2), e12[3] = { e2[0] - e1[0], e2[1] - e1[1], e2[2] - e1[2] };
    double kappa = fmax(l01, fmax(l02, dot3(e12, e12))) / nn;
    c->t = dot3(A[0], n) / dn;
    c->tol = K_T * U_FLOAT * R * (1.0 + 1.0 / cosv) * kappa / dl;
    c->prim = tr->prim;
    c->clear_inside = 0;
    if (inside) {
        /* distance of the ray point to each projected edge line: |U| / |edge x d| */
        double ecb[3] = { A[1][0] - A[2][0], A[1][1] - A[2][1], A[1][2] - A[2][2] };
        double eac[3] = { A[2][0] - A[0][0], A[2][1] - A[0][1], A[2][2] - A[0][2] };
        double eba[3] = { A[0][0] - A[1][0], A[0][1] - A[1][1], A[0][2] - A[1][2] };
        double x0[3], x1[3], x2[3];
        cross3(ecb, d, x0);
        cross3(eac, d, x1);
        cross3(eba, d, x2);
        double l0 = sqrt(dot3(x0, x0)), l1 = sqrt(dot3(x1, x1)), l2 = sqrt(dot3(x2, x2));
        c->clear_inside = fabs(U) >= eps * l0 && fabs(V) >= eps * l1 && fabs(W) >= eps * l2;
    }
    return 1;
}

/* Slab test of a box padded by pad, in double. */
static int box_hit(const rs_node *nd, const double *o, const double *inv, double pad, double tmin,
                   double tmax, double *tentry)
{
    for (int k = 0; k < 3; k++) {
        double lo = nd->bmin[k] - pad, hi = nd->bmax[k] + pad;
        if (isinf(inv[k])) {
            if (o[k] < lo || o[k] > hi) return 0;
            continue;
        }
        double t0 = (lo - o[k]) * inv[k], t1 = (hi - o[k]) * inv[k];
        if (t0 > t1) { double x = t0; t0 = t1; t1 = x; }
        if (t0 > tmin) tmin = t0;
        if (t1 < tmax) tmax = t1;
    }
    *tentry = tmin;
    return tmin <= tmax;
}

static exact_result classify(const exact_ref *r, const rs_rays *rays, size_t i)
{
    exact_result res = { AMBIGUOUS, RS_INVALID, 0, 0, RS_INVALID };
    double o[3] = { rays->org_x[i], rays->org_y[i], rays->org_z[i] };
    double d[3] = { rays->dir_x[i], rays->dir_y[i], rays->dir_z[i] };
    double tn = rays->tnear[i], tf = rays->tfar[i];
    int valid = 1;
    for (int k = 0; k < 3; k++) valid &= isfinite(o[k]) && isfinite(d[k]);
    double m = fmax(fabs(d[0]), fmax(fabs(d[1]), fabs(d[2])));
    if (!valid || !(m >= 0x1p-100 && m <= 0x1p100) || isnan(tn) || isnan(tf) || tn == INFINITY ||
        !(tn <= tf) || r->count == 0) {
        res.cls = CLEAR_MISS; /* invalid rays and empty segments are misses by definition */
        return res;
    }
    double dn2 = dot3(d, d), inv[3];
    for (int k = 0; k < 3; k++) inv[k] = d[k] != 0 ? 1.0 / d[k] : INFINITY;
    cand best[2];
    int nb = 0;
    int ambiguous = 0;
    uint32_t start_prim = RS_INVALID;
    uint32_t stack[2 * RS_BVH_MAX_DEPTH + 4];
    int sp = 0;
    stack[sp++] = 0;
    const double u64 = K_POS * U_FLOAT;
    while (sp > 0) {
        const rs_node *nd = &r->bvh.nodes[stack[--sp]];
        double c[3], h = 0, oc = 0;
        for (int k = 0; k < 3; k++) {
            c[k] = 0.5 * ((double)nd->bmin[k] + nd->bmax[k]);
            double e = 0.5 * ((double)nd->bmax[k] - nd->bmin[k]);
            h += e * e;
            oc += (o[k] - c[k]) * (o[k] - c[k]);
        }
        double pad = 2.0 * u64 * (sqrt(oc) + sqrt(h)) + 1e-30;
        double limit = nb ? best[0].t + 4 * best[0].tol + 1e-3 * fabs(best[0].t) : tf;
        if (tf < limit) limit = tf;
        double te;
        if (!box_hit(nd, o, inv, pad, tn - (nb ? best[0].tol : 0) - pad / sqrt(dn2), limit + pad / sqrt(dn2), &te)) continue;
        if (nd->count == 0) {
            stack[sp++] = nd->index;
            stack[sp++] = nd->index + 1;
            continue;
        }
        for (uint32_t k = nd->index; k < nd->index + nd->count; k++) {
            cand cd;
            if (!test_tri(&r->tris[k], o, d, dn2, &cd)) continue;
            if (!(cd.tol < INFINITY)) { ambiguous = 1; continue; }
            if (cd.t + cd.tol <= tn) continue;          /* clearly behind tnear */
            if (cd.t - cd.tol > tf) continue;           /* clearly beyond tfar */
            if (cd.t - cd.tol <= tn) {                  /* at the start: a possible self-hit */
                if (start_prim != RS_INVALID && start_prim != cd.prim) ambiguous = 1;
                start_prim = cd.prim;
                continue;
            }
            if (cd.t + cd.tol > tf) ambiguous = 1;      /* near tfar */
            /* keep the two nearest */
            if (nb < 2) best[nb++] = cd;
            else if (cd.t < best[1].t) best[1] = cd;
            if (nb == 2 && best[1].t < best[0].t) { cand x = best[0]; best[0] = best[1]; best[1] = x; }
        }
    }
    res.start_prim = start_prim;
    if (ambiguous) return res;
    if (nb == 0) { res.cls = CLEAR_MISS; return res; }
    if (!best[0].clear_inside) return res;
    if (nb == 2 && best[1].t - best[0].t <= 2 * (best[0].tol + best[1].tol)) return res;
    res.cls = CLEAR_HIT;
    res.prim = best[0].prim;
    res.t = best[0].t;
    res.tol = best[0].tol;
    return res;
}

void exact_ref_classify(const exact_ref *r, const rs_rays *rays, size_t n, exact_result *out)
{
#pragma omp parallel for schedule(dynamic, 256) num_threads(2)
    for (size_t i = 0; i < n; i++) out[i] = classify(r, rays, i);
}

exact_score exact_score_hits(const exact_result *ref, const rs_hit *hits, size_t n)
{
    exact_score s;
    memset(&s, 0, sizeof s);
    for (size_t i = 0; i < n; i++) {
        const exact_result *e = &ref[i];
        const rs_hit *h = &hits[i];
        if (e->cls == AMBIGUOUS) { s.ambiguous++; continue; }
        if (e->start_prim != RS_INVALID && h->prim == e->start_prim) { s.start_hits++; continue; }
        if (e->cls == CLEAR_MISS) {
            s.clear_miss++;
            if (h->prim != RS_INVALID) s.false_hit++;
            continue;
        }
        s.clear_hit++;
        if (h->prim == RS_INVALID) { s.lost++; continue; }
        if (h->prim != e->prim) { s.wrong_prim++; continue; }
        double err = fabs((double)h->t - e->t) / e->tol;
        if (err > 1.0) s.bad_t++;
        if (err > s.max_t_err_rel) s.max_t_err_rel = err;
    }
    return s;
}
