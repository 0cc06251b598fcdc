/* A path's tube (beside tube.py, which samples the curve and packs the capsules): the chain of
 * capsules of radius p0 between world-space samples, intersected in the world. aux is the segment
 * index. Included by fdd_engine/render/kernel.c. */

/* Entry distance of the unit ray o + t·d into the capsule a-b of radius r, or inf. The body is the
 * cylinder between the end spheres (a quadratic in t after projecting out the axis); the ends are
 * spheres. A ray starting inside reports no hit. */
static inline double tube_capsule(const double *s, double r, double ox, double oy, double oz, double dx,
                                  double dy, double dz) {
    double ax = s[0], ay = s[1], az = s[2], bx = s[3], by = s[4], bz = s[5];
    double r2 = r * r;
    double bax = bx - ax, bay = by - ay, baz = bz - az;
    double oax = ox - ax, oay = oy - ay, oaz = oz - az;
    double baba = bax * bax + bay * bay + baz * baz;
    double bard = bax * dx + bay * dy + baz * dz;
    double baoa = bax * oax + bay * oay + baz * oaz;
    double rdoa = dx * oax + dy * oay + dz * oaz;
    double oaoa = oax * oax + oay * oay + oaz * oaz;
    double qa = baba - bard * bard;
    double qb = baba * rdoa - baoa * bard;
    double qc = baba * oaoa - baoa * baoa - r2 * baba;
    double h = qb * qb - qa * qc;
    double t = INFINITY;
    if (h >= 0.0 && qa > 1e-300) {
        double tb = (-qb - sqrt(h)) / qa;
        double y = baoa + tb * bard;
        if (y > 0.0 && y < baba) t = tb;
    }
    for (int end = 0; end < 2; end++) {
        double cx = end == 0 ? ax : bx, cy = end == 0 ? ay : by, cz = end == 0 ? az : bz;
        double ocx = ox - cx, ocy = oy - cy, ocz = oz - cz;
        double bb = dx * ocx + dy * ocy + dz * ocz;
        double cc = ocx * ocx + ocy * ocy + ocz * ocz - r2;
        double hh = bb * bb - cc;
        if (hh >= 0.0) {
            double tc = -bb - sqrt(hh);
            if (tc < t) t = tc;
        }
    }
    return t;
}

/* The unit ray passes within `half` of the centre c, not entirely behind it (culling). */
static inline int tube_near(const double *c, double half, double ox, double oy, double oz, double dx,
                            double dy, double dz) {
    double vx = c[0] - ox, vy = c[1] - oy, vz = c[2] - oz;
    double along = vx * dx + vy * dy + vz * dz;
    return vx * vx + vy * vy + vz * vz - along * along <= half * half && along > -half;
}

/* Tube k along one world ray: the closest (or, with any_hit, some) hit in (tmin, tmax) and its
 * segment. The reference variant tests every capsule; the fast one skips those whose bounding spheres
 * (the tube's, a chunk's, a segment's) the ray misses. */
static inline double tube_hit(const Scene *sc, int64_t k, double ox, double oy, double oz, double dx,
                              double dy, double dz, double tmin, double tmax, int any_hit, int reference,
                              int64_t *aux) {
    const double *pf = sc->pf + k * PF_COLS;
    const int64_t *pi = sc->pi + k * PI_COLS;
    double best = INFINITY;
    *aux = 0;
    double cx = pf[PF_BX], cy = pf[PF_BX + 1], cz = pf[PF_BX + 2], bound = pf[PF_BR];
    double ocx = ox - cx, ocy = oy - cy, ocz = oz - cz;
    double dd = dx * dx + dy * dy + dz * dz;
    double proj = (ocx * dx + ocy * dy + ocz * dz) / dd;
    double dist2 = ocx * ocx + ocy * ocy + ocz * ocz - proj * proj * dd;
    if (!reference && !(dist2 <= bound * bound)) return best;
    double scale = sqrt(dd);
    double ux = dx / scale, uy = dy / scale, uz = dz / scale;
    int64_t s0 = pi[PI_SEG0], ns = pi[PI_NSEG], c0 = pi[PI_CHUNK0], nc = pi[PI_NCHUNK];
    double r = pf[PF_P0];
    for (int64_t c = 0; c < nc; c++) {
        const double *ch = sc->chunk + (c0 + c) * CHUNK_COLS;
        if (!reference && !tube_near(ch, ch[3], ox, oy, oz, ux, uy, uz)) continue;
        int64_t end = (c + 1) * TUBE_CHUNK < ns ? (c + 1) * TUBE_CHUNK : ns;
        for (int64_t j = c * TUBE_CHUNK; j < end; j++) {
            const double *s = sc->seg + (s0 + j) * SEG_COLS;
            if (!reference && !tube_near(s + 6, s[9], ox, oy, oz, ux, uy, uz)) continue;
            double t = tube_capsule(s, r, ox, oy, oz, ux, uy, uz) / scale;
            if (t > tmin && t < best) {
                best = t;
                *aux = j;
                if (any_hit && !reference && t < tmax) return best;
            }
        }
    }
    return best;
}

/* Unit world normal n and (u, v) = (curve parameter, 1/2) at the world hit p on segment aux of tube k. */
static inline void tube_surface(const Scene *sc, int64_t k, int64_t aux, double px, double py, double pz,
                                double n[3], double *u, double *v) {
    const int64_t *pi = sc->pi + k * PI_COLS;
    const double *s = sc->seg + (pi[PI_SEG0] + aux) * SEG_COLS;
    double ax = s[0], ay = s[1], az = s[2];
    double abx = s[3] - ax, aby = s[4] - ay, abz = s[5] - az;
    double len2 = pmax(abx * abx + aby * aby + abz * abz, 1e-300);
    double f = ((px - ax) * abx + (py - ay) * aby + (pz - az) * abz) / len2;
    f = pmin(pmax(f, 0.0), 1.0);
    double nx = px - (ax + f * abx), ny = py - (ay + f * aby), nz = pz - (az + f * abz);
    double norm = pmax(sqrt(nx * nx + ny * ny + nz * nz), 1e-300);
    n[0] = nx / norm;
    n[1] = ny / norm;
    n[2] = nz / norm;
    *u = (aux + f) / (double)pi[PI_NSEG];
    *v = 0.5;
}
