/* The render kernel's common definitions: the packed array layouts (the one definition; Python reads
 * them from the extension, fdd_engine/shapes/layout.py), the scene the kernel reads, and the small
 * numeric helpers every part shares. Included once, by kernel.c (docs/render.md, "Kernels"). */
#ifndef FDD_KERNEL_H
#define FDD_KERNEL_H

#include <math.h>
#include <stdint.h>
#include <stddef.h>

/* prim_i columns (int64) */
enum { PI_KIND, PI_SEG0, PI_NSEG, PI_CHUNK0, PI_NCHUNK, PI_STATE_A, PI_STATE_B, PI_NEEDS_UV, PI_CONVEX,
       PI_COLS };
/* prim_f columns (float64): 0..11 the inverse world matrix rows 0-2 (row-major 3 x 4), the shape's two
 * parameters, the blend weight, a tube's bounding sphere, the culling sphere (centre, squared radius),
 * the eye in the primitive's CS, a plane's world normal */
enum { PF_P0 = 12, PF_P1 = 13, PF_W = 14, PF_BX = 15, PF_BY = 16, PF_BZ = 17, PF_BR = 18, PF_CX = 19,
       PF_CR2 = 22, PF_EYE = 23, PF_NRM = 26, PF_COLS = 29 };
/* surface states: kinds, float columns */
enum { ST_COLOUR, ST_TEXTURE, ST_PICTURE };
enum { SF_KD = 0, SF_KS = 3, SF_KE = 6, SF_N = 9, SF_SCALE = 10, SF_COLS = 11 };
/* the kind codes of the drawable kinds: one per module of fdd_engine/shapes (KERNEL_ID there) */
enum { KIND_SPHERE = 0, KIND_CYLINDER = 1, KIND_PLANE = 2, KIND_TUBE = 3, KIND_TORUS = 4, N_KINDS = 5 };
/* light falloffs (fdd_engine.render.lights.FALLOFFS, in order) */
enum { FALLOFF_NONE = 0, FALLOFF_INVERSE_SQUARE = 1 };
/* segments per bounding sphere in a tube's first culling level; tube segment and chunk rows */
enum { TUBE_CHUNK = 8, SEG_COLS = 10, CHUNK_COLS = 4 };
/* bounding-sphere hierarchy: node_f (M, 4) centre, squared radius; node_i (M, 4) first, count, left, right */
enum { STACK = 64 };
/* camera row: eye (3), basis (9), distance, pixels per view-plane unit, W/2, H/2 */
enum { CAM_COLS = 16 };

/* error codes a kernel reports back to Python (never a default branch) */
enum { ERR_NONE = 0, ERR_KIND = 1, ERR_TEXTURE = 2, ERR_STACK = 3, ERR_MEMORY = 4, ERR_FALLOFF = 5 };

#define TMIN 1e-9
#define SHADOW_EPS 1e-6
#define SHADOW_TMAX (1.0 - 1e-9)
#define TWO_PI (2.0 * M_PI)

/* Everything one render (or one ray query) reads: borrowed pointers into the packed numpy arrays. */
typedef struct {
    const int64_t *pi;
    const double *pf;
    int64_t n_prim;
    const double *seg;
    const double *chunk;
    const double *node_f;
    const int64_t *node_i;
    int64_t n_node;
    const int64_t *order;
    const int64_t *si;
    const double *sf;
    const double *pixels;
    const int64_t *meta;
    const double *lights;
    int64_t n_light;
    const double *amb;
    const double *bg;
    const double *cam;
    int shadows;
    int falloff;
    int reference;
    /* the culling spheres of the primitives and of the hierarchy's nodes seen from the eye (kernel.c:
     * EYE_COLS), made by render_image for its rays from the eye */
    const double *eye_prim, *eye_node;
    int error; /* set (relaxed, any thread) when a kernel meets a code it does not know */
} Scene;

static inline void report(Scene *s, int code) { __atomic_store_n(&s->error, code, __ATOMIC_RELAXED); }

/* Python's min / max on two floats (the first argument wins unless the second is strictly
 * smaller / larger), as the kernels were first written */
static inline double pmin(double a, double b) { return b < a ? b : a; }
static inline double pmax(double a, double b) { return b > a ? b : a; }

/* numpy's float modulo (the sign of the divisor), which C fmod is not */
static inline double pymod(double a, double b) {
    double m = fmod(a, b);
    if (m != 0.0) {
        if ((b < 0.0) != (m < 0.0)) m += b;
    } else {
        m = copysign(0.0, b);
    }
    return m;
}

static inline double frac(double x) { return x - floor(x); }

/* Python's integer modulo (floored: the sign of the divisor) */
static inline int64_t imod(int64_t a, int64_t b) {
    int64_t r = a % b;
    return (r != 0 && ((r < 0) != (b < 0))) ? r + b : r;
}

#endif
