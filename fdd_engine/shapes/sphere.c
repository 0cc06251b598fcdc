/* The sphere's kernel math (beside sphere.py, which holds the rest of the kind): centre at the origin
 * of its CS, radius r = p0. Included by fdd_engine/render/kernel.c. */

/* Closest hit t > tmin of the ray o + t·d (object CS, d not unit), inf where none; aux 0. */
static inline double sphere_intersect(double r, double unused, double ox, double oy, double oz, double dx,
                                      double dy, double dz, double tmin, int64_t *aux) {
    (void)unused;
    *aux = 0;
    double a = dx * dx + dy * dy + dz * dz;
    double b = ox * dx + oy * dy + oz * dz;
    double c = ox * ox + oy * oy + oz * oz - r * r;
    double disc = b * b - a * c;
    if (!(disc >= 0.0 && a > 0.0)) return INFINITY;
    double sq = sqrt(disc);
    double t1 = (-b - sq) / a;
    if (t1 > tmin) return t1;
    double t2 = (-b + sq) / a;
    if (t2 > tmin) return t2;
    return INFINITY;
}

/* Object-space normal (not unit) m and (u, v) at the object-space hit l: u = φ/2π, v = (θ + π/2)/π. */
static inline void sphere_surface(double r, double unused, int64_t aux, double lx, double ly, double lz,
                                  int need_uv, double m[3], double *u, double *v) {
    (void)unused;
    (void)aux;
    *u = 0.0;
    *v = 0.0;
    if (need_uv) {
        double theta = asin(pmin(pmax(lz / r, -1.0), 1.0));
        *u = pymod(atan2(ly, lx), TWO_PI) / TWO_PI;
        *v = (theta + M_PI / 2) / M_PI;
    }
    m[0] = lx / r;
    m[1] = ly / r;
    m[2] = lz / r;
}
