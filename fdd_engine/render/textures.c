/* The seven procedural textures of the thesis (B.3.6, Table D.2, defined in docs/render.md) and
 * bilinear picture lookup, one point at a time: the only implementation, for the render kernel and
 * (through fdd_engine.render.textures) the Mitsuba export's texture baking. Included by kernel.c.
 * A texture's id is its index in TEXTURE_NAMES. */

static const char *const TEXTURE_NAMES[] = {"chessboard", "chessboard3d", "mandelbrot", "rainbow",
                                            "rubik", "waves", "yinyang"};
/* the coordinates each reads: 2 (u, v), 3 the object-space point */
static const int TEXTURE_DIMS[] = {2, 3, 2, 2, 2, 3, 2};
enum { N_TEXTURES = 7, MANDEL_ITERS = 48 };
#define LIGHT_V 0.9
#define DARK_V 0.05
#define DOT2 (0.15 * 0.15)
#define BORDER 0.06
static const double RUBIK[6][3] = {{0.95, 0.95, 0.95}, {0.95, 0.80, 0.00}, {0.75, 0.02, 0.02},
                                   {0.95, 0.35, 0.00}, {0.00, 0.20, 0.75}, {0.00, 0.55, 0.15}};
static const double DEEP[3] = {0.02, 0.10, 0.30};
static const double CREST[3] = {0.45, 0.75, 0.95};

static inline void two(int light, double out[3]) { out[0] = out[1] = out[2] = light ? LIGHT_V : DARK_V; }

static inline void chessboard(double u, double v, double scale, double out[3]) {
    double k = 8.0 * scale;
    int64_t cx = (int64_t)floor(u * k), cy = (int64_t)floor(v * k);
    two(imod(cx + cy, 2) == 0, out);
}

static inline void chessboard3d(double x, double y, double z, double scale, double out[3]) {
    double k = 4.0 * scale;
    int64_t c = (int64_t)floor(x * k + 0.5) + (int64_t)floor(y * k + 0.5) + (int64_t)floor(z * k + 0.5);
    two(imod(c, 2) == 0, out);
}

static inline void mandelbrot(double u, double v, double scale, double out[3]) {
    double cr = -2.25 + 3.0 * frac(u * scale);
    double ci = -1.5 + 3.0 * frac(v * scale);
    double zr = 0.0, zi = 0.0, count = -1.0;
    for (int i = 0; i < MANDEL_ITERS; i++) {
        /* a point whose first escape gave a negative smoothed count keeps iterating (as numpy did) */
        if (count >= 0.0) break;
        double nr = zr * zr - zi * zi + cr;
        double ni = zr * zi + zi * zr + ci;
        zr = nr;
        zi = ni;
        double mag = hypot(zr, zi);
        if (mag > 4.0) count = (double)(i + 1) - log2(log2(mag));
    }
    if (count < 0.0) {
        out[0] = out[1] = out[2] = 0.0;
        return;
    }
    double s = count / MANDEL_ITERS;
    out[0] = 0.5 + 0.5 * cos(2 * M_PI * (3.0 * s + 0.0));
    out[1] = 0.5 + 0.5 * cos(2 * M_PI * (3.0 * s + 0.33));
    out[2] = 0.5 + 0.5 * cos(2 * M_PI * (3.0 * s + 0.67));
}

static inline double hue(double c, double h) {
    double k = pymod(c + 6.0 * h, 6.0);
    return 1.0 - pmin(pmax(pmin(k, 4.0 - k), 0.0), 1.0);
}

static inline void rainbow(double u, double scale, double out[3]) {
    double h = frac(u * scale);
    out[0] = hue(5.0, h);
    out[1] = hue(3.0, h);
    out[2] = hue(1.0, h);
}

static inline void rubik(double u, double v, double scale, double out[3]) {
    double k = 3.0 * scale;
    double gx = u * k, gy = v * k;
    int64_t cx = (int64_t)floor(gx), cy = (int64_t)floor(gy);
    double fx = gx - (double)cx, fy = gy - (double)cy;
    if (fx < BORDER || fx > 1 - BORDER || fy < BORDER || fy > 1 - BORDER) {
        out[0] = out[1] = out[2] = 0.02;
        return;
    }
    /* wrapping products, as int64 arithmetic in numpy */
    int64_t mix = (int64_t)(((uint64_t)cx * 73856093u) ^ ((uint64_t)cy * 19349663u));
    int64_t idx = imod(mix, 6);
    out[0] = RUBIK[idx][0];
    out[1] = RUBIK[idx][1];
    out[2] = RUBIK[idx][2];
}

static inline void yinyang(double u, double v, double scale, double out[3]) {
    double x = 2.0 * frac(u * scale) - 1.0;
    double y = 2.0 * frac(v * scale) - 1.0;
    if (x * x + y * y > 1.0) {
        out[0] = out[1] = out[2] = 0.5;
        return;
    }
    double up2 = x * x + (y - 0.5) * (y - 0.5);
    double dn2 = x * x + (y + 0.5) * (y + 0.5);
    int light;
    if (up2 < DOT2)
        light = 0;
    else if (dn2 < DOT2)
        light = 1;
    else if (up2 < 0.25)
        light = 1;
    else if (dn2 < 0.25)
        light = 0;
    else
        light = x > 0;
    two(light, out);
}

static inline void waves(double x, double y, double z, double scale, double out[3]) {
    double k = 2 * M_PI * 4.0 * scale;
    double s = 0.5 + 0.25 * sin(k * (x + z)) + 0.25 * sin(k * (y - 0.5 * z));
    for (int c = 0; c < 3; c++) out[c] = DEEP[c] * (1 - s) + CREST[c] * s;
}

/* Colour of procedural texture `tex` at (u, v) / object point (x, y, z); 0 for an unknown id (the
 * caller reports it: never a default pattern). */
static inline int procedural(int64_t tex, double u, double v, double x, double y, double z, double scale,
                             double out[3]) {
    switch (tex) {
    case 0: chessboard(u, v, scale, out); return 1;
    case 1: chessboard3d(x, y, z, scale, out); return 1;
    case 2: mandelbrot(u, v, scale, out); return 1;
    case 3: rainbow(u, scale, out); return 1;
    case 4: rubik(u, v, scale, out); return 1;
    case 5: waves(x, y, z, scale, out); return 1;
    case 6: yinyang(u, v, scale, out); return 1;
    }
    out[0] = out[1] = out[2] = 0.0;
    return 0;
}

static inline double bilerp(const double *pixels, int64_t ia, int64_t ib, int64_t ic, int64_t id, int c,
                            double fx, double fy) {
    double top = pixels[ia * 3 + c] * (1 - fx) + pixels[ib * 3 + c] * fx;
    double bot = pixels[ic * 3 + c] * (1 - fx) + pixels[id * 3 + c] * fx;
    return top * (1 - fy) + bot * fy;
}

/* Bilinear, repeating lookup in picture q (texel centres at (i + 1/2)/W, v up). */
static inline void picture(const double *pixels, const int64_t *meta, int64_t q, double u, double v,
                           double scale, double out[3]) {
    int64_t off = meta[q * 3], h = meta[q * 3 + 1], w = meta[q * 3 + 2];
    double x = frac(u * scale) * (double)w - 0.5;
    double y = (1.0 - frac(v * scale)) * (double)h - 0.5;
    int64_t x0 = (int64_t)floor(x), y0 = (int64_t)floor(y);
    double fx = x - (double)x0, fy = y - (double)y0;
    int64_t xa = imod(x0, w), xb = imod(x0 + 1, w);
    int64_t ya = imod(y0, h), yb = imod(y0 + 1, h);
    int64_t ia = off + ya * w + xa, ib = off + ya * w + xb;
    int64_t ic = off + yb * w + xa, id = off + yb * w + xb;
    for (int c = 0; c < 3; c++) out[c] = bilerp(pixels, ia, ib, ic, id, c, fx, fy);
}
