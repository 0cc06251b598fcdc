/* The Python bindings of the render kernel (module fdd_engine.render._kernel), included at the end of
 * kernel.c. Arrays arrive through the buffer protocol (C-contiguous numpy arrays of the dtype and
 * column count each layout names: checked here, so a wrong array is a ValueError, never a crash);
 * every index the kernel follows (kind codes, states, textures, pictures, segments, hierarchy) is
 * checked before the first ray. The GIL is released while rays are traced. */

#ifndef FDD_KERNEL_SOURCES
#error "FDD_KERNEL_SOURCES (the sha256 of the kernel's C sources) is defined by setup.py"
#endif

typedef struct {
    Py_buffer views[24];
    int n;
} Views;

static void views_release(Views *v) {
    for (int i = 0; i < v->n; i++) PyBuffer_Release(&v->views[i]);
    v->n = 0;
}

/* A view of `obj` as a C-contiguous array of `kind` ('d' float64, 'q' int64, 'f' float32, 'B' uint8)
 * with `ndim` dimensions and, where cols > 0, that many columns; NULL with a ValueError otherwise.
 * rows: its first dimension. */
static const void *view(Views *v, PyObject *obj, char kind, int ndim, Py_ssize_t cols, int writable,
                        const char *name, int64_t *rows) {
    Py_buffer *b = &v->views[v->n];
    int flags = PyBUF_C_CONTIGUOUS | PyBUF_FORMAT | (writable ? PyBUF_WRITABLE : 0);
    if (PyObject_GetBuffer(obj, b, flags) < 0) {
        PyErr_Format(PyExc_ValueError, "render kernel: '%s' is not a C-contiguous%s array", name,
                     writable ? " writable" : "");
        return NULL;
    }
    v->n++;
    const char *f = b->format ? b->format : "B";
    while (*f == '@' || *f == '=' || *f == '<') f++;
    int ok = f[1] == '\0';
    if (kind == 'q') ok = ok && (f[0] == 'q' || f[0] == 'l') && b->itemsize == 8;
    else ok = ok && f[0] == kind;
    if (!ok || b->ndim != ndim || (cols > 0 && b->shape[ndim - 1] != cols)) {
        PyErr_Format(PyExc_ValueError, "render kernel: '%s' must be a %dD %s array%s", name, ndim,
                     kind == 'd' ? "float64" : kind == 'q' ? "int64" : kind == 'f' ? "float32" : "uint8",
                     cols > 0 ? " with the layout's column count" : "");
        return NULL;
    }
    if (rows) *rows = ndim > 0 ? (int64_t)b->shape[0] : 1;
    return b->buf;
}

static PyObject *kernel_error(int code) {
    switch (code) {
    case ERR_KIND: PyErr_SetString(PyExc_ValueError, "unknown primitive kernel id (fdd_engine.shapes)"); break;
    case ERR_TEXTURE: PyErr_SetString(PyExc_ValueError, "unknown procedural texture id"); break;
    case ERR_STACK: PyErr_SetString(PyExc_ValueError, "the culling hierarchy is deeper than the kernel's stack"); break;
    case ERR_MEMORY: PyErr_NoMemory(); break;
    case ERR_FALLOFF: PyErr_SetString(PyExc_ValueError, "unknown light falloff code"); break;
    default: PyErr_SetString(PyExc_SystemError, "render kernel: unknown error code");
    }
    return NULL;
}

#define BAD(...) do { PyErr_Format(PyExc_ValueError, __VA_ARGS__); return 0; } while (0)

/* The primitives' own indices: kind codes, states, segment and chunk ranges. */
static int check_prims(const Scene *sc, int64_t n_seg, int64_t n_chunk, int64_t n_state) {
    for (int64_t k = 0; k < sc->n_prim; k++) {
        const int64_t *pi = sc->pi + k * PI_COLS;
        if (pi[PI_KIND] < 0 || pi[PI_KIND] >= N_KINDS) return kernel_error(ERR_KIND) != NULL;
        if (n_state >= 0 && (pi[PI_STATE_A] < 0 || pi[PI_STATE_A] >= n_state || pi[PI_STATE_B] < -1 ||
                             pi[PI_STATE_B] >= n_state))
            BAD("render kernel: primitive %lld names a surface state that is not packed", (long long)k);
        if (pi[PI_KIND] == KIND_TUBE &&
            (pi[PI_SEG0] < 0 || pi[PI_NSEG] < 0 || pi[PI_SEG0] + pi[PI_NSEG] > n_seg || pi[PI_CHUNK0] < 0 ||
             pi[PI_NCHUNK] < 0 || pi[PI_CHUNK0] + pi[PI_NCHUNK] > n_chunk ||
             pi[PI_NCHUNK] * TUBE_CHUNK < pi[PI_NSEG]))
            BAD("render kernel: tube %lld's segments are not packed", (long long)k);
    }
    return 1;
}

/* States (textures, pictures), the hierarchy and the order of its leaves. */
static int check_render(const Scene *sc, int64_t n_state, int64_t n_pic, int64_t n_texel, int64_t n_node,
                        int64_t n_order) {
    for (int64_t s = 0; s < n_state; s++) {
        int64_t kind = sc->si[s * 2], id = sc->si[s * 2 + 1];
        if (kind == ST_TEXTURE && (id < 0 || id >= N_TEXTURES)) return kernel_error(ERR_TEXTURE) != NULL;
        if (kind == ST_PICTURE && (id < 0 || id >= n_pic)) BAD("render kernel: state %lld names no picture", (long long)s);
        if (kind != ST_COLOUR && kind != ST_TEXTURE && kind != ST_PICTURE)
            BAD("render kernel: unknown surface state kind %lld", (long long)kind);
    }
    for (int64_t q = 0; q < n_pic; q++) {
        const int64_t *m = sc->meta + q * 3;
        if (m[0] < 0 || m[1] <= 0 || m[2] <= 0 || m[0] + m[1] * m[2] > n_texel)
            BAD("render kernel: picture %lld's texels are not packed", (long long)q);
    }
    if (n_order != sc->n_prim || n_node < 1) BAD("render kernel: the hierarchy does not hold every primitive");
    for (int64_t j = 0; j < n_order; j++)
        if (sc->order[j] < 0 || sc->order[j] >= sc->n_prim) BAD("render kernel: bad hierarchy order");
    for (int64_t m = 0; m < n_node; m++) {
        const int64_t *ni = sc->node_i + m * 4;
        int leaf = ni[1] > 0 || ni[2] < 0;
        if (leaf ? (ni[0] < 0 || ni[1] < 0 || ni[0] + ni[1] > n_order)
                 : (ni[2] <= m || ni[2] >= n_node || ni[3] <= m || ni[3] >= n_node))
            BAD("render kernel: bad hierarchy node %lld", (long long)m);
    }
    if (sc->falloff != FALLOFF_NONE && sc->falloff != FALLOFF_INVERSE_SQUARE) return kernel_error(ERR_FALLOFF) != NULL;
    return 1;
}

static int prim_views(Views *v, Scene *sc, PyObject *pi, PyObject *pf, PyObject *seg, PyObject *chunk,
                      int64_t *n_seg, int64_t *n_chunk) {
    int64_t npf;
    if (!(sc->pi = view(v, pi, 'q', 2, PI_COLS, 0, "prim_i", &sc->n_prim))) return 0;
    if (!(sc->pf = view(v, pf, 'd', 2, PF_COLS, 0, "prim_f", &npf))) return 0;
    if (!(sc->seg = view(v, seg, 'd', 2, SEG_COLS, 0, "seg", n_seg))) return 0;
    if (!(sc->chunk = view(v, chunk, 'd', 2, CHUNK_COLS, 0, "chunk", n_chunk))) return 0;
    if (npf != sc->n_prim) BAD("render kernel: prim_i and prim_f have different lengths");
    return 1;
}

static const char render_doc[] =
    "render(image, cam, spp, nx, ny, salt_x, salt_y, prim_i, prim_f, seg, chunk, node_f, node_i, order, "
    "state_i, state_f, pixels, pic_meta, lights, ambient, background, shadows, falloff, reference, threads)\n"
    "Fill image (H, W, 3) float32 with the box-filter mean of spp samples per pixel, rows on `threads` "
    "threads (the GIL released).";

static PyObject *py_render(PyObject *self, PyObject *args) {
    (void)self;
    PyObject *image, *cam, *pi, *pf, *seg, *chunk, *node_f, *node_i, *order, *si, *sf, *pixels, *meta, *lights,
        *amb, *bg;
    long long spp, nx, ny;
    unsigned long long salt_x, salt_y;
    int shadows, falloff, reference, threads;
    if (!PyArg_ParseTuple(args, "OOLLLKKOOOOOOOOOOOOOOpipi", &image, &cam, &spp, &nx, &ny, &salt_x, &salt_y, &pi,
                          &pf, &seg, &chunk, &node_f, &node_i, &order, &si, &sf, &pixels, &meta, &lights, &amb,
                          &bg, &shadows, &falloff, &reference, &threads))
        return NULL;
    Views v = {.n = 0};
    Scene sc = {0};
    Job job = {0};
    int64_t n_seg, n_chunk, n_node, n_nodei, n_order, n_state, n_statef, n_texel, n_pic, one;
    int ok = prim_views(&v, &sc, pi, pf, seg, chunk, &n_seg, &n_chunk);
    float *img = ok ? (float *)view(&v, image, 'f', 3, 3, 1, "image", &job.height) : NULL;
    ok = img && (sc.cam = view(&v, cam, 'd', 1, CAM_COLS, 0, "camera", &one)) &&
         (sc.node_f = view(&v, node_f, 'd', 2, 4, 0, "node_f", &n_node)) &&
         (sc.node_i = view(&v, node_i, 'q', 2, 4, 0, "node_i", &n_nodei)) &&
         (sc.order = view(&v, order, 'q', 1, 0, 0, "order", &n_order)) &&
         (sc.si = view(&v, si, 'q', 2, 2, 0, "state_i", &n_state)) &&
         (sc.sf = view(&v, sf, 'd', 2, SF_COLS, 0, "state_f", &n_statef)) &&
         (sc.pixels = view(&v, pixels, 'd', 2, 3, 0, "pixels", &n_texel)) &&
         (sc.meta = view(&v, meta, 'q', 2, 3, 0, "pic_meta", &n_pic)) &&
         (sc.lights = view(&v, lights, 'd', 2, 6, 0, "lights", &sc.n_light)) &&
         (sc.amb = view(&v, amb, 'd', 1, 3, 0, "ambient", &one)) &&
         (sc.bg = view(&v, bg, 'd', 1, 3, 0, "background", &one));
    if (ok) {
        job.width = (int64_t)v.views[4].shape[1];
        sc.shadows = shadows;
        sc.falloff = falloff;
        sc.reference = reference;
        sc.n_node = n_node;
        if (spp < 1 || nx < 1 || ny < 1 || nx * ny < spp) {
            PyErr_SetString(PyExc_ValueError, "render kernel: spp must be >= 1 and fit the nx × ny strata");
            ok = 0;
        } else if (n_node != n_nodei || n_state != n_statef) {
            PyErr_SetString(PyExc_ValueError, "render kernel: array lengths disagree");
            ok = 0;
        } else {
            ok = check_prims(&sc, n_seg, n_chunk, n_state) &&
                 check_render(&sc, n_state, n_pic, n_texel, n_node, n_order);
        }
    }
    if (ok) {
        job.sc = &sc;
        job.image = img;
        job.spp = spp;
        job.nx = nx;
        job.ny = ny;
        job.salt_x = salt_x;
        job.salt_y = salt_y;
        Py_BEGIN_ALLOW_THREADS
        render_image(&job, threads < 1 ? 1 : threads);
        Py_END_ALLOW_THREADS
        if (sc.error) {
            kernel_error(sc.error);
            ok = 0;
        }
    }
    views_release(&v);
    if (!ok) return NULL;
    Py_RETURN_NONE;
}

static const char closest_hits_doc[] =
    "closest_hits(prim_i, prim_f, seg, chunk, o, d, reference, t_out, k_out, aux_out)\n"
    "Closest hit (t, primitive or -1, aux) of every world ray o[i] + t·d[i], t > TMIN, with the kernel's "
    "own tests: ray queries outside a render (tests, picking).";

static PyObject *py_closest_hits(PyObject *self, PyObject *args) {
    (void)self;
    PyObject *pi, *pf, *seg, *chunk, *o, *d, *t_out, *k_out, *aux_out;
    int reference;
    if (!PyArg_ParseTuple(args, "OOOOOOpOOO", &pi, &pf, &seg, &chunk, &o, &d, &reference, &t_out, &k_out, &aux_out))
        return NULL;
    Views v = {.n = 0};
    Scene sc = {0};
    int64_t n_seg, n_chunk, n, nd, nt, nk, na;
    const double *po, *pd;
    double *pt;
    int64_t *pk, *pa;
    int ok = prim_views(&v, &sc, pi, pf, seg, chunk, &n_seg, &n_chunk) &&
             (po = view(&v, o, 'd', 2, 3, 0, "o", &n)) && (pd = view(&v, d, 'd', 2, 3, 0, "d", &nd)) &&
             (pt = (double *)view(&v, t_out, 'd', 1, 0, 1, "t_out", &nt)) &&
             (pk = (int64_t *)view(&v, k_out, 'q', 1, 0, 1, "k_out", &nk)) &&
             (pa = (int64_t *)view(&v, aux_out, 'q', 1, 0, 1, "aux_out", &na));
    if (ok && (nd != n || nt != n || nk != n || na != n)) {
        PyErr_SetString(PyExc_ValueError, "closest_hits: the arrays have different lengths");
        ok = 0;
    }
    ok = ok && check_prims(&sc, n_seg, n_chunk, -1);
    if (ok) {
        Py_BEGIN_ALLOW_THREADS
        for (int64_t i = 0; i < n; i++) {
            double best = INFINITY;
            int64_t prim = -1, aux = 0, a;
            double dd = pd[i * 3] * pd[i * 3] + pd[i * 3 + 1] * pd[i * 3 + 1] + pd[i * 3 + 2] * pd[i * 3 + 2];
            for (int64_t k = 0; k < sc.n_prim; k++) {
                double t = hit_prim(&sc, k, po[i * 3], po[i * 3 + 1], po[i * 3 + 2], pd[i * 3], pd[i * 3 + 1],
                                    pd[i * 3 + 2], dd, TMIN, INFINITY, 0, 0, reference, &a);
                if (t < best) {
                    best = t;
                    prim = k;
                    aux = a;
                }
            }
            pt[i] = best;
            pk[i] = prim;
            pa[i] = aux;
        }
        Py_END_ALLOW_THREADS
        if (sc.error) ok = kernel_error(sc.error) != NULL;
    }
    views_release(&v);
    if (!ok) return NULL;
    Py_RETURN_NONE;
}

static const char surfaces_doc[] =
    "surfaces(prim_i, prim_f, seg, k, aux, p, out)\n"
    "The surface at world hits p[i] on primitives k[i]: out[i] = unit world normal (3), object-space point "
    "(3), (u, v).";

static PyObject *py_surfaces(PyObject *self, PyObject *args) {
    (void)self;
    PyObject *pi, *pf, *seg, *k, *aux, *p, *out;
    if (!PyArg_ParseTuple(args, "OOOOOOO", &pi, &pf, &seg, &k, &aux, &p, &out)) return NULL;
    Views v = {.n = 0};
    Scene sc = {0};
    int64_t n_seg, n_chunk = 0, n, na, np_, no;
    const int64_t *pk, *pa;
    const double *pp;
    double *po;
    int ok = (sc.pi = view(&v, pi, 'q', 2, PI_COLS, 0, "prim_i", &sc.n_prim)) &&
             (sc.pf = view(&v, pf, 'd', 2, PF_COLS, 0, "prim_f", &n)) &&
             (sc.seg = view(&v, seg, 'd', 2, SEG_COLS, 0, "seg", &n_seg)) &&
             (pk = view(&v, k, 'q', 1, 0, 0, "k", &n)) && (pa = view(&v, aux, 'q', 1, 0, 0, "aux", &na)) &&
             (pp = view(&v, p, 'd', 2, 3, 0, "p", &np_)) && (po = (double *)view(&v, out, 'd', 2, 8, 1, "out", &no));
    if (ok && (na != n || np_ != n || no != n)) {
        PyErr_SetString(PyExc_ValueError, "surfaces: the arrays have different lengths");
        ok = 0;
    }
    for (int64_t i = 0; ok && i < n; i++) {
        if (pk[i] < 0 || pk[i] >= sc.n_prim) {
            PyErr_SetString(PyExc_ValueError, "surfaces: a primitive index is out of range");
            ok = 0;
        } else if (sc.pi[pk[i] * PI_COLS + PI_KIND] == KIND_TUBE &&
                   (pa[i] < 0 || sc.pi[pk[i] * PI_COLS + PI_SEG0] + pa[i] >= n_seg)) {
            PyErr_SetString(PyExc_ValueError, "surfaces: a tube segment is out of range");
            ok = 0;
        }
    }
    (void)n_chunk;
    if (ok) {
        for (int64_t i = 0; i < n; i++) {
            double nn[3], l[3], u, vv;
            surface(&sc, pk[i], pa[i], pp[i * 3], pp[i * 3 + 1], pp[i * 3 + 2], nn, l, &u, &vv);
            double *r = po + i * 8;
            r[0] = nn[0], r[1] = nn[1], r[2] = nn[2], r[3] = l[0], r[4] = l[1], r[5] = l[2], r[6] = u, r[7] = vv;
        }
        if (sc.error) ok = kernel_error(sc.error) != NULL;
    }
    views_release(&v);
    if (!ok) return NULL;
    Py_RETURN_NONE;
}

static const char occluded_doc[] =
    "occluded(prim_i, prim_f, seg, chunk, node_f, node_i, order, last, li, skip, ox, oy, oz, dx, dy, dz, "
    "tmax, reference) -> bool\nThe render's shadow query for one ray to light li (last: the last blocker "
    "per light, updated as a render does).";

static PyObject *py_occluded(PyObject *self, PyObject *args) {
    (void)self;
    PyObject *pi, *pf, *seg, *chunk, *node_f, *node_i, *order, *last;
    long long li, skip;
    double ox, oy, oz, dx, dy, dz, tmax;
    int reference;
    if (!PyArg_ParseTuple(args, "OOOOOOOOLLdddddddp", &pi, &pf, &seg, &chunk, &node_f, &node_i, &order, &last,
                          &li, &skip, &ox, &oy, &oz, &dx, &dy, &dz, &tmax, &reference))
        return NULL;
    Views v = {.n = 0};
    Scene sc = {0};
    int64_t n_seg, n_chunk, n_node, n_nodei, n_order, n_last;
    int64_t *pl;
    int ok = prim_views(&v, &sc, pi, pf, seg, chunk, &n_seg, &n_chunk) &&
             (sc.node_f = view(&v, node_f, 'd', 2, 4, 0, "node_f", &n_node)) &&
             (sc.node_i = view(&v, node_i, 'q', 2, 4, 0, "node_i", &n_nodei)) &&
             (sc.order = view(&v, order, 'q', 1, 0, 0, "order", &n_order)) &&
             (pl = (int64_t *)view(&v, last, 'q', 1, 0, 1, "last", &n_last));
    ok = ok && check_prims(&sc, n_seg, n_chunk, -1) && check_render(&sc, 0, 0, 0, n_node, n_order);
    if (ok && (li < 0 || li >= n_last || skip < -1 || skip >= sc.n_prim || pl[li] < -1 || pl[li] >= sc.n_prim)) {
        PyErr_SetString(PyExc_ValueError, "occluded: light or primitive index out of range");
        ok = 0;
    }
    int blocked = 0;
    if (ok) {
        int64_t stack[STACK];
        blocked = occluded(&sc, stack, pl, NULL, li, skip, ox, oy, oz, dx, dy, dz, tmax, reference);
        if (sc.error) ok = kernel_error(sc.error) != NULL;
    }
    views_release(&v);
    if (!ok) return NULL;
    return PyBool_FromLong(blocked);
}

static PyObject *py_local_intersect(PyObject *self, PyObject *args) {
    (void)self;
    long long kind;
    double p0, p1, l[3], e[3], tmin;
    if (!PyArg_ParseTuple(args, "Lddddddddd", &kind, &p0, &p1, &l[0], &l[1], &l[2], &e[0], &e[1], &e[2], &tmin))
        return NULL;
    int64_t aux;
    int known;
    double t = local_intersect(kind, p0, p1, l, e, tmin, &aux, &known);
    if (!known) return kernel_error(ERR_KIND);
    return Py_BuildValue("(dL)", t, (long long)aux);
}

static PyObject *py_local_surface(PyObject *self, PyObject *args) {
    (void)self;
    long long kind, aux;
    double p0, p1, l[3], m[3], u, v;
    int need_uv;
    if (!PyArg_ParseTuple(args, "LddLdddp", &kind, &p0, &p1, &aux, &l[0], &l[1], &l[2], &need_uv)) return NULL;
    if (!local_surface(kind, p0, p1, aux, l, need_uv, m, &u, &v)) return kernel_error(ERR_KIND);
    return Py_BuildValue("(ddddd)", m[0], m[1], m[2], u, v);
}

static PyObject *py_uniform(PyObject *self, PyObject *args) {
    (void)self;
    long long ix, iy, k;
    unsigned long long salt;
    if (!PyArg_ParseTuple(args, "LLLK", &ix, &iy, &k, &salt)) return NULL;
    return PyFloat_FromDouble(uniform(ix, iy, k, salt));
}

static PyObject *py_pymod(PyObject *self, PyObject *args) {
    (void)self;
    double a, b;
    if (!PyArg_ParseTuple(args, "dd", &a, &b)) return NULL;
    return PyFloat_FromDouble(pymod(a, b));
}

static PyObject *py_procedural(PyObject *self, PyObject *args) {
    (void)self;
    long long tex;
    double u, v, x, y, z, scale, out[3];
    if (!PyArg_ParseTuple(args, "Ldddddd", &tex, &u, &v, &x, &y, &z, &scale)) return NULL;
    if (!procedural(tex, u, v, x, y, z, scale, out)) return kernel_error(ERR_TEXTURE);
    return Py_BuildValue("(ddd)", out[0], out[1], out[2]);
}

static PyObject *py_procedural_many(PyObject *self, PyObject *args) {
    (void)self;
    long long tex;
    PyObject *uv, *local, *out;
    double scale;
    if (!PyArg_ParseTuple(args, "LOOdO", &tex, &uv, &local, &scale, &out)) return NULL;
    Views v = {.n = 0};
    int64_t n, nl, no;
    const double *pu, *pl;
    double *po;
    int ok = (pu = view(&v, uv, 'd', 2, 2, 0, "uv", &n)) && (pl = view(&v, local, 'd', 2, 3, 0, "local", &nl)) &&
             (po = (double *)view(&v, out, 'd', 2, 3, 1, "out", &no));
    if (ok && (nl != n || no != n)) {
        PyErr_SetString(PyExc_ValueError, "procedural_many: the arrays have different lengths");
        ok = 0;
    }
    if (ok && (tex < 0 || tex >= N_TEXTURES)) ok = kernel_error(ERR_TEXTURE) != NULL;
    if (ok) {
        Py_BEGIN_ALLOW_THREADS
        for (int64_t i = 0; i < n; i++)
            procedural(tex, pu[i * 2], pu[i * 2 + 1], pl[i * 3], pl[i * 3 + 1], pl[i * 3 + 2], scale, po + i * 3);
        Py_END_ALLOW_THREADS
    }
    views_release(&v);
    if (!ok) return NULL;
    Py_RETURN_NONE;
}

static PyObject *py_picture_many(PyObject *self, PyObject *args) {
    (void)self;
    PyObject *pixels, *meta, *uv, *out;
    double scale;
    if (!PyArg_ParseTuple(args, "OOOdO", &pixels, &meta, &uv, &scale, &out)) return NULL;
    Views v = {.n = 0};
    int64_t n_texel, n_pic, n, no;
    const double *px, *pu;
    const int64_t *pm;
    double *po;
    int ok = (px = view(&v, pixels, 'd', 2, 3, 0, "pixels", &n_texel)) &&
             (pm = view(&v, meta, 'q', 2, 3, 0, "meta", &n_pic)) && (pu = view(&v, uv, 'd', 2, 2, 0, "uv", &n)) &&
             (po = (double *)view(&v, out, 'd', 2, 3, 1, "out", &no));
    if (ok && (no != n || n_pic < 1 || pm[0] < 0 || pm[1] <= 0 || pm[2] <= 0 || pm[0] + pm[1] * pm[2] > n_texel)) {
        PyErr_SetString(PyExc_ValueError, "picture_many: bad picture or array lengths");
        ok = 0;
    }
    if (ok) {
        Py_BEGIN_ALLOW_THREADS
        for (int64_t i = 0; i < n; i++) picture(px, pm, 0, pu[i * 2], pu[i * 2 + 1], scale, po + i * 3);
        Py_END_ALLOW_THREADS
    }
    views_release(&v);
    if (!ok) return NULL;
    Py_RETURN_NONE;
}

static PyObject *py_srgb8(PyObject *self, PyObject *args) {
    (void)self;
    PyObject *src, *base, *thresholds, *dst;
    if (!PyArg_ParseTuple(args, "OOOO", &src, &base, &thresholds, &dst)) return NULL;
    Views v = {.n = 0};
    int64_t n, n_base, n_thr, n_dst;
    const float *ps, *pt;
    const uint8_t *pb;
    uint8_t *pd;
    int ok = (ps = view(&v, src, 'f', 1, 0, 0, "src", &n)) && (pb = view(&v, base, 'B', 1, 0, 0, "base", &n_base)) &&
             (pt = view(&v, thresholds, 'f', 1, 256, 0, "thresholds", &n_thr)) &&
             (pd = (uint8_t *)view(&v, dst, 'B', 1, 0, 1, "dst", &n_dst));
    if (ok && n_dst != n) {
        PyErr_SetString(PyExc_ValueError, "srgb8: src and dst have different lengths");
        ok = 0;
    }
    if (ok && n_base <= (SRGB_ONE_BITS >> SRGB_SHIFT)) {
        PyErr_SetString(PyExc_ValueError, "srgb8: the bucket table does not reach 1.0");
        ok = 0;
    }
    if (ok) {
        Py_BEGIN_ALLOW_THREADS
        srgb8_codes(ps, n, pb, pt, pd);
        Py_END_ALLOW_THREADS
    }
    views_release(&v);
    if (!ok) return NULL;
    Py_RETURN_NONE;
}

static PyMethodDef methods[] = {
    {"render", py_render, METH_VARARGS, render_doc},
    {"closest_hits", py_closest_hits, METH_VARARGS, closest_hits_doc},
    {"surfaces", py_surfaces, METH_VARARGS, surfaces_doc},
    {"occluded", py_occluded, METH_VARARGS, occluded_doc},
    {"local_intersect", py_local_intersect, METH_VARARGS,
     "local_intersect(kind, p0, p1, ox, oy, oz, dx, dy, dz, tmin) -> (t, aux): an analytic kind's ray test in its "
     "object CS, through the kernel's dispatch."},
    {"local_surface", py_local_surface, METH_VARARGS,
     "local_surface(kind, p0, p1, aux, lx, ly, lz, need_uv) -> (mx, my, mz, u, v): its normal (not unit) and "
     "(u, v) at an object-space hit."},
    {"uniform", py_uniform, METH_VARARGS, "uniform(ix, iy, k, salt): the jitter in (0, 1) of sample k of a pixel."},
    {"pymod", py_pymod, METH_VARARGS, "pymod(a, b): numpy's float modulo, as the kernel computes it."},
    {"procedural", py_procedural, METH_VARARGS, "procedural(tex, u, v, x, y, z, scale) -> (r, g, b)"},
    {"procedural_many", py_procedural_many, METH_VARARGS, "procedural_many(tex, uv, local, scale, out)"},
    {"picture_many", py_picture_many, METH_VARARGS, "picture_many(pixels, meta, uv, scale, out): picture 0."},
    {"srgb8", py_srgb8, METH_VARARGS,
     "srgb8(src, base, thresholds, dst): dst (uint8) = the 8-bit sRGB codes of src (float32), through "
     "image.py's bucket table base (uint8) and its 256 thresholds (float32)."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "_kernel",
                                    "The Phong ray tracer's compiled kernel (fdd_engine/render/kernel.c).", -1,
                                    methods, NULL, NULL, NULL, NULL};

static int add_ints(PyObject *dict, const char *const *names, const int *values, int n) {
    for (int i = 0; i < n; i++) {
        PyObject *x = PyLong_FromLong(values[i]);
        if (!x || PyDict_SetItemString(dict, names[i], x) < 0) {
            Py_XDECREF(x);
            return -1;
        }
        Py_DECREF(x);
    }
    return 0;
}

static PyObject *triples(const double (*rows)[3], int n) {
    PyObject *t = PyTuple_New(n);
    for (int i = 0; t && i < n; i++) {
        PyObject *r = Py_BuildValue("(ddd)", rows[i][0], rows[i][1], rows[i][2]);
        if (!r) {
            Py_DECREF(t);
            return NULL;
        }
        PyTuple_SET_ITEM(t, i, r);
    }
    return t;
}

PyMODINIT_FUNC PyInit__kernel(void) {
    static const char *const layout_names[] = {
        "PI_KIND", "PI_SEG0", "PI_NSEG", "PI_CHUNK0", "PI_NCHUNK", "PI_STATE_A", "PI_STATE_B", "PI_NEEDS_UV",
        "PI_CONVEX", "PI_COLS", "PF_P0", "PF_P1", "PF_W", "PF_BX", "PF_BY", "PF_BZ", "PF_BR", "PF_CX", "PF_CR2",
        "PF_EYE", "PF_NRM", "PF_COLS", "ST_COLOUR", "ST_TEXTURE", "ST_PICTURE", "SF_KD", "SF_KS", "SF_KE",
        "SF_N", "SF_SCALE", "SF_COLS", "TUBE_CHUNK", "SEG_COLS", "CHUNK_COLS", "STACK", "CAM_COLS"};
    static const int layout_values[] = {
        PI_KIND, PI_SEG0, PI_NSEG, PI_CHUNK0, PI_NCHUNK, PI_STATE_A, PI_STATE_B, PI_NEEDS_UV, PI_CONVEX, PI_COLS,
        PF_P0, PF_P1, PF_W, PF_BX, PF_BY, PF_BZ, PF_BR, PF_CX, PF_CR2, PF_EYE, PF_NRM, PF_COLS, ST_COLOUR,
        ST_TEXTURE, ST_PICTURE, SF_KD, SF_KS, SF_KE, SF_N, SF_SCALE, SF_COLS, TUBE_CHUNK, SEG_COLS, CHUNK_COLS,
        STACK, CAM_COLS};
    static const char *const kind_names[] = {"sphere", "cylinder", "plane", "tube", "torus"};
    static const int kind_values[] = {KIND_SPHERE, KIND_CYLINDER, KIND_PLANE, KIND_TUBE, KIND_TORUS};
    static const char *const falloff_names[] = {"none", "inverse-square"};
    static const int falloff_values[] = {FALLOFF_NONE, FALLOFF_INVERSE_SQUARE};
    PyObject *m = PyModule_Create(&module);
    if (!m) return NULL;
    PyObject *layout = PyDict_New(), *kinds = PyDict_New(), *falloffs = PyDict_New();
    PyObject *names = PyTuple_New(N_TEXTURES), *dims = PyTuple_New(N_TEXTURES);
    int bad = !layout || !kinds || !falloffs || !names || !dims ||
              add_ints(layout, layout_names, layout_values, (int)(sizeof layout_values / sizeof(int))) < 0 ||
              add_ints(kinds, kind_names, kind_values, N_KINDS) < 0 ||
              add_ints(falloffs, falloff_names, falloff_values, 2) < 0;
    for (int i = 0; !bad && i < N_TEXTURES; i++) {
        PyTuple_SET_ITEM(names, i, PyUnicode_FromString(TEXTURE_NAMES[i]));
        PyTuple_SET_ITEM(dims, i, PyLong_FromLong(TEXTURE_DIMS[i]));
    }
    bad = bad || PyModule_AddObject(m, "LAYOUT", layout) < 0;
    if (!bad) layout = NULL;
    bad = bad || PyModule_AddObject(m, "KIND_CODES", kinds) < 0;
    if (!bad) kinds = NULL;
    bad = bad || PyModule_AddObject(m, "FALLOFF_CODES", falloffs) < 0;
    if (!bad) falloffs = NULL;
    bad = bad || PyModule_AddObject(m, "TEXTURE_NAMES", names) < 0;
    if (!bad) names = NULL;
    bad = bad || PyModule_AddObject(m, "TEXTURE_DIMS", dims) < 0;
    if (!bad) dims = NULL;
    bad = bad || PyModule_AddObject(m, "RUBIK", triples(RUBIK, 6)) < 0 ||
          PyModule_AddObject(m, "DEEP", Py_BuildValue("(ddd)", DEEP[0], DEEP[1], DEEP[2])) < 0 ||
          PyModule_AddObject(m, "CREST", Py_BuildValue("(ddd)", CREST[0], CREST[1], CREST[2])) < 0 ||
          PyModule_AddObject(m, "LIGHT_V", PyFloat_FromDouble(LIGHT_V)) < 0 ||
          PyModule_AddObject(m, "DARK_V", PyFloat_FromDouble(DARK_V)) < 0 ||
          PyModule_AddObject(m, "TMIN", PyFloat_FromDouble(TMIN)) < 0 ||
          PyModule_AddIntConstant(m, "SRGB_SHIFT", SRGB_SHIFT) < 0 ||
          PyModule_AddStringConstant(m, "SOURCES_SHA256", FDD_KERNEL_SOURCES) < 0;
    if (bad) {
        Py_XDECREF(layout);
        Py_XDECREF(kinds);
        Py_XDECREF(falloffs);
        Py_XDECREF(names);
        Py_XDECREF(dims);
        Py_DECREF(m);
        return NULL;
    }
    return m;
}
