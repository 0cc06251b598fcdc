/* Python's small-object arenas on transparent huge pages (fdd_engine/arenas.py; docs/frontend.md,
   "Arenas").

   pymalloc takes its memory in arenas of 1 MiB, each mapped on its own, and the kernel faults them in
   4 KiB at a time: parsing 10,000 objects touches ~250 MB and took ~68,000 page faults, a tenth of
   `fddc check`'s time, plus the TLB misses of 4 KiB pages. Here arenas are cut from large mappings
   aligned to 2 MiB and advised MADV_HUGEPAGE, so the kernel can back them with huge pages where its
   setting allows it (`madvise` or `always`); with `never` they behave as before.

   A freed arena goes on a free list and is reused first. Free arenas stay resident while they
   number at most KEEP_MIN or half the arenas in use, whichever is more (a one-shot compile
   frees its tokens before lowering fills the same arenas again; faulting them in anew cost most of
   what huge pages save); beyond that its pages go back to the kernel (MADV_DONTNEED) while its
   address stays for reuse, so a long-running process (the language server) that shrinks gives
   back what it no longer uses. The mappings are never unmapped: address space, not memory.
   Everything here runs under the GIL (pymalloc's own lock). Arenas of another size, and those
   allocated before `install`, go to the allocator that was installed before. */

#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <stdint.h>
#include <sys/mman.h>

#define HUGE_PAGE ((size_t)2 << 20)
#define CHUNK ((size_t)64 << 20) /* mapped at a time: 64 arenas of 1 MiB */
#define KEEP_MIN 64              /* freed arenas kept resident at least (64 MiB) */

static PyObjectArenaAllocator previous;
static int installed = 0;
static size_t slot = 0; /* the arena size pymalloc asks for (its first request) */

static char **chunks = NULL; /* the mappings, CHUNK bytes each */
static size_t nchunks = 0, capchunks = 0;
static char *bump = NULL, *bump_end = NULL; /* the unused rest of the newest mapping */
static void **kept = NULL, **released = NULL; /* freed arenas: resident / handed back to the kernel */
static size_t nkept = 0, nreleased = 0, capfree = 0;
static size_t live = 0; /* arenas of ours in use */

static int ours(void *p) {
    for (size_t i = 0; i < nchunks; i++)
        if ((char *)p >= chunks[i] && (char *)p < chunks[i] + CHUNK) return 1;
    return 0;
}

static int new_chunk(void) {
    if (nchunks == capchunks) {
        size_t cap = capchunks ? 2 * capchunks : 16;
        char **c = realloc(chunks, cap * sizeof *c);
        if (c == NULL) return -1;
        chunks = c;
        capchunks = cap;
    }
    size_t span = CHUNK + HUGE_PAGE; /* room to align the start to 2 MiB */
    char *m = mmap(NULL, span, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (m == MAP_FAILED) return -1;
    char *base = (char *)(((uintptr_t)m + HUGE_PAGE - 1) & ~(uintptr_t)(HUGE_PAGE - 1));
    if (base > m) munmap(m, (size_t)(base - m));
    if (base + CHUNK < m + span) munmap(base + CHUNK, (size_t)(m + span - (base + CHUNK)));
#ifdef MADV_HUGEPAGE
    madvise(base, CHUNK, MADV_HUGEPAGE); /* advice: refused (no THP in this kernel) changes nothing */
#endif
    chunks[nchunks++] = base;
    bump = base;
    bump_end = base + CHUNK;
    return 0;
}

static void *arena_alloc(void *ctx, size_t size) {
    if (slot == 0 && size > 0 && size <= CHUNK && CHUNK % size == 0) slot = size;
    if (size != slot) return previous.alloc(previous.ctx, size);
    void *p;
    if (nkept) {
        p = kept[--nkept];
    } else if (nreleased) {
        p = released[--nreleased];
    } else {
        if (bump == bump_end && new_chunk() < 0) return previous.alloc(previous.ctx, size);
        p = bump;
        bump += slot;
    }
    live++;
    return p;
}

static void arena_free(void *ctx, void *p, size_t size) {
    if (p == NULL) return;
    if (size != slot || !ours(p)) {
        previous.free(previous.ctx, p, size);
        return;
    }
    if (nkept + nreleased == capfree) { /* room for every arena of every mapping: grows with them */
        size_t cap = capfree ? 2 * capfree : 64;
        void **k = realloc(kept, cap * sizeof *k);
        if (k == NULL) goto lost;
        kept = k;
        void **r = realloc(released, cap * sizeof *r);
        if (r == NULL) goto lost;
        released = r;
        capfree = cap;
    }
    live--;
    kept[nkept++] = p;
    size_t limit = live / 2 > KEEP_MIN ? live / 2 : KEEP_MIN;
    while (nkept > limit) { /* the most recently freed go back first: the kept ones stay warm */
        void *q = kept[--nkept];
        madvise(q, slot, MADV_DONTNEED);
        released[nreleased++] = q;
    }
    return;
lost: /* no memory for the list: the pages go back, the address is not reused */
    live--;
    madvise(p, size, MADV_DONTNEED);
}

static PyObject *install(PyObject *self, PyObject *unused) {
    if (!installed) {
        PyObject_GetArenaAllocator(&previous);
        PyObjectArenaAllocator mine = {NULL, arena_alloc, arena_free};
        PyObject_SetArenaAllocator(&mine);
        installed = 1;
    }
    Py_RETURN_NONE;
}

static PyObject *stats(PyObject *self, PyObject *unused) {
    return Py_BuildValue("{s:i,s:n,s:n,s:n,s:n,s:n}", "installed", installed, "arena", (Py_ssize_t)slot,
                         "mappings", (Py_ssize_t)nchunks, "live", (Py_ssize_t)live, "kept", (Py_ssize_t)nkept,
                         "released", (Py_ssize_t)nreleased);
}

static PyMethodDef methods[] = {
    {"install", install, METH_NOARGS,
     "install() -> None: take pymalloc's arenas from 2 MiB-aligned mappings advised for huge pages (once "
     "per process; later calls do nothing)"},
    {"stats", stats, METH_NOARGS,
     "stats() -> dict: installed, arena size, mappings, arenas in use, free ones kept and released"},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "fdd_engine._arenas", "pymalloc arenas on huge pages", -1,
                                    methods};

PyMODINIT_FUNC PyInit__arenas(void) { return PyModule_Create(&module); }
