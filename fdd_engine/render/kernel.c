/* The Phong ray tracer's kernel: the one implementation (docs/render.md, "Kernels"). One translation
 * unit: the shared definitions, each drawable kind's math (fdd_engine/shapes/<kind>.c, beside its
 * Python module), the textures, then here the dispatch on the kind code, the culling-sphere
 * hierarchy's queries, closest hits and shadow rays, Phong shading, sampling, the row function and
 * the threads that run it, and the Python bindings (kernel_module.c).
 *
 * Every query takes a `reference` flag: the fast variant (production) skips work that cannot change
 * a pixel ("Shortcuts"), the reference variant (tests) does all of it, so the shortcuts are checked
 * against the same code rather than against a second copy of it. */
#define PY_SSIZE_T_CLEAN
#include <Python.h>

#include <pthread.h>
#include <stdlib.h>

#include "kernel.h"

#include "../shapes/sphere.c"
#include "../shapes/cylinder.c"
#include "../shapes/plane.c"
#include "../shapes/tube.c"
#include "../shapes/torus.c"
#include "textures.c"
#include "image.c"

/* --------------------------------------------------------------------------- transforms, culling */

static inline void to_local_point(const double *pf, double x, double y, double z, double l[3]) {
    l[0] = x * pf[0] + y * pf[1] + z * pf[2] + pf[3];
    l[1] = x * pf[4] + y * pf[5] + z * pf[6] + pf[7];
    l[2] = x * pf[8] + y * pf[9] + z * pf[10] + pf[11];
}

static inline void to_local_dir(const double *pf, double x, double y, double z, double l[3]) {
    l[0] = x * pf[0] + y * pf[1] + z * pf[2];
    l[1] = x * pf[4] + y * pf[5] + z * pf[6];
    l[2] = x * pf[8] + y * pf[9] + z * pf[10];
}

/* The ray o + t·d, t > 0, may meet the sphere of squared radius r2 whose centre is at (cx, cy, cz)
 * = c − o, oc2 = |c − o|², from o: 0 only where it certainly misses. dd = |d|² (a ray's, computed
 * once per ray; c − o and oc2 once per render for rays from the eye: EYE_COLS). */
static inline int sphere_meets_ray_rel(double cx, double cy, double cz, double oc2, double r2, double dx,
                                       double dy, double dz, double dd) {
    if (oc2 <= r2) return 1; /* starts inside */
    double along = cx * dx + cy * dy + cz * dz;
    if (along <= 0.0) return 0; /* starts outside, heading away */
    return oc2 * dd - along * along <= r2 * dd;
}

/* ... for the sphere (c, r²) and the ray from o. */
static inline int sphere_meets_ray(double cx, double cy, double cz, double r2, double ox, double oy,
                                   double oz, double dx, double dy, double dz, double dd) {
    cx -= ox;
    cy -= oy;
    cz -= oz;
    return sphere_meets_ray_rel(cx, cy, cz, cx * cx + cy * cy + cz * cz, r2, dx, dy, dz, dd);
}

/* A sphere seen from the eye, per render (the same values every ray from the eye would compute):
 * c − e (3), oc2 = |c − e|², and the cone test's threshold. */
enum { EYE_COLS = 5 };

/* The sphere (c, r²) meets the cone of half-angle α (cos_a, sin_a; α < π/2) around unit direction a
 * from e: seen under half-angle β at angle θ from a, it does when cos θ >= cos(α + β) (a slack of
 * 1e-12 covers round-off), i.e. when oc2 <= r2 (e inside) or (c − e)·a >= this threshold. */
static inline double cone_threshold(double oc2, double r2, double cos_a, double sin_a) {
    double s2 = r2 / oc2;
    double cos_ab = cos_a * sqrt(1.0 - s2) - sin_a * sqrt(s2);
    return sqrt(oc2) * (cos_ab - 1e-12);
}

/* The EYE_COLS row of the sphere c_r2 = (cx, cy, cz, r²) seen from e. */
static inline void eye_sphere(const double *c_r2, double ex, double ey, double ez, double cos_a, double sin_a,
                              double *row) {
    double cx = c_r2[0] - ex, cy = c_r2[1] - ey, cz = c_r2[2] - ez;
    double oc2 = cx * cx + cy * cy + cz * cz;
    row[0] = cx;
    row[1] = cy;
    row[2] = cz;
    row[3] = oc2;
    row[4] = oc2 <= c_r2[3] ? -INFINITY : cone_threshold(oc2, c_r2[3], cos_a, sin_a);
}

static inline int eye_meets_cone(const double *row, double r2, double ax, double ay, double az) {
    return row[3] <= r2 || row[0] * ax + row[1] * ay + row[2] * az >= row[4];
}

/* --------------------------------------------------------------------------- the kind dispatch */

/* The one dispatch on the kind code for an analytic kind's ray test in its object CS (p0, p1 its packed
 * parameters): t (inf where missed) and *aux; *known = 0 for a code that is not an analytic kind. */
static inline double local_intersect(int64_t kind, double p0, double p1, const double l[3], const double e[3],
                                     double tmin, int64_t *aux, int *known) {
    *known = 1;
    switch (kind) {
    case KIND_SPHERE: return sphere_intersect(p0, p1, l[0], l[1], l[2], e[0], e[1], e[2], tmin, aux);
    case KIND_CYLINDER: return cylinder_intersect(p0, p1, l[0], l[1], l[2], e[0], e[1], e[2], tmin, aux);
    case KIND_PLANE: return plane_intersect(p0, p1, l[0], l[1], l[2], e[0], e[1], e[2], tmin, aux);
    case KIND_TORUS: return torus_intersect(p0, p1, l[0], l[1], l[2], e[0], e[1], e[2], tmin, aux);
    }
    *known = 0;
    *aux = 0;
    return INFINITY;
}

/* ... and its surface at the object-space hit l: normal m (not unit) and (u, v); 0 for an unknown code. */
static inline int local_surface(int64_t kind, double p0, double p1, int64_t aux, const double l[3], int need_uv,
                                double m[3], double *u, double *v) {
    switch (kind) {
    case KIND_SPHERE: sphere_surface(p0, p1, aux, l[0], l[1], l[2], need_uv, m, u, v); return 1;
    case KIND_CYLINDER: cylinder_surface(p0, p1, aux, l[0], l[1], l[2], need_uv, m, u, v); return 1;
    case KIND_PLANE: plane_surface(p0, p1, aux, l[0], l[1], l[2], need_uv, m, u, v); return 1;
    case KIND_TORUS: torus_surface(p0, p1, aux, l[0], l[1], l[2], need_uv, m, u, v); return 1;
    }
    m[0] = m[1] = m[2] = 0.0;
    *u = *v = 0.0;
    return 0;
}

/* Primitive k's hit along a world ray: t (inf where missed) and *aux. from_eye: the ray starts at the
 * eye, whose local position is stored (PF_EYE), its culling sphere seen from the eye too
 * (Scene.eye_prim). dd = |d|². reference: no culling, no stored eye. An unknown kind
 * code is reported (Scene.error) and misses. */
static inline double hit_prim(Scene *sc, int64_t k, double ox, double oy, double oz, double dx, double dy,
                              double dz, double dd, double tmin, double tmax, int any_hit, int from_eye,
                              int reference, int64_t *aux) {
    const double *pf = sc->pf + k * PF_COLS;
    *aux = 0;
    if (!reference) {
        if (from_eye) {
            const double *e = sc->eye_prim + k * EYE_COLS;
            if (!sphere_meets_ray_rel(e[0], e[1], e[2], e[3], pf[PF_CR2], dx, dy, dz, dd)) return INFINITY;
        } else if (!sphere_meets_ray(pf[PF_CX], pf[PF_CX + 1], pf[PF_CX + 2], pf[PF_CR2], ox, oy, oz, dx, dy, dz,
                                     dd)) {
            return INFINITY;
        }
    }
    int64_t kind = sc->pi[k * PI_COLS + PI_KIND];
    if (kind == KIND_TUBE) return tube_hit(sc, k, ox, oy, oz, dx, dy, dz, tmin, tmax, any_hit, reference, aux);
    double l[3], e[3];
    if (from_eye && !reference) {
        l[0] = pf[PF_EYE];
        l[1] = pf[PF_EYE + 1];
        l[2] = pf[PF_EYE + 2];
    } else {
        to_local_point(pf, ox, oy, oz, l);
    }
    to_local_dir(pf, dx, dy, dz, e);
    int known;
    double t = local_intersect(kind, pf[PF_P0], pf[PF_P1], l, e, tmin, aux, &known);
    if (!known) report(sc, ERR_KIND);
    return t;
}

/* At a world hit p on primitive k: unit world normal n, object-space point l, (u, v). */
static inline void surface(Scene *sc, int64_t k, int64_t aux, double px, double py, double pz, double n[3],
                           double l[3], double *u, double *v) {
    const double *pf = sc->pf + k * PF_COLS;
    const int64_t *pi = sc->pi + k * PI_COLS;
    int64_t kind = pi[PI_KIND];
    int need_uv = pi[PI_NEEDS_UV] != 0;
    to_local_point(pf, px, py, pz, l);
    double m[3];
    if (kind == KIND_TUBE) {
        tube_surface(sc, k, aux, px, py, pz, n, u, v);
        return;
    }
    if (!local_surface(kind, pf[PF_P0], pf[PF_P1], aux, l, need_uv, m, u, v)) {
        report(sc, ERR_KIND);
        n[0] = n[1] = n[2] = 0.0;
        return;
    }
    if (kind == KIND_PLANE) { /* a plane's world normal is constant: stored once (packed.flatten) */
        n[0] = pf[PF_NRM];
        n[1] = pf[PF_NRM + 1];
        n[2] = pf[PF_NRM + 2];
        return;
    }
    /* inverse transpose: n_world = m @ inverse[:3, :3] */
    double nx = m[0] * pf[0] + m[1] * pf[4] + m[2] * pf[8];
    double ny = m[0] * pf[1] + m[1] * pf[5] + m[2] * pf[9];
    double nz = m[0] * pf[2] + m[1] * pf[6] + m[2] * pf[10];
    double inv = 1.0 / pmax(sqrt(nx * nx + ny * ny + nz * nz), 1e-300);
    n[0] = nx * inv;
    n[1] = ny * inv;
    n[2] = nz * inv;
}

/* --------------------------------------------------------------------------- hierarchy queries */

/* The closest hits of a pixel's sample rays from the eye over the candidates cand[:ncand]
 * (ascending; cand NULL: every primitive), taken candidate by candidate so that a candidate's data
 * and kind stay the same through the inner loop; a strictly closer hit replaces, so the first
 * primitive wins a tie: best (inf: none), prim (-1: none), aux per sample. */
static inline void closest_of_pixel(Scene *sc, const int64_t *cand, int64_t ncand, int64_t spp, double ox, double oy,
                                    double oz, const double *restrict rx, const double *restrict ry,
                                    const double *restrict rz, int reference, double *restrict best,
                                    int64_t *restrict prim, int64_t *restrict aux) {
    for (int64_t s = 0; s < spp; s++) {
        best[s] = INFINITY;
        prim[s] = -1;
        aux[s] = 0;
    }
    for (int64_t j = 0; j < ncand; j++) {
        int64_t k = cand ? cand[j] : j;
        for (int64_t s = 0; s < spp; s++) {
            int64_t a;
            /* |d|² again for each candidate: cheaper than storing it once a ray and loading it back */
            double dx = rx[s], dy = ry[s], dz = rz[s], dd = dx * dx + dy * dy + dz * dz;
            double t = hit_prim(sc, k, ox, oy, oz, dx, dy, dz, dd, TMIN, INFINITY, 0, 1, reference, &a);
            if (t < best[s]) {
                best[s] = t;
                prim[s] = k;
                aux[s] = a;
            }
        }
    }
}

/* The sphere (c, r) comes within r + R of the segment from q to s: (q − c) + λ(s − q), λ in [0, 1],
 * nearest to c (qs = s − q, qs2 = |qs|² > 0). A NaN (coordinates whose squares overflow) counts as
 * near: a primitive is only ever left out of a list when it certainly cannot block. */
static inline int near_segment(const double *c, double r, double qx, double qy, double qz, double sx, double sy,
                               double sz, double qs2, double R) {
    double wx = c[0] - qx, wy = c[1] - qy, wz = c[2] - qz;
    double lam = pmin(pmax((wx * sx + wy * sy + wz * sz) / qs2, 0.0), 1.0);
    double ex = wx - lam * sx, ey = wy - lam * sy, ez = wz - lam * sz, reach = r + R;
    return !(ex * ex + ey * ey + ez * ez > reach * reach);
}

/* What a walk of the hierarchy looks for: the closest hit of a ray from the eye, any blocker of a
 * shadow ray, the primitives whose culling sphere meets a pixel's cone from the eye, or those within
 * a capsule around a segment. Each has its node test (a subtree whose sphere fails it holds nothing
 * the query wants) and its leaf step (node_meets, leaf_step: the one switch on the kind). */
enum { Q_CLOSEST, Q_ANY, Q_CONE, Q_CAPSULE };

typedef struct {
    int kind;
    double ox, oy, oz, dx, dy, dz, dd, tmax; /* Q_CLOSEST (o the eye), Q_ANY: the ray, t < tmax */
    int64_t skip, first;                     /* Q_ANY: primitives the caller tried or ruled out */
    double ax, ay, az;                       /* Q_CONE: the cone's axis (half-angle: the render's) */
    double qx, qy, qz, sx, sy, sz, qs2, R;   /* Q_CAPSULE: from q along s (|s|² = qs2), radius R */
    double best;                             /* Q_CLOSEST, Q_ANY: the hit found ... */
    int64_t prim, aux;                       /* ... on this primitive (-1: none) */
    int64_t *cand, n;                        /* Q_CONE (ascending), Q_CAPSULE (any order): the list */
} Query;

static inline __attribute__((always_inline)) int node_meets(Scene *sc, int64_t m, const Query *q) {
    const double *nf = sc->node_f + m * 4;
    const double *e = sc->eye_node + m * EYE_COLS;
    switch (q->kind) {
    case Q_CLOSEST: return sphere_meets_ray_rel(e[0], e[1], e[2], e[3], nf[3], q->dx, q->dy, q->dz, q->dd);
    case Q_ANY: return sphere_meets_ray(nf[0], nf[1], nf[2], nf[3], q->ox, q->oy, q->oz, q->dx, q->dy, q->dz, q->dd);
    case Q_CONE: return eye_meets_cone(e, nf[3], q->ax, q->ay, q->az);
    case Q_CAPSULE: return near_segment(nf, sqrt(nf[3]), q->qx, q->qy, q->qz, q->sx, q->sy, q->sz, q->qs2, q->R);
    }
    report(sc, ERR_KIND); /* a query of no kind above: reported, and the walk finds nothing */
    return 0;
}

/* Primitive k of a leaf the walk reached: 1 when the query has its answer (stop). */
static inline __attribute__((always_inline)) int leaf_step(Scene *sc, int64_t k, Query *q) {
    int64_t a;
    switch (q->kind) {
    case Q_CLOSEST: {
        double t = hit_prim(sc, k, q->ox, q->oy, q->oz, q->dx, q->dy, q->dz, q->dd, TMIN, q->tmax, 0, 1, 0, &a);
        if (t < q->best || (t == q->best && q->prim >= 0 && k < q->prim)) {
            q->best = t;
            q->prim = k;
            q->aux = a;
        }
        return 0;
    }
    case Q_ANY: {
        if (k == q->skip || k == q->first) return 0;
        double t = hit_prim(sc, k, q->ox, q->oy, q->oz, q->dx, q->dy, q->dz, q->dd, TMIN, q->tmax, 1, 0, 0, &a);
        if (t < q->tmax) {
            q->best = t;
            q->prim = k;
            q->aux = a;
            return 1;
        }
        return 0;
    }
    case Q_CONE: {
        const double *pf = sc->pf + k * PF_COLS;
        if (eye_meets_cone(sc->eye_prim + k * EYE_COLS, pf[PF_CR2], q->ax, q->ay, q->az)) {
            int64_t i = q->n++; /* insertion into the ascending list */
            while (i > 0 && q->cand[i - 1] > k) {
                q->cand[i] = q->cand[i - 1];
                i--;
            }
            q->cand[i] = k;
        }
        return 0;
    }
    case Q_CAPSULE: {
        const double *pf = sc->pf + k * PF_COLS;
        if (near_segment(pf + PF_CX, sqrt(pf[PF_CR2]), q->qx, q->qy, q->qz, q->sx, q->sy, q->sz, q->qs2, q->R))
            q->cand[q->n++] = k;
        return 0;
    }
    }
    report(sc, ERR_KIND);
    return 1;
}

/* The one walk of the hierarchy, depth first, left before right, for any query. Inlined into each
 * query's function (always_inline, walk too), so that the kind is a constant there and each switch
 * folds away: a walk through a kind decided at run time cost 15 % of a 4K render, 12 % at spp 1. */
static inline __attribute__((always_inline)) void traverse(Scene *sc, int64_t *stack, Query *q) {
    int top = 0;
    stack[0] = 0;
    while (top >= 0) {
        int64_t m = stack[top--];
        const int64_t *ni = sc->node_i + m * 4;
        if (!node_meets(sc, m, q)) continue;
        int64_t count = ni[1];
        if (count > 0 || ni[2] < 0) {
            for (int64_t j = ni[0]; j < ni[0] + count; j++)
                if (leaf_step(sc, sc->order[j], q)) return;
            continue;
        }
        if (top + 2 >= STACK) {
            report(sc, ERR_STACK);
            return;
        }
        stack[top + 1] = ni[3];
        stack[top + 2] = ni[2];
        top += 2;
    }
}

/* shadow = 0: the closest hit from the eye o, t < tmax, ties to the lower primitive index as in a
 * loop over every primitive (the spheres seen from o are Scene.eye_node); shadow = 1: the first
 * blocker met, t < tmax, primitives `skip` and `first` left out. t, *prim (-1: none), *aux. */
static inline __attribute__((always_inline)) double walk(Scene *sc, int64_t *stack, double ox, double oy,
                                                          double oz, double dx, double dy, double dz, double tmax,
                                                          int shadow, int64_t skip, int64_t first, int64_t *prim,
                                                          int64_t *aux) {
    Query q = {.kind = shadow ? Q_ANY : Q_CLOSEST, .ox = ox, .oy = oy, .oz = oz, .dx = dx, .dy = dy, .dz = dz,
               .dd = dx * dx + dy * dy + dz * dz, .tmax = tmax, .skip = skip, .first = first, .best = tmax,
               .prim = -1, .aux = 0};
    traverse(sc, stack, &q);
    *prim = q.prim;
    *aux = q.aux;
    return q.prim >= 0 ? q.best : tmax;
}

/* The primitives that can block a shadow ray of one pixel (shadow_lists): for light li, the n[li]
 * primitives at list + li · n_prim, or n[li] < 0: no list (every primitive may). */
typedef struct {
    const int64_t *list, *n;
} Blockers;

/* A shadow ray to light li: something strictly between TMIN and tmax. The answer does not depend on
 * the order of the tests, so the fast variant tries the primitive that blocked light li last time
 * (last[li]) first, then the others, those of the pixel's list where it has one (bl, may be NULL)
 * or else through the hierarchy, and `skip` (a convex primitive the ray leaves, which it cannot
 * meet again) not at all; the reference variant takes every primitive's closest hit in order. */
static inline int occluded(Scene *sc, int64_t *stack, int64_t *last, const Blockers *bl, int64_t li, int64_t skip,
                           double ox, double oy, double oz, double dx, double dy, double dz, double tmax,
                           int reference) {
    int64_t a, k;
    double dd = dx * dx + dy * dy + dz * dz;
    if (reference) {
        for (k = 0; k < sc->n_prim; k++)
            if (hit_prim(sc, k, ox, oy, oz, dx, dy, dz, dd, TMIN, tmax, 0, 0, 1, &a) < tmax) return 1;
        return 0;
    }
    int64_t first = last[li];
    if (first >= 0 && first != skip &&
        hit_prim(sc, first, ox, oy, oz, dx, dy, dz, dd, TMIN, tmax, 1, 0, 0, &a) < tmax)
        return 1;
    if (bl && bl->n[li] >= 0) {
        const int64_t *list = bl->list + li * sc->n_prim;
        for (int64_t j = 0; j < bl->n[li]; j++) {
            k = list[j];
            if (k == skip || k == first) continue;
            if (hit_prim(sc, k, ox, oy, oz, dx, dy, dz, dd, TMIN, tmax, 1, 0, 0, &a) < tmax) {
                last[li] = k;
                return 1;
            }
        }
        return 0;
    }
    walk(sc, stack, ox, oy, oz, dx, dy, dz, tmax, 1, skip, first, &k, &a);
    if (k >= 0) {
        last[li] = k;
        return 1;
    }
    return 0;
}

/* The primitives whose culling sphere meets the cone, ascending, into cand (the list a loop over
 * every primitive gives: the only ones a sample ray of the pixel can hit); how many. The cone is
 * the eye's, its half-angle the render's (spheres and thresholds: Scene.eye_node, eye_prim). */
static inline int64_t cone_candidates(Scene *sc, int64_t *cand, int64_t *stack, double ax, double ay, double az) {
    Query q = {.kind = Q_CONE, .ax = ax, .ay = ay, .az = az, .cand = cand, .n = 0};
    traverse(sc, stack, &q);
    return q.n;
}

/* The primitives whose culling sphere comes within R of the segment from q to c, into cand; how
 * many (any order: a shadow query's answer does not depend on it). Every segment from q to a point
 * of the sphere (c, R) lies in that capsule: its point at fraction λ is within λR of the axis. */
static inline int64_t capsule_from(Scene *sc, int64_t *cand, int64_t *stack, double qx, double qy, double qz,
                                   double cx, double cy, double cz, double R) {
    Query q = {.kind = Q_CAPSULE, .qx = qx, .qy = qy, .qz = qz, .sx = cx - qx, .sy = cy - qy, .sz = cz - qz,
               .R = R, .cand = cand, .n = 0};
    q.qs2 = q.sx * q.sx + q.sy * q.sy + q.sz * q.sz;
    if (!(q.qs2 > 0.0)) { /* the light at the centre: a capsule of length 0, a sphere of radius R */
        q.sx = q.sy = q.sz = 0.0;
        q.qs2 = 1.0;
    }
    traverse(sc, stack, &q);
    return q.n;
}

/* A pixel's shadow candidates (Blockers): every shadow ray of the pixel starts within a sphere S
 * around its hits p = e + t·d (the points shade computes), grown by the largest offset shade gives
 * an origin, SHADOW_EPS·(1 + max |p_i|), and a relative 1e-9 for round-off; it runs from there to
 * the light q, so it lies in the capsule of S's radius around the segment from q to S's centre,
 * and only a primitive whose culling sphere meets that capsule can block it. */
static void shadow_lists(Scene *sc, int64_t *stack, int64_t spp, const int64_t *hit_k, const double *hit_t,
                         const double *rx, const double *ry, const double *rz, double ex, double ey, double ez,
                         int64_t *list, int64_t *n) {
    double sx = 0.0, sy = 0.0, sz = 0.0, big = 0.0;
    int64_t hits = 0;
    for (int64_t k = 0; k < spp; k++) {
        if (hit_k[k] < 0) continue;
        double px = ex + hit_t[k] * rx[k], py = ey + hit_t[k] * ry[k], pz = ez + hit_t[k] * rz[k];
        sx += px;
        sy += py;
        sz += pz;
        big = pmax(big, pmax(pmax(fabs(px), fabs(py)), fabs(pz)));
        hits++;
    }
    for (int64_t li = 0; li < sc->n_light; li++) n[li] = -1;
    if (hits == 0 || !isfinite(sx + sy + sz)) return;
    double cx = sx / (double)hits, cy = sy / (double)hits, cz = sz / (double)hits, r2 = 0.0;
    for (int64_t k = 0; k < spp; k++) {
        if (hit_k[k] < 0) continue;
        double px = ex + hit_t[k] * rx[k] - cx, py = ey + hit_t[k] * ry[k] - cy, pz = ez + hit_t[k] * rz[k] - cz;
        r2 = pmax(r2, px * px + py * py + pz * pz);
    }
    double R = (sqrt(r2) + SHADOW_EPS * (1.0 + big)) * (1.0 + 1e-9);
    for (int64_t li = 0; li < sc->n_light; li++) {
        const double *q = sc->lights + li * 6;
        n[li] = capsule_from(sc, list + li * sc->n_prim, stack, q[0], q[1], q[2], cx, cy, cz, R);
    }
}

/* --------------------------------------------------------------------------- sampling */
/* spp = 1 samples the pixel centre; otherwise a pixel's samples are stratified on an nx × ny grid and
 * jittered inside their cell by a hash of (column, row, sample index, seed): a pixel gets the same
 * samples whatever the thread or row order. */

static inline uint32_t hash_u32(uint32_t x) { /* lowbias32 (unsigned 32-bit arithmetic wraps mod 2³²) */
    x ^= x >> 16;
    x *= 0x7FEB352Du;
    x ^= x >> 15;
    x *= 0x846CA68Bu;
    x ^= x >> 16;
    return x;
}

/* The jitter in (0, 1) of sample k of pixel (ix, iy) on one axis; salt is phong.salt(axis, seed). The
 * key is formed mod 2³² (the low 32 bits of the 64-bit products the kernel first used, the same
 * numbers), and h converts through int32 (h − 2³¹ is exact), so that a loop over k vectorises (SSE2
 * converts signed int32 only). */
static inline double uniform(int64_t ix, int64_t iy, int64_t k, uint64_t salt) {
    uint32_t key = ((uint32_t)iy * 0x9E3779B1u) ^ ((uint32_t)ix * 0x85EBCA77u) ^ ((uint32_t)k * 0xC2B2AE3Du) ^
                   (uint32_t)salt;
    uint32_t h = hash_u32(hash_u32(key));
    return ((double)(int32_t)(h ^ 0x80000000u) + 2147483648.5) * 0x1p-32; /* (h + 0.5) / 2³², exactly */
}

/* --------------------------------------------------------------------------- shading (phong.py) */

static inline void diffuse_of(Scene *sc, int64_t st, double u, double v, const double l[3], double kd[3]) {
    const int64_t *si = sc->si + st * 2;
    const double *sf = sc->sf + st * SF_COLS;
    if (si[0] == ST_TEXTURE) {
        if (!procedural(si[1], u, v, l[0], l[1], l[2], sf[SF_SCALE], kd)) report(sc, ERR_TEXTURE);
    } else if (si[0] == ST_PICTURE) {
        picture(sc->pixels, sc->meta, si[1], u, v, sf[SF_SCALE], kd);
    } else {
        kd[0] = sf[SF_KD];
        kd[1] = sf[SF_KD + 1];
        kd[2] = sf[SF_KD + 2];
    }
}

static inline void colour(const double *sf, const double kd[3], const double *amb, const double diff[3],
                          const double spec[3], double out[3]) {
    for (int c = 0; c < 3; c++) out[c] = sf[SF_KE + c] + kd[c] * (amb[c] + diff[c]) + sf[SF_KS + c] * spec[c];
}

/* 0 where ks = 0 and n >= 0: then ks·Σ rad·rvⁿ is exactly 0 and pow can be skipped. */
static inline int needs_spec(const double *sf) {
    return sf[SF_KS] != 0.0 || sf[SF_KS + 1] != 0.0 || sf[SF_KS + 2] != 0.0 || sf[SF_N] < 0.0;
}

/* The Phong colour of one unit ray whose closest hit (t, primitive k >= 0, aux) is known. The
 * reference variant evaluates every term of every light; the fast one skips terms that are exactly
 * zero (and the shadow rays they would need). */
static void shade(Scene *sc, int64_t *stack, int64_t *last, const Blockers *bl, double t, int64_t k, int64_t aux,
                  double ox, double oy, double oz, double dx, double dy, double dz, int reference, double out[3]) {
    double px = ox + t * dx, py = oy + t * dy, pz = oz + t * dz;
    double n[3], l[3], u, v;
    surface(sc, k, aux, px, py, pz, n, l, &u, &v);
    double nx = n[0], ny = n[1], nz = n[2];
    double vx = -dx, vy = -dy, vz = -dz;
    if (nx * vx + ny * vy + nz * vz < 0.0) { /* two-sided: the normal faces the viewer */
        nx = -nx;
        ny = -ny;
        nz = -nz;
    }
    const int64_t *pi = sc->pi + k * PI_COLS;
    int64_t sa = pi[PI_STATE_A], sb = pi[PI_STATE_B];
    const double *sfa = sc->sf + sa * SF_COLS;
    const double *sfb = sb >= 0 ? sc->sf + sb * SF_COLS : NULL;
    int spec_a = reference || needs_spec(sfa);
    int spec_b = sb >= 0 && (reference || needs_spec(sfb));
    double na = sfa[SF_N];
    double nb = sb >= 0 ? sfb[SF_N] : 0.0;
    /* a shadowed light adds 0·rvⁿ = 0 to the sums, except where rvⁿ is inf (n < 0, rv = 0) */
    int dark_adds_nothing = !reference && na >= 0.0 && nb >= 0.0;
    /* a light behind the surface (N·L <= 0) gives max(N·L, 0) = 0 and rv = 0, so it adds nothing either
     * (no shadow ray needed) unless a state that uses its specular term has n <= 0 (0⁰ = 1) */
    int back_adds_nothing = !reference && (!spec_a || na > 0.0) && (!spec_b || nb > 0.0);
    int convex = pi[PI_CONVEX] != 0;
    double diff[3] = {0.0, 0.0, 0.0}, spa[3] = {0.0, 0.0, 0.0}, spb[3] = {0.0, 0.0, 0.0};
    double off = SHADOW_EPS * (1.0 + pmax(pmax(fabs(px), fabs(py)), fabs(pz)));
    for (int64_t li = 0; li < sc->n_light; li++) {
        const double *lt = sc->lights + li * 6;
        double qx = lt[0], qy = lt[1], qz = lt[2];
        double tx = qx - px, ty = qy - py, tz = qz - pz;
        double dist2 = tx * tx + ty * ty + tz * tz;
        double dist = sqrt(pmax(dist2, 1e-300));
        double id = 1.0 / dist, ldx = tx * id, ldy = ty * id, ldz = tz * id;
        double ndl = nx * ldx + ny * ldy + nz * ldz;
        if (ndl <= 0.0 && back_adds_nothing) continue;
        double f = sc->falloff == FALLOFF_NONE ? 1.0 : 1.0 / pmax(dist2, 1e-12);
        double rr = lt[3] * f, rg = lt[4] * f, rb = lt[5] * f;
        if (sc->shadows) {
            double side = ndl > 0.0 ? 1.0 : (ndl < 0.0 ? -1.0 : 0.0);
            double so = side * off;
            double sx = px + so * nx, sy = py + so * ny, sz = pz + so * nz;
            /* a ray leaving a convex primitive toward the light's side cannot meet it again */
            int64_t skip = (convex && ndl > 0.0 && !reference) ? k : -1;
            if (occluded(sc, stack, last, bl, li, skip, sx, sy, sz, qx - sx, qy - sy, qz - sz, SHADOW_TMAX,
                         reference)) {
                if (dark_adds_nothing) continue;
                rr = rg = rb = 0.0;
            }
        }
        double m = pmax(ndl, 0.0);
        diff[0] += rr * m;
        diff[1] += rg * m;
        diff[2] += rb * m;
        double rv = 0.0;
        if (ndl > 0.0)
            rv = pmax((2.0 * ndl * nx - ldx) * vx + (2.0 * ndl * ny - ldy) * vy + (2.0 * ndl * nz - ldz) * vz,
                      0.0);
        if (spec_a) {
            double e = pow(rv, na);
            spa[0] += rr * e;
            spa[1] += rg * e;
            spa[2] += rb * e;
        }
        if (spec_b) {
            double e = pow(rv, nb);
            spb[0] += rr * e;
            spb[1] += rg * e;
            spb[2] += rb * e;
        }
    }
    double kd[3], ca[3];
    diffuse_of(sc, sa, u, v, l, kd);
    colour(sfa, kd, sc->amb, diff, spa, ca);
    if (sb < 0) {
        out[0] = ca[0];
        out[1] = ca[1];
        out[2] = ca[2];
        return;
    }
    double cb[3];
    diffuse_of(sc, sb, u, v, l, kd);
    colour(sfb, kd, sc->amb, diff, spb, cb);
    double w = sc->pf[k * PF_COLS + PF_W];
    for (int c = 0; c < 3; c++) out[c] = (1.0 - w) * ca[c] + w * cb[c];
}

/* --------------------------------------------------------------------------- rows and threads */

typedef struct {
    Scene *sc;
    float *image;
    int64_t width, height;
    int64_t spp, nx, ny;
    uint64_t salt_x, salt_y;
    int64_t next_row; /* the next row a thread takes (atomic) */
} Job;

/* One thread's scratch: a pixel's candidate list, its shadow candidates per light (Blockers), the
 * last blocker per light, the walk's stack, and a pixel's samples: their strata (k mod nx, k div
 * nx, the same for every pixel), jitters, ray directions (one array per axis, so that the loops
 * over them vectorise) and hits. */
typedef struct {
    int64_t *cand, *blockers, *n_blockers, *last, *stack, *hit_k, *hit_aux;
    double *st_x, *st_y, *u_x, *u_y, *ray_x, *ray_y, *ray_z, *hit_t;
} Scratch;

static int scratch_init(Scratch *s, const Job *job) {
    int64_t n = job->sc->n_prim > 0 ? job->sc->n_prim : 1, spp = job->spp;
    s->cand = malloc(sizeof(int64_t) * n);
    s->blockers = malloc(sizeof(int64_t) * (size_t)n * (size_t)(job->sc->n_light + 1));
    s->n_blockers = malloc(sizeof(int64_t) * (job->sc->n_light + 1));
    s->last = malloc(sizeof(int64_t) * (job->sc->n_light + 1));
    s->stack = malloc(sizeof(int64_t) * STACK);
    s->hit_k = malloc(sizeof(int64_t) * spp);
    s->hit_aux = malloc(sizeof(int64_t) * spp);
    double **rows[] = {&s->st_x, &s->st_y, &s->u_x, &s->u_y, &s->ray_x, &s->ray_y, &s->ray_z, &s->hit_t};
    int ok = s->cand && s->blockers && s->n_blockers && s->last && s->stack && s->hit_k && s->hit_aux;
    for (size_t i = 0; i < sizeof rows / sizeof rows[0]; i++) {
        *rows[i] = malloc(sizeof(double) * spp);
        ok = ok && *rows[i];
    }
    if (!ok) return 0;
    for (int64_t k = 0; k < spp; k++) {
        s->st_x[k] = (double)(k % job->nx);
        s->st_y[k] = (double)(k / job->nx);
    }
    return 1;
}

static void scratch_free(Scratch *s) {
    free(s->cand);
    free(s->blockers);
    free(s->n_blockers);
    free(s->last);
    free(s->stack);
    free(s->hit_k);
    free(s->hit_aux);
    double *rows[] = {s->st_x, s->st_y, s->u_x, s->u_y, s->ray_x, s->ray_y, s->ray_z, s->hit_t};
    for (size_t i = 0; i < sizeof rows / sizeof rows[0]; i++) free(rows[i]);
}

/* The half-angle of a pixel's cone of sample rays, doubled for safety: sin θ <= δ / distance for a
 * view-plane offset δ (at most half the pixel diagonal), and the plane is >= distance away. */
static inline double cone_alpha(const double *cam) { return 2.0 * (0.5 * sqrt(2.0) / cam[13]) / cam[12] + 1e-6; }

/* What the sample directions of a render share: the camera (CAM_COLS) and the strata's reciprocals,
 * as values (the loops below then read no memory that they write). */
typedef struct {
    double b[9], dist, inv_scale, hw, hh, inv_nx, inv_ny;
} SampleView;

static inline SampleView sample_view(const double *cam, int64_t nx, int64_t ny) {
    SampleView v;
    for (int i = 0; i < 9; i++) v.b[i] = cam[3 + i];
    v.dist = cam[12];
    v.inv_scale = 1.0 / cam[13];
    v.hw = cam[14];
    v.hh = cam[15];
    v.inv_nx = 1.0 / (double)nx;
    v.inv_ny = 1.0 / (double)ny;
    return v;
}

/* The jitters of pixel (ix, iy)'s samples k = 0..spp-1 on one axis (uniform), in one loop that
 * vectorises. */
static inline void jitters(int64_t ix, int64_t iy, int64_t spp, uint64_t salt, double *restrict u) {
    for (int64_t k = 0; k < spp; k++) u[k] = uniform(ix, iy, k, salt);
}

/* The unit world directions (rx, ry, rz) of pixel (ix, iy)'s samples: sample k at (st_x + u_x) / nx,
 * (st_y + u_y) / ny inside the pixel, through the view plane at the camera's distance. One loop that
 * vectorises (the arrays are distinct: restrict). */
static inline void directions(const SampleView *v, int64_t ix, int64_t iy, int64_t spp,
                              const double *restrict st_x, const double *restrict st_y,
                              const double *restrict u_x, const double *restrict u_y, double *restrict rx,
                              double *restrict ry, double *restrict rz) {
    const double b0 = v->b[0], b1 = v->b[1], b2 = v->b[2], b3 = v->b[3], b4 = v->b[4], b5 = v->b[5], b6 = v->b[6],
                 b7 = v->b[7], b8 = v->b[8], dist = v->dist, inv_scale = v->inv_scale, hw = v->hw, hh = v->hh,
                 inv_nx = v->inv_nx, inv_ny = v->inv_ny;
    for (int64_t k = 0; k < spp; k++) {
        double fx = (st_x[k] + u_x[k]) * inv_nx, fy = (st_y[k] + u_y[k]) * inv_ny;
        double y = (hw - ((double)ix + fx)) * inv_scale;
        double z = (hh - ((double)iy + fy)) * inv_scale;
        double inv = 1.0 / sqrt(dist * dist + y * y + z * z);
        double cx = dist * inv, cy = y * inv, cz = z * inv;
        rx[k] = cx * b0 + cy * b1 + cz * b2;
        ry[k] = cx * b3 + cy * b4 + cz * b5;
        rz[k] = cx * b6 + cy * b7 + cz * b8;
    }
}

/* Fill image row `row` with the box-filter mean of spp samples per pixel. reference: no per-pixel
 * candidate lists, no hierarchy, no culling, every shading term. */
static void render_row(const Job *job, Scratch *s, int64_t row) {
    Scene *sc = job->sc;
    const double *cam = sc->cam, *bg = sc->bg;
    int reference = sc->reference;
    int64_t width = job->width, spp = job->spp, nx = job->nx, ny = job->ny;
    double ex = cam[0], ey = cam[1], ez = cam[2];
    double dist = cam[12], scale = cam[13], hw = cam[14], hh = cam[15];
    double alpha = cone_alpha(cam);
    SampleView view = sample_view(cam, nx, ny);
    for (int64_t i = 0; i < sc->n_light; i++) s->last[i] = -1;
    float *out = job->image + row * width * 3;
    for (int64_t col = 0; col < width; col++) {
        int listed = spp >= 4 && alpha < 1.0 && !reference; /* several samples share the pixel's list */
        int64_t ncand = sc->n_prim;
        if (listed) {
            double y = (hw - ((double)col + 0.5)) / scale;
            double z = (hh - ((double)row + 0.5)) / scale;
            double inv = 1.0 / sqrt(dist * dist + y * y + z * z); /* the cone's axis (its margin: cone_alpha) */
            double cx = dist * inv, cy = y * inv, cz = z * inv;
            ncand = cone_candidates(sc, s->cand, s->stack, cx * cam[3] + cy * cam[4] + cz * cam[5],
                                    cx * cam[6] + cy * cam[7] + cz * cam[8],
                                    cx * cam[9] + cy * cam[10] + cz * cam[11]);
            if (ncand == 0) { /* no sample ray can hit anything: every sample is the background */
                double sr = 0.0, sg = 0.0, sb = 0.0;
                for (int64_t k = 0; k < spp; k++) { /* the same sum as below, without the rays */
                    sr += bg[0];
                    sg += bg[1];
                    sb += bg[2];
                }
                out[col * 3] = (float)(sr / (double)spp);
                out[col * 3 + 1] = (float)(sg / (double)spp);
                out[col * 3 + 2] = (float)(sb / (double)spp);
                continue;
            }
        }
        /* a pixel's samples go through short loops (jitters, directions, hits, shading): the first two
         * vectorise, and independent iterations of the others overlap in the CPU */
        double *rx = s->ray_x, *ry = s->ray_y, *rz = s->ray_z;
        if (spp == 1) { /* the pixel centre */
            s->u_x[0] = s->u_y[0] = 0.5;
        } else {
            jitters(col, row, spp, job->salt_x, s->u_x);
            jitters(col, row, spp, job->salt_y, s->u_y);
        }
        directions(&view, col, row, spp, s->st_x, s->st_y, s->u_x, s->u_y, rx, ry, rz);
        if (listed || reference)
            closest_of_pixel(sc, listed ? s->cand : NULL, ncand, spp, ex, ey, ez, rx, ry, rz, reference, s->hit_t,
                             s->hit_k, s->hit_aux);
        else
            for (int64_t k = 0; k < spp; k++)
                s->hit_t[k] = walk(sc, s->stack, ex, ey, ez, rx[k], ry[k], rz[k], INFINITY, 0, -1, -1,
                                   &s->hit_k[k], &s->hit_aux[k]);
        /* several samples share the pixel's shadow candidates too */
        Blockers bl = {s->blockers, s->n_blockers};
        int lists = listed && sc->shadows && sc->n_light > 0;
        if (lists)
            shadow_lists(sc, s->stack, spp, s->hit_k, s->hit_t, rx, ry, rz, ex, ey, ez, s->blockers, s->n_blockers);
        double sr = 0.0, sg = 0.0, sb = 0.0;
        for (int64_t k = 0; k < spp; k++) {
            double c[3];
            if (s->hit_k[k] >= 0) {
                shade(sc, s->stack, s->last, lists ? &bl : NULL, s->hit_t[k], s->hit_k[k], s->hit_aux[k], ex, ey, ez,
                      rx[k], ry[k], rz[k], reference, c);
            } else {
                c[0] = bg[0];
                c[1] = bg[1];
                c[2] = bg[2];
            }
            sr += c[0];
            sg += c[1];
            sb += c[2];
        }
        out[col * 3] = (float)(sr / (double)spp);
        out[col * 3 + 1] = (float)(sg / (double)spp);
        out[col * 3 + 2] = (float)(sb / (double)spp);
    }
}

/* A thread's work: take the next undrawn row until none is left (rows cost very different amounts,
 * sky against floor, so they are handed out one at a time rather than in fixed blocks). */
static void *render_rows(void *arg) {
    Job *job = arg;
    Scratch s;
    if (!scratch_init(&s, job)) {
        report(job->sc, ERR_MEMORY);
        scratch_free(&s);
        return NULL;
    }
    for (;;) {
        int64_t row = __atomic_fetch_add(&job->next_row, 1, __ATOMIC_RELAXED);
        if (row >= job->height || __atomic_load_n(&job->sc->error, __ATOMIC_RELAXED)) break;
        render_row(job, &s, row);
    }
    scratch_free(&s);
    return NULL;
}

/* Draw the whole image on `threads` threads: the calling one and threads - 1 started here and joined
 * before returning, so no thread outlives a render (a forked film worker inherits none). */
static void render_image(Job *job, int threads) {
    enum { MAX_THREADS = 256 };
    pthread_t ids[MAX_THREADS];
    int started = 0;
    Scene *sc = job->sc;
    /* every culling sphere seen from the eye, once (rays from the eye would each compute the same) */
    double alpha = cone_alpha(sc->cam), cos_a = cos(alpha), sin_a = sin(alpha);
    double *eye = malloc(sizeof(double) * EYE_COLS * (size_t)(sc->n_prim + sc->n_node + 1));
    if (!eye) {
        report(sc, ERR_MEMORY);
        return;
    }
    for (int64_t k = 0; k < sc->n_prim; k++)
        eye_sphere(sc->pf + k * PF_COLS + PF_CX, sc->cam[0], sc->cam[1], sc->cam[2], cos_a, sin_a, eye + k * EYE_COLS);
    for (int64_t m = 0; m < sc->n_node; m++)
        eye_sphere(sc->node_f + m * 4, sc->cam[0], sc->cam[1], sc->cam[2], cos_a, sin_a,
                   eye + (sc->n_prim + m) * EYE_COLS);
    sc->eye_prim = eye;
    sc->eye_node = eye + sc->n_prim * EYE_COLS;
    if (threads > MAX_THREADS) threads = MAX_THREADS;
    if (threads > job->height) threads = (int)job->height;
    for (int i = 1; i < threads; i++) {
        if (pthread_create(&ids[started], NULL, render_rows, job) != 0) break; /* fewer threads, same image */
        started++;
    }
    render_rows(job);
    for (int i = 0; i < started; i++) pthread_join(ids[i], NULL);
    sc->eye_prim = sc->eye_node = NULL;
    free(eye);
}

#include "kernel_module.c"
