/* The bounded plane's kernel math (beside plane.py): a w × d rectangle (p0 × p1) in z = 0 of its CS,
 * centred. Included by fdd_engine/render/kernel.c. */

/* The hit t > tmin of the ray o + t·d (object CS, d not unit), inf where none; aux 0. */
static inline double plane_intersect(double w, double d, double ox, double oy, double oz, double dx,
                                     double dy, double dz, double tmin, int64_t *aux) {
    *aux = 0;
    double t = -oz / dz;
    double x = ox + t * dx;
    double y = oy + t * dy;
    if (isfinite(t) && t > tmin && fabs(x) <= w / 2 && fabs(y) <= d / 2) return t;
    return INFINITY;
}

/* Object-space normal (+z) and (u, v) = (x/w + 1/2, y/d + 1/2). The kernel takes the world normal a
 * plane stores (PF_NRM) instead of carrying m back. */
static inline void plane_surface(double w, double d, int64_t aux, double lx, double ly, double lz,
                                 int need_uv, double m[3], double *u, double *v) {
    (void)aux;
    (void)lz;
    *u = 0.0;
    *v = 0.0;
    if (need_uv) {
        *u = lx / w + 0.5;
        *v = ly / d + 0.5;
    }
    m[0] = 0.0;
    m[1] = 0.0;
    m[2] = 1.0;
}
