/* The ring torus's kernel math (beside torus.py, whose docstring explains the ray test): ring radius
 * R = p0 around the z axis, tube radius r = p1. Included by fdd_engine/render/kernel.c. */

enum { TORUS_NEWTON_STEPS = 100 };

/* Value and slope at s of the monic quartic s⁴ + c3·s³ + c2·s² + c1·s + c0 (deg 4) or of its
 * derivative 4s³ + 3c3·s² + 2c2·s + c1 (deg 3). */
static inline double torus_poly(int deg, double c3, double c2, double c1, double c0, double s,
                                double *slope) {
    if (deg == 4) {
        *slope = ((4.0 * s + 3.0 * c3) * s + 2.0 * c2) * s + c1;
        return (((s + c3) * s + c2) * s + c1) * s + c0;
    }
    *slope = (12.0 * s + 6.0 * c3) * s + 2.0 * c2;
    return ((4.0 * s + 3.0 * c3) * s + 2.0 * c2) * s + c1;
}

/* The root in [lo, hi] of torus_poly where f(lo) = flo and f(hi) have opposite signs: Newton steps
 * kept inside the bracket, bisection where a step would leave it or not halve the error. */
static inline double torus_root(int deg, double c3, double c2, double c1, double c0, double lo, double hi,
                                double flo) {
    double x = 0.5 * (lo + hi);
    double step_before = hi - lo;
    for (int i = 0; i < TORUS_NEWTON_STEPS; i++) {
        double dfx;
        double fx = torus_poly(deg, c3, c2, c1, c0, x, &dfx);
        if (fx == 0.0) return x;
        if ((fx < 0.0) == (flo < 0.0)) {
            lo = x;
            flo = fx;
        } else {
            hi = x;
        }
        double nx = dfx != 0.0 ? x - fx / dfx : lo - 1.0;
        if (nx <= lo || nx >= hi || fabs(nx - x) > 0.5 * step_before) nx = 0.5 * (lo + hi);
        step_before = fabs(nx - x);
        if (step_before <= 1e-15 * (1.0 + fabs(x)) || hi - lo <= 1e-15 * (1.0 + fabs(x))) return nx;
        x = nx;
    }
    return x;
}

/* The roots inside (lo, hi) of the quartic's derivative's derivative (a quadratic, solved without
 * cancellation), ascending, inf-padded. */
static inline void torus_cuts3(double c3, double c2, double lo, double hi, double out[3]) {
    out[0] = out[1] = out[2] = INFINITY;
    double a = 12.0, b = 6.0 * c3, c = 2.0 * c2;
    double disc = b * b - 4.0 * a * c;
    if (disc <= 0.0) return;
    double q = -0.5 * (b + copysign(sqrt(disc), b));
    double r1 = q / a;
    double r2 = q != 0.0 ? c / q : r1;
    if (r1 > r2) {
        double tmp = r1;
        r1 = r2;
        r2 = tmp;
    }
    double o1 = (lo < r1 && r1 < hi) ? r1 : INFINITY;
    double o2 = (lo < r2 && r2 < hi) ? r2 : INFINITY;
    if (o1 == INFINITY) {
        o1 = o2;
        o2 = INFINITY;
    }
    out[0] = o1;
    out[1] = o2;
}

/* The cubic derivative's roots inside (lo, hi), one per monotone piece of the cubic (cut by `cuts`,
 * its own critical points) with a sign change, ascending, inf-padded. */
static inline void torus_cuts4(double c3, double c2, double c1, double c0, double lo, double hi,
                               const double cuts[3], double out[3]) {
    out[0] = out[1] = out[2] = INFINITY;
    int n = 0;
    double a = lo, slope;
    double fa = torus_poly(3, c3, c2, c1, c0, a, &slope);
    for (int i = 0; i < 3; i++) {
        double b = cuts[i] < hi ? cuts[i] : hi;
        double fb = torus_poly(3, c3, c2, c1, c0, b, &slope);
        double x = INFINITY;
        if (fa == 0.0 && a > lo)
            x = a;
        else if ((fa < 0.0) != (fb < 0.0) && fb != 0.0 && fa != 0.0)
            x = torus_root(3, c3, c2, c1, c0, a, b, fa);
        if (x != INFINITY) out[n++] = x;
        a = b;
        fa = fb;
        if (b >= hi) break;
    }
}

/* Closest hit t > tmin of the ray o + t·d (object CS, d not unit), inf where none; aux 0. */
static inline double torus_intersect(double big, double small, double ox, double oy, double oz, double dx,
                                     double dy, double dz, double tmin, int64_t *aux) {
    *aux = 0;
    double length = sqrt(dx * dx + dy * dy + dz * dz);
    if (!(length > 0.0)) return INFINITY;
    double ux = dx / length, uy = dy / length, uz = dz / length;
    /* the bounding sphere |p| <= R + r: the interval of the (unit) ray inside it */
    double bound = big + small;
    double b = ox * ux + oy * uy + oz * uz;
    double c = ox * ox + oy * oy + oz * oz - bound * bound;
    double disc = b * b - c;
    if (!(disc > 0.0)) return INFINITY;
    double sq = sqrt(disc);
    double start = pmax(-b - sq, tmin * length);
    double stop = -b + sq;
    if (!(start < stop)) return INFINITY;
    /* the quartic in s = λ - start, from a start point on or in the sphere */
    double px = ox + start * ux, py = oy + start * uy, pz = oz + start * uz;
    double pd = px * ux + py * uy + pz * uz;
    double k = px * px + py * py + pz * pz + big * big - small * small;
    double r2 = 4.0 * big * big;
    double dxy = ux * ux + uy * uy;
    double c3 = 4.0 * pd;
    double c2 = 4.0 * pd * pd + 2.0 * k - r2 * dxy;
    double c1 = 4.0 * pd * k - 2.0 * r2 * (px * ux + py * uy);
    double c0 = k * k - r2 * (px * px + py * py);
    double hi = stop - start;
    double inner[3], cuts[3], slope;
    torus_cuts3(c3, c2, 0.0, hi, inner);
    torus_cuts4(c3, c2, c1, c0, 0.0, hi, inner, cuts);
    double lo = 0.0;
    double flo = torus_poly(4, c3, c2, c1, c0, lo, &slope);
    for (int i = 0; i < 4; i++) {
        double top = (i < 3 && cuts[i] < hi) ? cuts[i] : hi;
        double ftop = torus_poly(4, c3, c2, c1, c0, top, &slope);
        if (ftop == 0.0 && top > 0.0) return (start + top) / length;
        if ((flo < 0.0) != (ftop < 0.0) && flo != 0.0) {
            double s = torus_root(4, c3, c2, c1, c0, lo, top, flo);
            return (start + s) / length;
        }
        lo = top;
        flo = ftop;
        if (top >= hi) break;
    }
    return INFINITY;
}

/* Object-space normal (not unit: from the tube's centre circle to the point) and (u, v):
 * u = φ/2π, v = ψ/2π, ψ = atan2(z, ρ − R). */
static inline void torus_surface(double big, double small, int64_t aux, double lx, double ly, double lz,
                                 int need_uv, double m[3], double *u, double *v) {
    (void)small;
    (void)aux;
    double rho = sqrt(lx * lx + ly * ly);
    double f = rho > 0.0 ? 1.0 - big / rho : 0.0;
    m[0] = lx * f;
    m[1] = ly * f;
    m[2] = lz;
    *u = 0.0;
    *v = 0.0;
    if (need_uv) {
        *u = pymod(atan2(ly, lx), TWO_PI) / TWO_PI;
        *v = pymod(atan2(lz, rho - big), TWO_PI) / TWO_PI;
    }
}
