/* The capped cylinder's kernel math (beside cylinder.py): axis +z from z = 0 to z = h = p1, radius
 * r = p0. aux: 0 side, 1 bottom cap, 2 top cap. Included by fdd_engine/render/kernel.c. */

/* Closest hit t > tmin of the ray o + t·d (object CS, d not unit), inf where none. */
static inline double cylinder_intersect(double r, double h, double ox, double oy, double oz, double dx,
                                        double dy, double dz, double tmin, int64_t *aux) {
    double best = INFINITY;
    *aux = 0;
    double a = dx * dx + dy * dy;
    double b = ox * dx + oy * dy;
    double c = ox * ox + oy * oy - r * r;
    double disc = b * b - a * c;
    if (disc >= 0.0 && a > 0.0) {
        double sq = sqrt(disc);
        for (int i = 0; i < 2; i++) {
            double sgn = i == 0 ? -1.0 : 1.0;
            double t = (-b + sgn * sq) / a;
            double z = oz + t * dz;
            if (t > tmin && z >= 0.0 && z <= h && t < best) {
                best = t;
                *aux = 0;
            }
        }
    }
    double rr = r * r;
    for (int cap = 1; cap <= 2; cap++) {
        double zc = cap == 1 ? 0.0 : h;
        double t = (zc - oz) / dz;
        double x = ox + t * dx;
        double y = oy + t * dy;
        if (isfinite(t) && t > tmin && x * x + y * y <= rr && t < best) {
            best = t;
            *aux = cap;
        }
    }
    return best;
}

/* Object-space normal (not unit) and (u, v): side u = φ/2π, v = z/h; caps u = φ/2π, v = ρ/r. */
static inline void cylinder_surface(double r, double h, int64_t aux, double lx, double ly, double lz,
                                    int need_uv, double m[3], double *u, double *v) {
    if (aux == 0) {
        m[0] = lx / r;
        m[1] = ly / r;
        m[2] = 0.0;
    } else {
        m[0] = 0.0;
        m[1] = 0.0;
        m[2] = aux == 1 ? -1.0 : 1.0;
    }
    *u = 0.0;
    *v = 0.0;
    if (need_uv) {
        *u = pymod(atan2(ly, lx), TWO_PI) / TWO_PI;
        if (aux == 0)
            *v = h > 0 ? lz / h : 0.0;
        else
            *v = sqrt(lx * lx + ly * ly) / r;
    }
}
