/* The front end's per-token loop in C: token conversion and the plain LALR pass (fdd_lang/parser.py).

   The grammar is not here. `Table` runs the LALR table Lark generates from grammars/fdd.lark
   (parser.py recodes it once into arrays and hands it over), and a rule's reduction does what
   Lark's tree builder does (the child filter, single-child expansion, the inlined `_rules` and `x*`
   helpers as lists) before calling the rule's callback, the same callback Lark's own parser calls
   on the recovery path. The callbacks of the few rules that make most nodes are written here
   (`Builder`); the rest are Python. `convert` turns the lexer's line tokens into the grammar tokens
   (parser.Token) both paths read.

   Built at install (setup.py, `make setup`); parser.py refuses to start with a module older than
   this file. */

#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <structmember.h>
#include <stdint.h>
#include <string.h>

/* ------------------------------------------------------------------ configuration (set once) */

static PyTypeObject *token_type;          /* parser.Token: a str subclass with slots */
static PyTypeObject *linetok_type, *linescan_type; /* lexer.LineTok, lexer.LineScan */
static Py_ssize_t off_type, off_line, off_column, off_end_line, off_end_column;
/* the lexer's raw kinds, compared by identity as lexer.py's users do */
static PyObject *k_word, *k_dotted, *k_number, *k_string, *k_ustring, *k_dotdot, *k_punct, *k_comment,
    *k_bad;
static PyObject *header_prefix;
static PyObject *miss;                    /* parser._MISS */
static PyObject *t_number, *t_string, *t_header, *t_dotted, *t_dotdot, *t_interp, *t_name;
static PyObject *s_e102, *s_e104, *s_e104_msg, *s_type, *s_span, *t_d;

static int configured = 0;

static Py_ssize_t slot_offset(PyTypeObject *tp, const char *name) {
    PyObject *d = PyDict_GetItemString(tp->tp_dict, name); /* borrowed */
    if (d == NULL || !Py_IS_TYPE(d, &PyMemberDescr_Type)) {
        PyErr_Format(PyExc_TypeError, "Token has no slot %s", name);
        return -1;
    }
    PyMemberDef *m = ((PyMemberDescrObject *)d)->d_member;
    if (m->type != T_OBJECT_EX) {
        PyErr_Format(PyExc_TypeError, "Token slot %s is not an object slot", name);
        return -1;
    }
    return m->offset;
}

/* configure(Token, header_prefix, miss): the parser's token class and constants (parser.py) */
static PyObject *configure(PyObject *self, PyObject *args) {
    PyObject *tok, *prefix, *m;
    if (!PyArg_ParseTuple(args, "O!UO", &PyType_Type, &tok, &prefix, &m)) return NULL;
    if (!PyType_IsSubtype((PyTypeObject *)tok, &PyUnicode_Type)) {
        PyErr_SetString(PyExc_TypeError, "Token must be a str subclass");
        return NULL;
    }
    if (k_word == NULL) {
        PyErr_SetString(PyExc_RuntimeError, "_cparse.configure_lexer must be called first");
        return NULL;
    }
    if ((off_type = slot_offset((PyTypeObject *)tok, "type")) < 0 ||
        (off_line = slot_offset((PyTypeObject *)tok, "line")) < 0 ||
        (off_column = slot_offset((PyTypeObject *)tok, "column")) < 0 ||
        (off_end_line = slot_offset((PyTypeObject *)tok, "end_line")) < 0 ||
        (off_end_column = slot_offset((PyTypeObject *)tok, "end_column")) < 0)
        return NULL;
    Py_XSETREF(token_type, (PyTypeObject *)Py_NewRef(tok));
    Py_XSETREF(header_prefix, Py_NewRef(prefix));
    Py_XSETREF(miss, Py_NewRef(m));
#define INTERN(var, text) if (var == NULL && (var = PyUnicode_InternFromString(text)) == NULL) return NULL
    INTERN(t_number, "NUMBER");
    INTERN(t_string, "STRING");
    INTERN(t_header, "HEADER");
    INTERN(t_dotted, "DOTTED");
    INTERN(t_dotdot, "DOTDOT");
    INTERN(t_interp, "INTERP");
    INTERN(t_name, "NAME");
    INTERN(s_e102, "E102");
    INTERN(s_e104, "E104");
    INTERN(s_e104_msg, "unterminated string: missing closing '\"'");
    INTERN(s_type, "type");
    INTERN(s_span, "span");
    INTERN(t_d, "D");
#undef INTERN
    configured = 1;
    Py_RETURN_NONE;
}

#define SLOT(o, off) (*(PyObject **)((char *)(o) + (off)))

static inline void set_slot(PyObject *o, Py_ssize_t off, PyObject *v) {
    PyObject **p = &SLOT(o, off);
    PyObject *old = *p;
    Py_INCREF(v);
    *p = v;
    Py_XDECREF(old);
}

/* str.__new__(Token, text) with its slots filled: what parser._new_token does */
static PyObject *new_token(PyObject *ttype, PyObject *text, PyObject *line, PyObject *col, PyObject *end) {
    PyObject *a = PyTuple_Pack(1, text);
    if (a == NULL) return NULL;
    PyObject *t = PyUnicode_Type.tp_new(token_type, a, NULL);
    Py_DECREF(a);
    if (t == NULL) return NULL;
    set_slot(t, off_type, ttype);
    set_slot(t, off_line, line);
    set_slot(t, off_column, col);
    set_slot(t, off_end_line, line);
    set_slot(t, off_end_column, end);
    return t;
}

static int is_interp(PyObject *text) { /* C[0-9]+\Z */
    Py_ssize_t n = PyUnicode_GET_LENGTH(text);
    if (n < 2 || PyUnicode_READ_CHAR(text, 0) != 'C') return 0;
    for (Py_ssize_t i = 1; i < n; i++) {
        Py_UCS4 ch = PyUnicode_READ_CHAR(text, i);
        if (ch < '0' || ch > '9') return 0;
    }
    return 1;
}

static int add_diag(PyObject *diags, PyObject *code, PyObject *msg, PyObject *line, PyObject *col,
                    PyObject *end) {
    PyObject *span = PyTuple_Pack(4, line, col, line, end);
    if (span == NULL) return -1;
    PyObject *d = PyTuple_Pack(3, code, msg, span);
    Py_DECREF(span);
    if (d == NULL) return -1;
    int r = PyList_Append(diags, d);
    Py_DECREF(d);
    return r;
}

static int add_index(PyObject *set, Py_ssize_t i) {
    PyObject *v = PyLong_FromSsize_t(i);
    if (v == NULL) return -1;
    int r = PySet_Add(set, v);
    Py_DECREF(v);
    return r;
}

static int unpack_tok(PyObject *pair, PyObject **line, PyObject **tok) {
    if (!PyTuple_Check(pair) || PyTuple_GET_SIZE(pair) != 2) goto bad;
    *line = PyTuple_GET_ITEM(pair, 0);
    *tok = PyTuple_GET_ITEM(pair, 1);
    if (!PyTuple_Check(*tok) || PyTuple_GET_SIZE(*tok) != 4 || !PyLong_Check(*line)) goto bad;
    return 0;
bad:
    PyErr_SetString(PyExc_TypeError, "convert takes (relative line, LineTok) pairs");
    return -1;
}

typedef struct {
    PyObject *line, *tok; /* borrowed: the relative line (an int) and the LineTok */
} Item;

/* A grammar token before (or without) its parser.Token: what the plain pass reads of it. `text` is
   owned; the positions are borrowed (from the LineToks and the relative line numbers, which outlive
   the parse); `obj` is the Token once one was made (owned), made only where a Python callback or the
   recovery path needs it: most tokens are read by the C builders and never become objects. */
typedef struct {
    PyObject *type, *text, *line, *col, *end, *obj;
} GTok;

typedef struct {
    GTok *t;
    Py_ssize_t n, cap;
} GToks;

static void gtoks_clear(GToks *g) {
    for (Py_ssize_t i = 0; i < g->n; i++) {
        Py_XDECREF(g->t[i].text);
        Py_XDECREF(g->t[i].obj);
    }
    PyMem_Free(g->t);
    g->t = NULL;
    g->n = g->cap = 0;
}

/* append a token (text stolen) */
static int gtoks_add(GToks *g, PyObject *type, PyObject *text, PyObject *line, PyObject *col, PyObject *end) {
    if (g->n == g->cap) {
        Py_ssize_t cap = g->cap ? 2 * g->cap : 128;
        GTok *t = PyMem_Realloc(g->t, cap * sizeof *t);
        if (t == NULL) {
            Py_DECREF(text);
            PyErr_NoMemory();
            return -1;
        }
        g->t = t;
        g->cap = cap;
    }
    g->t[g->n++] = (GTok){type, text, line, col, end, NULL};
    return 0;
}

/* the Token of g (a new reference; made once) */
static PyObject *gtok_object(GTok *g) {
    if (g->obj == NULL && (g->obj = new_token(g->type, g->text, g->line, g->col, g->end)) == NULL) return NULL;
    return Py_NewRef(g->obj);
}

/* every token as a Token, in a list (the recovery path, and convert's callers) */
static PyObject *gtoks_list(GToks *g) {
    PyObject *out = PyList_New(g->n);
    if (out == NULL) return NULL;
    for (Py_ssize_t i = 0; i < g->n; i++) {
        PyObject *t = gtok_object(&g->t[i]);
        if (t == NULL) {
            Py_DECREF(out);
            return NULL;
        }
        PyList_SET_ITEM(out, i, t);
    }
    return out;
}

static int same_place(PyObject *line_a, PyObject *col_a, PyObject *line_b, PyObject *col_b) {
    int a = PyObject_RichCompareBool(line_a, line_b, Py_EQ);
    return a > 0 ? PyObject_RichCompareBool(col_a, col_b, Py_EQ) : a;
}

/* parser.convert's work over a statement's tokens, into `out`; the lexical diagnostics into `diags`
   and the indexes of tokens a lexical error touches into `tainted` */
static int convert_items(Item *items, Py_ssize_t n, int classic, PyObject *words, PyObject *puncts, GToks *out,
                         PyObject *diags, PyObject *tainted) {
    PyObject *text = NULL;
    Py_ssize_t i = 0;
    PyObject *bad_line = NULL, *bad_end = NULL; /* where the last BAD character ended, when just before */
    while (i < n) {
        PyObject *line = items[i].line, *tok = items[i].tok;
        i++;
        PyObject *kind = PyTuple_GET_ITEM(tok, 0), *ttype;
        PyObject *col = PyTuple_GET_ITEM(tok, 2), *end = PyTuple_GET_ITEM(tok, 3);
        text = Py_NewRef(PyTuple_GET_ITEM(tok, 1));
        if (!PyUnicode_Check(text)) {
            PyErr_SetString(PyExc_TypeError, "a token's text must be a str");
            goto fail;
        }
        if (kind == k_number) {
            ttype = t_number;
        } else if (kind == k_punct) {
            ttype = PyDict_GetItemWithError(puncts, text);
            if (ttype == NULL) {
                if (!PyErr_Occurred()) PyErr_SetObject(PyExc_KeyError, text);
                goto fail;
            }
            if (classic && i < n && PyUnicode_GET_LENGTH(text) == 1) {
                Py_UCS4 ch = PyUnicode_READ_CHAR(text, 0);
                if (ch == '-' || ch == '+') {
                    PyObject *nline = items[i].line, *ntok = items[i].tok;
                    int touching = same_place(nline, PyTuple_GET_ITEM(ntok, 2), line, end);
                    if (touching < 0) goto fail;
                    if (PyTuple_GET_ITEM(ntok, 0) == k_number && touching) {
                        i++;
                        PyObject *merged = ch == '-' ? PyUnicode_Concat(text, PyTuple_GET_ITEM(ntok, 1))
                                                     : Py_NewRef(PyTuple_GET_ITEM(ntok, 1));
                        if (merged == NULL) goto fail;
                        Py_SETREF(text, merged);
                        ttype = t_number;
                        end = PyTuple_GET_ITEM(ntok, 3);
                    }
                }
            }
        } else if (kind == k_word) {
            ttype = PyDict_GetItemWithError(words, text);
            if (ttype == NULL) {
                if (PyErr_Occurred()) goto fail;
                ttype = is_interp(text) ? t_interp : t_name;
            }
        } else if (kind == k_comment) {
            Py_CLEAR(text);
            continue;
        } else if (kind == k_bad) {
            PyObject *msg = PyUnicode_FromFormat("unexpected character %R", text);
            if (msg == NULL) goto fail;
            int r = add_diag(diags, s_e102, msg, line, col, end);
            Py_DECREF(msg);
            if (r < 0) goto fail;
            if (out->n) {
                GTok *prev = &out->t[out->n - 1];
                int b = same_place(prev->line, prev->end, line, col);
                if (b < 0) goto fail;
                if (b && add_index(tainted, out->n - 1) < 0) goto fail;
            }
            bad_line = line;
            bad_end = end;
            Py_CLEAR(text);
            continue;
        } else if (kind == k_string) {
            Py_SETREF(text, PyUnicode_Substring(text, 1, PyUnicode_GET_LENGTH(text) - 1));
            if (text == NULL) goto fail;
            ttype = t_string;
        } else if (kind == k_ustring) {
            if (add_diag(diags, s_e104, s_e104_msg, line, col, end) < 0) goto fail;
            Py_SETREF(text, PyUnicode_Substring(text, 1, PyUnicode_GET_LENGTH(text)));
            if (text == NULL) goto fail;
            ttype = t_string;
            if (add_index(tainted, out->n) < 0) goto fail;
        } else if (kind == k_dotted) {
            int h = PyUnicode_Tailmatch(text, header_prefix, 0, PY_SSIZE_T_MAX, -1);
            if (h < 0) goto fail;
            ttype = h ? t_header : t_dotted;
        } else if (kind == k_dotdot) {
            ttype = t_dotdot;
        } else {
            PyErr_Format(PyExc_ValueError, "unknown token kind %R", kind);
            goto fail;
        }
        int r = gtoks_add(out, ttype, text, line, col, end);
        text = NULL;
        if (r < 0) goto fail;
        if (bad_line != NULL) {
            int b = same_place(bad_line, bad_end, line, col);
            if (b < 0) goto fail;
            if (b && add_index(tainted, out->n - 1) < 0) goto fail;
            bad_line = bad_end = NULL;
        }
    }
    return 0;
fail:
    Py_XDECREF(text);
    return -1;
}

/* (tokens, diags, tainted) as parser.convert gives them */
static PyObject *converted(Item *items, Py_ssize_t n, int classic, PyObject *words, PyObject *puncts) {
    GToks g = {0};
    PyObject *diags = PyList_New(0), *tainted = PySet_New(NULL), *v = NULL;
    if (diags != NULL && tainted != NULL && convert_items(items, n, classic, words, puncts, &g, diags, tainted) == 0) {
        PyObject *toks = gtoks_list(&g);
        if (toks != NULL) v = Py_BuildValue("(NOO)", toks, diags, tainted);
    }
    Py_XDECREF(diags);
    Py_XDECREF(tainted);
    gtoks_clear(&g);
    return v;
}

static int check_configured(void) {
    if (!configured) {
        PyErr_SetString(PyExc_RuntimeError, "_cparse.configure was not called");
        return -1;
    }
    return 0;
}

/* convert(rel_tokens, classic, words, puncts) -> (tokens, diags, tainted): parser.convert */
static PyObject *convert(PyObject *self, PyObject *args) {
    PyObject *rel, *words, *puncts;
    int classic;
    if (!PyArg_ParseTuple(args, "O!pO!O!", &PyList_Type, &rel, &classic, &PyDict_Type, &words, &PyDict_Type,
                          &puncts))
        return NULL;
    if (check_configured() < 0) return NULL;
    Py_ssize_t n = PyList_GET_SIZE(rel);
    Item *items = PyMem_Malloc((n ? n : 1) * sizeof(Item));
    if (items == NULL) return PyErr_NoMemory();
    for (Py_ssize_t i = 0; i < n; i++)
        if (unpack_tok(PyList_GET_ITEM(rel, i), &items[i].line, &items[i].tok) < 0) {
            PyMem_Free(items);
            return NULL;
        }
    PyObject *r = converted(items, n, classic, words, puncts);
    PyMem_Free(items);
    return r;
}

static int scan_tokens(PyObject *scans, Py_ssize_t li, PyObject **tokens) {
    PyObject *scan = PyList_GET_ITEM(scans, li);
    if (!PyTuple_Check(scan) || PyTuple_GET_SIZE(scan) < 1 || !PyTuple_Check(PyTuple_GET_ITEM(scan, 0))) {
        PyErr_SetString(PyExc_TypeError, "scans must be LineScans");
        return -1;
    }
    *tokens = PyTuple_GET_ITEM(scan, 0);
    return 0;
}

/* The (relative line, LineTok) items of the statement at [line, index] .. [end_line, end_index] of the
   scans, comments included, and whether its first significant word is NEW (a classic statement).
   *items and *lines (the relative line numbers the items borrow) are the caller's to free. */
static int range_items(PyObject *scans, Py_ssize_t line, Py_ssize_t index, Py_ssize_t end_line,
                       Py_ssize_t end_index, Item **items, Py_ssize_t *count, PyObject **lines, int *classic) {
    *items = NULL;
    *lines = NULL;
    Py_ssize_t nscans = PyList_GET_SIZE(scans);
    if (line < 0 || end_line < line || end_line >= nscans) {
        PyErr_SetString(PyExc_IndexError, "statement outside the scans");
        return -1;
    }
    Py_ssize_t n = 0;
    for (Py_ssize_t li = line; li <= end_line; li++) {
        PyObject *toks;
        if (scan_tokens(scans, li, &toks) < 0) return -1;
        Py_ssize_t a = li == line ? index : 0, b = li == end_line ? end_index + 1 : PyTuple_GET_SIZE(toks);
        if (a < 0 || b > PyTuple_GET_SIZE(toks)) {
            PyErr_SetString(PyExc_IndexError, "statement outside its line's tokens");
            return -1;
        }
        if (b > a) n += b - a;
    }
    *items = PyMem_Malloc((n ? n : 1) * sizeof(Item));
    *lines = PyList_New(end_line - line + 1);
    if (*items == NULL || *lines == NULL) {
        PyErr_NoMemory();
        return -1;
    }
    Py_ssize_t k = 0;
    *classic = -1;
    for (Py_ssize_t li = line; li <= end_line; li++) {
        PyObject *toks, *rel = PyLong_FromSsize_t(li - line);
        if (rel == NULL) return -1;
        PyList_SET_ITEM(*lines, li - line, rel);
        scan_tokens(scans, li, &toks);
        Py_ssize_t a = li == line ? index : 0, b = li == end_line ? end_index + 1 : PyTuple_GET_SIZE(toks);
        for (Py_ssize_t j = a; j < b; j++) {
            PyObject *tok = PyTuple_GET_ITEM(toks, j);
            if (!PyTuple_Check(tok) || PyTuple_GET_SIZE(tok) != 4) {
                PyErr_SetString(PyExc_TypeError, "a line's tokens must be LineToks");
                return -1;
            }
            if (*classic < 0 && PyTuple_GET_ITEM(tok, 0) != k_comment) {
                PyObject *text = PyTuple_GET_ITEM(tok, 1);
                *classic = PyTuple_GET_ITEM(tok, 0) == k_word && PyUnicode_Check(text) &&
                           PyUnicode_CompareWithASCIIString(text, "NEW") == 0;
            }
            (*items)[k].line = rel;
            (*items)[k].tok = tok;
            k++;
        }
    }
    if (*classic < 0) *classic = 0;
    *count = k;
    return 0;
}

/* convert_range(scans, line, index, end_line, end_index, classic_words, extended_words, puncts)
   -> (tokens, diags, tainted, classic): a statement's grammar tokens straight from the line scans
   (statements.statement_tokens and parser.convert in one), in the dialect its first word names */
static PyObject *convert_range(PyObject *self, PyObject *args) {
    PyObject *scans, *cwords, *ewords, *puncts, *lines, *r = NULL;
    Py_ssize_t line, index, end_line, end_index, k;
    Item *items;
    int classic;
    if (!PyArg_ParseTuple(args, "O!nnnnO!O!O!", &PyList_Type, &scans, &line, &index, &end_line, &end_index,
                          &PyDict_Type, &cwords, &PyDict_Type, &ewords, &PyDict_Type, &puncts))
        return NULL;
    if (check_configured() < 0) return NULL;
    if (range_items(scans, line, index, end_line, end_index, &items, &k, &lines, &classic) == 0) {
        PyObject *conv = converted(items, k, classic, classic ? cwords : ewords, puncts);
        if (conv != NULL) {
            r = Py_BuildValue("(OOOO)", PyTuple_GET_ITEM(conv, 0), PyTuple_GET_ITEM(conv, 1),
                              PyTuple_GET_ITEM(conv, 2), classic ? Py_True : Py_False);
            Py_DECREF(conv);
        }
    }
    PyMem_Free(items);
    Py_XDECREF(lines);
    return r;
}

/* Append the pair (a, b) to list; -1 with the error set when that fails. */

/* One line's part in the split (statements.summarize): the first and last significant token before
   its first statement start (-1, -1), the (first, last) token of each statement that starts on it (in
   `starts`, 2 per statement, `*nstarts` of them), the depth at its end and the column of a `~` (-1). */
typedef struct {
    Py_ssize_t pre_first, pre_last, depth, tilde, nstarts, cap;
    Py_ssize_t *starts;
} Summary;

static int add_start(Summary *m, Py_ssize_t a, Py_ssize_t b) {
    if (m->nstarts * 2 + 2 > m->cap) {
        Py_ssize_t cap = m->cap ? 2 * m->cap : 16;
        Py_ssize_t *p = PyMem_Realloc(m->starts, cap * sizeof *p);
        if (p == NULL) {
            PyErr_NoMemory();
            return -1;
        }
        m->starts = p;
        m->cap = cap;
    }
    m->starts[2 * m->nstarts] = a;
    m->starts[2 * m->nstarts + 1] = b;
    m->nstarts++;
    return 0;
}

static int summary_of(PyObject *toks, Py_ssize_t depth, PyObject *words, Summary *m) {
    Py_ssize_t n = PyTuple_GET_SIZE(toks), cur_a = -1, cur_b = -1;
    int first = 1;
    m->pre_first = m->pre_last = m->tilde = -1;
    m->nstarts = 0;
    for (Py_ssize_t ti = 0; ti < n; ti++) {
        PyObject *tok = PyTuple_GET_ITEM(toks, ti);
        if (!PyTuple_Check(tok) || PyTuple_GET_SIZE(tok) != 4) {
            PyErr_SetString(PyExc_TypeError, "a line's tokens must be LineToks");
            return -1;
        }
        PyObject *kind = PyTuple_GET_ITEM(tok, 0), *text = PyTuple_GET_ITEM(tok, 1);
        if (kind == k_comment) continue;
        if (!PyUnicode_Check(text)) {
            PyErr_SetString(PyExc_TypeError, "a token's text must be a str");
            return -1;
        }
        if (kind == k_punct) {
            Py_UCS4 c = PyUnicode_GET_LENGTH(text) == 1 ? PyUnicode_READ_CHAR(text, 0) : 0;
            if (c == '(' || c == '{') {
                depth++;
            } else if (c == ')' || c == '}') {
                if (depth) depth--;
            } else if (c == '~' && (depth == 0 || first)) {
                m->tilde = PyLong_AsSsize_t(PyTuple_GET_ITEM(tok, 2));
                if (m->tilde == -1 && PyErr_Occurred()) return -1;
                break;
            }
        } else if (kind == k_word || kind == k_dotted) {
            int start = kind == k_word ? PySet_Contains(words, text)
                                       : PyUnicode_Tailmatch(text, header_prefix, 0, PY_SSIZE_T_MAX, -1);
            if (start < 0) return -1;
            if (start && (depth == 0 || first)) {
                if (cur_a >= 0 && add_start(m, cur_a, cur_b) < 0) return -1;
                cur_a = cur_b = ti;
                depth = 0;
                first = 0;
                continue;
            }
        }
        if (cur_a >= 0)
            cur_b = ti;
        else if (m->pre_first < 0)
            m->pre_first = m->pre_last = ti;
        else
            m->pre_last = ti;
        first = 0;
    }
    if (cur_a >= 0 && add_start(m, cur_a, cur_b) < 0) return -1;
    m->depth = depth;
    return 0;
}

/* summarize(tokens, depth, statement_words) -> (pre_first, pre_last, ((first, last), ...), depth, tilde) */
static PyObject *summarize(PyObject *self, PyObject *args) {
    PyObject *toks, *words;
    Py_ssize_t depth;
    if (!PyArg_ParseTuple(args, "O!nO!", &PyTuple_Type, &toks, &depth, &PySet_Type, &words)) return NULL;
    if (check_configured() < 0) return NULL;
    Summary m = {0};
    PyObject *starts = NULL, *v = NULL;
    if (summary_of(toks, depth, words, &m) < 0) goto done;
    if ((starts = PyTuple_New(m.nstarts)) == NULL) goto done;
    for (Py_ssize_t i = 0; i < m.nstarts; i++) {
        PyObject *pair = Py_BuildValue("(nn)", m.starts[2 * i], m.starts[2 * i + 1]);
        if (pair == NULL) goto done;
        PyTuple_SET_ITEM(starts, i, pair);
    }
    v = Py_BuildValue("(nnOnn)", m.pre_first, m.pre_last, starts, m.depth, m.tilde);
done:
    Py_XDECREF(starts);
    PyMem_Free(m.starts);
    return v;
}

static PyObject *make_node(PyTypeObject *node, Py_ssize_t n, PyObject **fields);

/* Stmt(line, index, end_line, end_index, junk, fast) appended to `out` */
static int add_stmt(PyObject *out, PyTypeObject *stmt, Py_ssize_t l0, Py_ssize_t i0, Py_ssize_t l1, Py_ssize_t i1,
                    int junk, int fast) {
    PyObject *f[6] = {PyLong_FromSsize_t(l0), PyLong_FromSsize_t(i0), PyLong_FromSsize_t(l1),
                      PyLong_FromSsize_t(i1), PyBool_FromLong(junk), PyBool_FromLong(fast)};
    PyObject *v = make_node(stmt, 6, f);
    if (v == NULL) return -1;
    int r = PyList_Append(out, v);
    Py_DECREF(v);
    return r;
}

/* walk(scans, start, sync_from, statement_words, Stmt) -> (statements, tilde, synced): statements.walk,
   whose docstring says what it does (sync_from -1: none; tilde and synced None when there is none) */
static PyObject *walk(PyObject *self, PyObject *args) {
    PyObject *scans, *words, *stmt;
    Py_ssize_t start, sync_from;
    if (!PyArg_ParseTuple(args, "O!nnO!O!", &PyList_Type, &scans, &start, &sync_from, &PySet_Type, &words,
                          &PyType_Type, &stmt))
        return NULL;
    if (check_configured() < 0) return NULL;
    if (!PyType_IsSubtype((PyTypeObject *)stmt, &PyTuple_Type)) {
        PyErr_SetString(PyExc_TypeError, "Stmt must be a tuple type");
        return NULL;
    }
    PyTypeObject *st = (PyTypeObject *)stmt;
    PyObject *out = PyList_New(0), *v = NULL;
    if (out == NULL) return NULL;
    Summary m = {0};
    Py_ssize_t depth = 0, n = PyList_GET_SIZE(scans), tilde_line = -1, tilde_col = -1, synced = -1;
    Py_ssize_t cur[4] = {0, 0, 0, 0};
    int have = 0, junk = 0;
#define FLUSH() if (have && add_stmt(out, st, cur[0], cur[1], cur[2], cur[3], junk, 0) < 0) goto done
    for (Py_ssize_t li = start < 0 ? 0 : start; li < n; li++) {
        PyObject *scan = PyList_GET_ITEM(scans, li);
        if (!PyTuple_Check(scan) || PyTuple_GET_SIZE(scan) != 4 || !PyTuple_Check(PyTuple_GET_ITEM(scan, 0))) {
            PyErr_SetString(PyExc_TypeError, "walk: a scan must be a LineScan");
            goto done;
        }
        if (PyTuple_GET_ITEM(scan, 3) != Py_None) { /* a fast line: a whole statement */
            if (sync_from >= 0 && li >= sync_from) {
                synced = li;
                break;
            }
            FLUSH();
            have = 0;
            if (add_stmt(out, st, li, -1, li, -1, 0, 1) < 0) goto done;
            depth = 0;
            continue;
        }
        PyObject *toks = PyTuple_GET_ITEM(scan, 0);
        if (PyTuple_GET_SIZE(toks) == 0) continue;
        if (summary_of(toks, depth, words, &m) < 0) goto done;
        depth = m.depth;
        if (sync_from >= 0 && li >= sync_from && m.pre_first < 0 && m.nstarts) {
            synced = li;
            break;
        }
        if (m.pre_first >= 0) {
            if (!have) {
                cur[0] = li, cur[1] = m.pre_first, junk = 1, have = 1;
            }
            cur[2] = li, cur[3] = m.pre_last;
        }
        for (Py_ssize_t k = 0; k < m.nstarts; k++) {
            FLUSH();
            cur[0] = cur[2] = li, cur[1] = m.starts[2 * k], cur[3] = m.starts[2 * k + 1], junk = 0, have = 1;
        }
        if (m.tilde >= 0) {
            tilde_line = li, tilde_col = m.tilde;
            break;
        }
    }
    FLUSH();
#undef FLUSH
    PyObject *tilde = tilde_line >= 0 ? Py_BuildValue("(nn)", tilde_line, tilde_col) : Py_NewRef(Py_None);
    PyObject *sync = tilde ? (synced >= 0 ? PyLong_FromSsize_t(synced) : Py_NewRef(Py_None)) : NULL;
    if (sync != NULL) v = PyTuple_Pack(3, out, tilde, sync);
    Py_XDECREF(tilde);
    Py_XDECREF(sync);
done:
    Py_DECREF(out);
    PyMem_Free(m.starts);
    return v;
}

/* ------------------------------------------------------------------ the lexer (fdd_lang/lexer.py) */

/* White space between tokens: what str.split() would not keep inside a token, less the line and
   paragraph ends the editor counts as lines (only these, so every other character is a token). */
static inline int is_space(Py_UCS4 c) {
    return c == ' ' || c == '\t' || c == '\f' || c == '\v' || (c >= 0x1c && c <= 0x1f) || c == 0x85 ||
           c == 0xa0 || c == 0x2028 || c == 0x2029 || c == 0xfeff || c == '\n';
}

/* Python's \w and \d for str: a name starts with a letter or `_` (any script) and goes on with
   letters, digits and `_`, as in most languages (and as `str.isidentifier` nearly has it). */
static inline int is_word(Py_UCS4 c) {
    if (c < 128) return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
    return Py_UNICODE_ISALNUM(c);
}

static inline int is_name_start(Py_UCS4 c) {
    if (c < 128) return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_';
    return Py_UNICODE_ISALNUM(c) && !Py_UNICODE_ISDECIMAL(c);
}

static inline int is_digit(Py_UCS4 c) { return c >= '0' && c <= '9'; }


/* the first "*)" at or after `from`, or -1 */
static Py_ssize_t comment_end(int kind, const void *data, Py_ssize_t n, Py_ssize_t from) {
    for (Py_ssize_t i = from; i + 1 < n; i++)
        if (PyUnicode_READ(kind, data, i) == '*' && PyUnicode_READ(kind, data, i + 1) == ')') return i;
    return -1;
}

static int add_linetok(PyObject *out, PyObject *kind, PyObject *line, Py_ssize_t col, Py_ssize_t end) {
    PyObject *text = PyUnicode_Substring(line, col, end);
    PyObject *c = text ? PyLong_FromSsize_t(col) : NULL;
    PyObject *e = c ? PyLong_FromSsize_t(end) : NULL;
    PyObject *t = e ? linetok_type->tp_alloc(linetok_type, 4) : NULL;
    if (t == NULL) {
        Py_XDECREF(text);
        Py_XDECREF(c);
        Py_XDECREF(e);
        return -1;
    }
    PyTuple_SET_ITEM(t, 0, Py_NewRef(kind));
    PyTuple_SET_ITEM(t, 1, text);
    PyTuple_SET_ITEM(t, 2, c);
    PyTuple_SET_ITEM(t, 3, e);
    int r = PyList_Append(out, t);
    Py_DECREF(t);
    return r;
}

/* LineScan(tuple(toks), in_comment, open_col, fast): steals toks (a list) and fast (None, or the syntax
   node of a line the classic reader took whole) */
static PyObject *make_scan(PyObject *toks, int in_comment, Py_ssize_t open_col, PyObject *fast) {
    PyObject *tup = toks ? PyList_AsTuple(toks) : NULL;
    Py_XDECREF(toks);
    PyObject *col = tup ? PyLong_FromSsize_t(open_col) : NULL;
    PyObject *s = col ? linescan_type->tp_alloc(linescan_type, 4) : NULL;
    if (s == NULL) {
        Py_XDECREF(tup);
        Py_XDECREF(col);
        Py_DECREF(fast);
        return NULL;
    }
    PyTuple_SET_ITEM(s, 0, tup);
    PyTuple_SET_ITEM(s, 1, PyBool_FromLong(in_comment));
    PyTuple_SET_ITEM(s, 2, col);
    PyTuple_SET_ITEM(s, 3, fast);
    return s;
}

static PyObject *line_scan(PyObject *toks, int in_comment, Py_ssize_t open_col) { /* steals toks (a list) */
    return make_scan(toks, in_comment, open_col, Py_NewRef(Py_None));
}

/* scan_line(line, in_comment) -> LineScan: the tokens of one line (see lexer.scan_line) */
static PyObject *scan_text(PyObject *line, int in_comment) {
    int kind = PyUnicode_KIND(line);
    const void *data = PyUnicode_DATA(line);
    Py_ssize_t n = PyUnicode_GET_LENGTH(line), pos = 0;
    PyObject *out = PyList_New(0);
    if (out == NULL) return NULL;
#define READ(i) PyUnicode_READ(kind, data, (i))
#define ADD(k, a, b) if (add_linetok(out, (k), line, (a), (b)) < 0) goto fail
    if (in_comment) {
        Py_ssize_t close = comment_end(kind, data, n, 0);
        if (close < 0) {
            if (n) ADD(k_comment, 0, n);
            return line_scan(out, 1, -1);
        }
        ADD(k_comment, 0, close + 2);
        pos = close + 2;
    }
    for (;;) {
        while (pos < n && is_space(READ(pos))) pos++;
        if (pos >= n) return line_scan(out, 0, -1);
        Py_UCS4 c = READ(pos);
        Py_ssize_t e = pos + 1;
        if (c == '#') { /* a line comment: the rest of the line */
            while (e < n && READ(e) != '\n') e++;
            ADD(k_comment, pos, e);
        } else if (c == '(' && e < n && READ(e) == '*') { /* a block comment, maybe going on below */
            Py_ssize_t close = comment_end(kind, data, n, pos + 2);
            if (close < 0) {
                ADD(k_comment, pos, n);
                return line_scan(out, 1, pos);
            }
            e = close + 2;
            ADD(k_comment, pos, e);
        } else if (c == '"') { /* a string; without its closing quote on this line, E104 later */
            while (e < n && READ(e) != '"' && READ(e) != '\n') e++;
            if (e < n && READ(e) == '"') {
                ADD(k_string, pos, e + 1);
                e++;
            } else {
                ADD(k_ustring, pos, e);
            }
        } else if (is_name_start(c)) { /* a word, or words joined by dots (a generator, a header) */
            int dotted = 0;
            while (e < n && is_word(READ(e))) e++;
            while (e + 1 < n && READ(e) == '.' && is_name_start(READ(e + 1))) {
                e += 2;
                while (e < n && is_word(READ(e))) e++;
                dotted = 1;
            }
            ADD(dotted ? k_dotted : k_word, pos, e);
        } else if (is_digit(c)) { /* 12, 1.5, 2e-3, 1.5E+10 */
            while (e < n && is_digit(READ(e))) e++;
            if (e + 1 < n && READ(e) == '.' && is_digit(READ(e + 1))) {
                e += 2;
                while (e < n && is_digit(READ(e))) e++;
            }
            if (e < n && (READ(e) == 'e' || READ(e) == 'E')) {
                Py_ssize_t j = e + 1;
                if (j < n && (READ(j) == '+' || READ(j) == '-')) j++;
                if (j < n && is_digit(READ(j))) {
                    while (j < n && is_digit(READ(j))) j++;
                    e = j;
                }
            }
            ADD(k_number, pos, e);
        } else if (c == '.' && e < n && READ(e) == '.') {
            e++;
            ADD(k_dotdot, pos, e);
        } else if (c < 128 && strchr("(){},:=+-*/^~", (int)c) != NULL && c != 0) {
            ADD(k_punct, pos, e);
        } else { /* no token starts with this character (E102) */
            ADD(k_bad, pos, e);
        }
        pos = e;
    }
#undef READ
#undef ADD
fail:
    Py_DECREF(out);
    return NULL;
}

static PyObject *scan_line(PyObject *self, PyObject *args) {
    PyObject *line;
    int in_comment;
    if (!PyArg_ParseTuple(args, "Up", &line, &in_comment)) return NULL;
    if (linetok_type == NULL) {
        PyErr_SetString(PyExc_RuntimeError, "_cparse.configure_lexer was not called");
        return NULL;
    }
    return scan_text(line, in_comment);
}

/* The scan of one line the cache did not have: a classic line `classic(line, seen)` reads whole (when it
   is given, the line is not in a comment and starts with NEW after white space, as str.lstrip has it),
   else the tokens. *fast is set when the classic reader took it. */
static PyObject *fresh_scan(PyObject *line, int in_comment, PyObject *classic, PyObject *seen, int *fast) {
    *fast = 0;
    if (classic != Py_None && !in_comment) {
        int kind = PyUnicode_KIND(line);
        const void *data = PyUnicode_DATA(line);
        Py_ssize_t n = PyUnicode_GET_LENGTH(line), i = 0;
        while (i < n && Py_UNICODE_ISSPACE(PyUnicode_READ(kind, data, i))) i++;
        if (i + 3 <= n && PyUnicode_READ(kind, data, i) == 'N' && PyUnicode_READ(kind, data, i + 1) == 'E' &&
            PyUnicode_READ(kind, data, i + 2) == 'W') {
            PyObject *fl = PyObject_CallFunctionObjArgs(classic, line, seen, NULL);
            if (fl == NULL) return NULL;
            if (fl != Py_None) {
                *fast = 1;
                return make_scan(PyList_New(0), 0, -1, fl);
            }
            Py_DECREF(fl);
        }
    }
    return scan_text(line, in_comment);
}

/* next_fast(scans, start, stop) -> the first index in [start, stop) whose LineScan is a fast classic line
   (its `fast` set), else stop */
static PyObject *next_fast(PyObject *self, PyObject *args) {
    PyObject *scans;
    Py_ssize_t start, stop;
    if (!PyArg_ParseTuple(args, "O!nn", &PyList_Type, &scans, &start, &stop)) return NULL;
    if (start < 0) start = 0;
    if (stop > PyList_GET_SIZE(scans)) stop = PyList_GET_SIZE(scans);
    for (Py_ssize_t i = start; i < stop; i++) {
        PyObject *sc = PyList_GET_ITEM(scans, i);
        if (!PyTuple_Check(sc) || PyTuple_GET_SIZE(sc) != 4) {
            PyErr_SetString(PyExc_TypeError, "next_fast: a scan must be a LineScan");
            return NULL;
        }
        if (PyTuple_GET_ITEM(sc, 3) != Py_None) return PyLong_FromSsize_t(i);
    }
    return PyLong_FromSsize_t(stop);
}

/* scan_lines(lines, start, stop, in_comment, into, old, classic, seen) -> (scans, scanned, fast): the scans
   of lines[start:stop] through the caches `into` and `old` (dicts (line, in_comment) -> LineScan; a
   miss is scanned and stored in `into`), each line read in the comment state the one before left
   (lexer.LineCache); `classic` is fastpath.classic_line or None. scanned: the misses; fast: those
   the classic reader took. */
static PyObject *scan_lines(PyObject *self, PyObject *args) {
    PyObject *lines, *into, *old, *classic, *seen;
    Py_ssize_t start, stop;
    int in_comment;
    if (!PyArg_ParseTuple(args, "O!nnpO!O!OO", &PyList_Type, &lines, &start, &stop, &in_comment, &PyDict_Type,
                          &into, &PyDict_Type, &old, &classic, &seen))
        return NULL;
    if (linescan_type == NULL) {
        PyErr_SetString(PyExc_RuntimeError, "_cparse.configure_lexer was not called");
        return NULL;
    }
    if (start < 0 || stop > PyList_GET_SIZE(lines) || start > stop) {
        PyErr_SetString(PyExc_IndexError, "scan_lines: the range is outside the lines");
        return NULL;
    }
    PyObject *out = PyList_New(stop - start);
    if (out == NULL) return NULL;
    Py_ssize_t scanned = 0, fast_count = 0;
    for (Py_ssize_t li = start; li < stop; li++) {
        PyObject *line = PyList_GET_ITEM(lines, li);
        if (!PyUnicode_Check(line)) {
            PyErr_SetString(PyExc_TypeError, "scan_lines: a line must be a str");
            goto fail;
        }
        PyObject *key = PyTuple_Pack(2, line, in_comment ? Py_True : Py_False);
        if (key == NULL) goto fail;
        PyObject *sc = Py_XNewRef(PyDict_GetItemWithError(into, key));
        if (sc == NULL && !PyErr_Occurred()) {
            sc = Py_XNewRef(PyDict_GetItemWithError(old, key));
            if (sc != NULL && PyDict_SetItem(into, key, sc) < 0) Py_CLEAR(sc);
        }
        if (sc == NULL && !PyErr_Occurred()) {
            int fast;
            sc = fresh_scan(line, in_comment, classic, seen, &fast);
            if (sc != NULL && PyDict_SetItem(into, key, sc) < 0) Py_CLEAR(sc);
            scanned++;
            fast_count += fast;
        }
        Py_DECREF(key);
        if (sc == NULL) goto fail;
        PyList_SET_ITEM(out, li - start, sc);
        if ((in_comment = PyObject_IsTrue(PyTuple_GET_ITEM(sc, 1))) < 0) goto fail;
    }
    return Py_BuildValue("(Nnn)", out, scanned, fast_count);
fail:
    Py_DECREF(out);
    return NULL;
}

/* configure_lexer(LineTok, LineScan, kinds): the lexer's result types and its 9 raw token kinds */
static PyObject *configure_lexer(PyObject *self, PyObject *args) {
    PyObject *tok, *scan, *kinds;
    if (!PyArg_ParseTuple(args, "O!O!O!", &PyType_Type, &tok, &PyType_Type, &scan, &PyTuple_Type, &kinds))
        return NULL;
    if (!PyType_IsSubtype((PyTypeObject *)tok, &PyTuple_Type) ||
        !PyType_IsSubtype((PyTypeObject *)scan, &PyTuple_Type)) {
        PyErr_SetString(PyExc_TypeError, "LineTok and LineScan must be tuple types");
        return NULL;
    }
    if (PyTuple_GET_SIZE(kinds) != 9) {
        PyErr_SetString(PyExc_TypeError, "expected the lexer's 9 token kinds");
        return NULL;
    }
    PyObject **k[9] = {&k_word, &k_dotted, &k_number, &k_string, &k_ustring,
                       &k_dotdot, &k_punct, &k_comment, &k_bad};
    for (int i = 0; i < 9; i++) Py_XSETREF(*k[i], Py_NewRef(PyTuple_GET_ITEM(kinds, i)));
    Py_XSETREF(linetok_type, (PyTypeObject *)Py_NewRef(tok));
    Py_XSETREF(linescan_type, (PyTypeObject *)Py_NewRef(scan));
    Py_RETURN_NONE;
}

/* ------------------------------------------------------------------ native node builders

   The callbacks of the rules that make most nodes of a scene (a number, a name, a vector, an AT
   state and its items), written once, here: `Builder(kind, node)` is what parser._Build holds for
   such a rule. Lark's parser calls it with the children as a list (the recovery path); the C loop
   calls its function on the children where they lie on the stack, without a list or a call into
   Python. A syntax node is a NamedTuple, made as `tuple.__new__(node, fields)` would make it. */

/* On the plain pass's stack a token is its index into the statement's GToks, tagged (odd); it becomes a
   parser.Token only when Python needs it (a Python callback's children, the recovery). Lark passes
   Tokens. A builder reads either through `view`. */
#define TAGGED(i) ((PyObject *)(((uintptr_t)(i) << 1) | 1))
#define IS_TAGGED(p) (((uintptr_t)(p)) & 1)
#define UNTAG(p) ((Py_ssize_t)(((uintptr_t)(p)) >> 1))

typedef struct {
    PyObject *type, *text, *line, *col, *end_line, *end_col;
} TokView;

/* x as a token (1), or 0 when it is a node; toks: the tagged tokens' GToks (NULL: none are) */
static inline int view(GToks *toks, PyObject *x, TokView *v) {
    if (IS_TAGGED(x)) {
        GTok *g = &toks->t[UNTAG(x)];
        *v = (TokView){g->type, g->text, g->line, g->col, g->line, g->end};
        return 1;
    }
    if (Py_IS_TYPE(x, token_type)) {
        *v = (TokView){SLOT(x, off_type),     x, SLOT(x, off_line), SLOT(x, off_column), SLOT(x, off_end_line),
                       SLOT(x, off_end_column)};
        return 1;
    }
    return 0;
}

/* x as a value a node may hold (a new reference): a tagged token becomes its Token */
static PyObject *held(GToks *toks, PyObject *x) {
    return IS_TAGGED(x) ? gtok_object(&toks->t[UNTAG(x)]) : Py_NewRef(x);
}

struct Builder;
typedef PyObject *(*build_fn)(GToks *toks, struct Builder *b, PyObject *const *c, Py_ssize_t n);

typedef struct Builder {
    PyObject_HEAD
    build_fn fn;
    PyTypeObject *node;
    PyObject *name;
    PyObject *fixed; /* a tuple: the fields it fills with constants (`block`: its kind, then the defaults) */
    Py_ssize_t size; /* the children it takes: that many, or at least -size when negative */
} Builder;

/* a node of the type with the fields given (stolen; NULL among them: an error already set) */
static PyObject *make_node(PyTypeObject *node, Py_ssize_t n, PyObject **fields) {
    PyObject *v = NULL;
    for (Py_ssize_t i = 0; i < n; i++)
        if (fields[i] == NULL) goto fail;
    v = node->tp_alloc(node, n);
    if (v == NULL) goto fail;
    for (Py_ssize_t i = 0; i < n; i++) PyTuple_SET_ITEM(v, i, fields[i]);
    return v;
fail:
    for (Py_ssize_t i = 0; i < n; i++) Py_XDECREF(fields[i]);
    return NULL;
}

/* a token's span: (line, column, end_line, end_column) */
static PyObject *view_span(TokView *v) { return PyTuple_Pack(4, v->line, v->col, v->end_line, v->end_col); }

/* (c[from], c[from + step], ...) below c[to], each a value a node may hold */
static PyObject *held_tuple(GToks *toks, PyObject *const *c, Py_ssize_t from, Py_ssize_t to, Py_ssize_t step) {
    PyObject *v = PyTuple_New(to > from ? (to - from + step - 1) / step : 0);
    if (v == NULL) return NULL;
    for (Py_ssize_t i = from, j = 0; i < to; i += step, j++) {
        PyObject *x = held(toks, c[i]);
        if (x == NULL) {
            Py_DECREF(v);
            return NULL;
        }
        PyTuple_SET_ITEM(v, j, x);
    }
    return v;
}

/* parser._j: from where `a` starts to where `b` ends */
static PyObject *joined(GToks *toks, PyObject *a, PyObject *b) {
    PyObject *sa = NULL, *sb = NULL, *v = NULL;
    PyObject *l0, *c0, *l1, *c1;
    TokView t;
    if (view(toks, a, &t)) {
        l0 = t.line, c0 = t.col;
    } else {
        if ((sa = PyObject_GetAttr(a, s_span)) == NULL) return NULL;
        if (!PyTuple_Check(sa) || PyTuple_GET_SIZE(sa) != 4) goto bad;
        l0 = PyTuple_GET_ITEM(sa, 0), c0 = PyTuple_GET_ITEM(sa, 1);
    }
    if (view(toks, b, &t)) {
        l1 = t.end_line, c1 = t.end_col;
    } else {
        if ((sb = PyObject_GetAttr(b, s_span)) == NULL) goto done;
        if (!PyTuple_Check(sb) || PyTuple_GET_SIZE(sb) != 4) goto bad;
        l1 = PyTuple_GET_ITEM(sb, 2), c1 = PyTuple_GET_ITEM(sb, 3);
    }
    v = PyTuple_Pack(4, l0, c0, l1, c1);
    goto done;
bad:
    PyErr_SetString(PyExc_TypeError, "a syntax node's span must be a tuple of four");
done:
    Py_XDECREF(sa);
    Py_XDECREF(sb);
    return v;
}

static int need_token(GToks *toks, PyObject *x, TokView *v) {
    if (view(toks, x, v)) return 0;
    PyErr_SetString(PyExc_TypeError, "a token was expected");
    return -1;
}

static int is_type(GToks *toks, PyObject *x, PyObject *type) {
    TokView v;
    return view(toks, x, &v) && PyUnicode_Compare(v.type, type) == 0;
}

/* float(text) for a number token. A plain decimal of at most 15 digits (`12`, `-1.25`: every number of
   most scenes) is m / 10^k with m and 10^k exact doubles, so the one division rounds correctly and
   gives what float() gives (Clinger's fast path); anything else is left to float() itself. */
static PyObject *number_value(PyObject *text) {
    static const double pow10[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,  1e10, 1e11,
                                   1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
    if (PyUnicode_KIND(text) == PyUnicode_1BYTE_KIND) {
        const unsigned char *p = PyUnicode_1BYTE_DATA(text);
        Py_ssize_t len = PyUnicode_GET_LENGTH(text), i = 0;
        int neg = 0, digits = 0, frac = -1;
        int64_t m = 0;
        if (i < len && (p[i] == '-' || p[i] == '+')) neg = p[i++] == '-';
        for (; i < len; i++) {
            if (p[i] >= '0' && p[i] <= '9') {
                if (++digits <= 15) m = m * 10 + (p[i] - '0'); /* more: float() below; m must not overflow */
                if (frac >= 0) frac++;
            } else if (p[i] == '.' && frac < 0) {
                frac = 0;
            } else {
                break;
            }
        }
        if (i == len && digits > 0 && digits <= 15 && frac != 0) {
            double v = (double)m / pow10[frac < 0 ? 0 : frac];
            return PyFloat_FromDouble(neg ? -v : v);
        }
    }
    return PyFloat_FromString(text);
}

/* the node of one token: node(value(text), span) */
static PyObject *token_node(GToks *toks, Builder *b, PyObject *tok, PyObject *(*value)(PyObject *)) {
    TokView v;
    if (need_token(toks, tok, &v) < 0) return NULL;
    PyObject *f[2] = {value(v.text), view_span(&v)};
    return make_node(b->node, 2, f);
}

/* num: NUMBER -> Num(float, span); var: NAME -> Var(str, span) */
static PyObject *build_num(GToks *toks, Builder *b, PyObject *const *c, Py_ssize_t n) {
    return token_node(toks, b, c[0], number_value);
}

static PyObject *build_var(GToks *toks, Builder *b, PyObject *const *c, Py_ssize_t n) {
    return token_node(toks, b, c[0], PyUnicode_FromObject);
}

/* vector: ( a , b , c ) -> Vector((a, b, c), span) */
static PyObject *build_vector(GToks *toks, Builder *b, PyObject *const *c, Py_ssize_t n) {
    PyObject *x = held(toks, c[1]), *y = held(toks, c[3]), *z = held(toks, c[5]), *items = NULL;
    if (x != NULL && y != NULL && z != NULL) items = PyTuple_Pack(3, x, y, z);
    Py_XDECREF(x);
    Py_XDECREF(y);
    Py_XDECREF(z);
    PyObject *f[2] = {items, joined(toks, c[0], c[6])};
    return make_node(b->node, 2, f);
}

/* an item of one keyword and its value (`p EXPR`): Item(value, span) */
static PyObject *build_item(GToks *toks, Builder *b, PyObject *const *c, Py_ssize_t n) {
    PyObject *f[2] = {held(toks, c[1]), joined(toks, c[0], c[1])};
    return make_node(b->node, 2, f);
}

/* at/surf/param states: AT ta [.. tb] : items... -> State(ta, tb or None, (items...), span) */
static PyObject *build_state(GToks *toks, Builder *b, PyObject *const *c, Py_ssize_t n) {
    Py_ssize_t k = 2;
    PyObject *tb = Py_None;
    if (is_type(toks, c[2], t_dotdot)) {
        if (n < 5) {
            PyErr_SetString(PyExc_TypeError, "a state's `..` needs its end time");
            return NULL;
        }
        tb = c[3];
        k = 4;
    }
    PyObject *f[4] = {held(toks, c[1]), held(toks, tb), held_tuple(toks, c, k + 1, n, 1),
                      joined(toks, c[0], c[n - 1])};
    return make_node(b->node, 4, f);
}

/* [d] NAME ( [args] ) -> DisItem(name, name's span, args, span, False) */
static PyObject *build_dis_call(GToks *toks, Builder *b, PyObject *const *c, Py_ssize_t n) {
    TokView first, name;
    if (need_token(toks, c[0], &first) < 0) return NULL;
    Py_ssize_t k = PyUnicode_Compare(first.type, t_d) == 0 ? 1 : 0;
    if (n < k + 3) {
        PyErr_SetString(PyExc_TypeError, "a displacement call is too short");
        return NULL;
    }
    if (need_token(toks, c[k], &name) < 0) return NULL;
    PyObject *args = n > k + 3 ? PySequence_Tuple(c[k + 2]) : PyTuple_New(0);
    PyObject *f[5] = {PyUnicode_FromObject(name.text), view_span(&name),
                      args, joined(toks, c[0], c[n - 1]), Py_NewRef(Py_False)};
    return make_node(b->node, 5, f);
}

/* args: expr (, expr)* -> the values, a plain tuple (the node type is `tuple`) */
static PyObject *build_args(GToks *toks, Builder *b, PyObject *const *c, Py_ssize_t n) {
    return held_tuple(toks, c, 0, n, 2);
}

/* start, object_kind: the one child itself */
static PyObject *build_first(GToks *toks, Builder *b, PyObject *const *c, Py_ssize_t n) {
    return held(toks, c[0]);
}

/* KEY EXPR (an object parameter of one value) -> Param(key, its span, (value,), span) */
static PyObject *build_param(GToks *toks, Builder *b, PyObject *const *c, Py_ssize_t n) {
    TokView key;
    if (need_token(toks, c[0], &key) < 0) return NULL;
    PyObject *value = held(toks, c[1]);
    PyObject *f[4] = {PyUnicode_FromObject(key.text), view_span(&key),
                      value ? PyTuple_Pack(1, value) : NULL, joined(toks, c[0], c[1])};
    Py_XDECREF(value);
    return make_node(b->node, 4, f);
}

/* body: { blocks... } -> node((blocks...), span) */
static PyObject *build_inner(GToks *toks, Builder *b, PyObject *const *c, Py_ssize_t n) {
    PyObject *f[2] = {held_tuple(toks, c, 1, n - 1, 1), joined(toks, c[0], c[n - 1])};
    return make_node(b->node, 2, f);
}

/* WORD { states... } -> Block(kind, (states...), span, defaults...): fixed = (kind, defaults...) */
static PyObject *build_block(GToks *toks, Builder *b, PyObject *const *c, Py_ssize_t n) {
    Py_ssize_t m = PyTuple_GET_SIZE(b->fixed); /* 1 to 6: checked by builder_new */
    PyObject *f[8] = {Py_NewRef(PyTuple_GET_ITEM(b->fixed, 0)), held_tuple(toks, c, 2, n - 1, 1),
                      joined(toks, c[0], c[n - 1])};
    for (Py_ssize_t i = 1; i < m; i++) f[i + 2] = Py_NewRef(PyTuple_GET_ITEM(b->fixed, i));
    return make_node(b->node, m + 2, f);
}

static const struct {
    const char *kind;
    build_fn fn;
    Py_ssize_t size;
} builders[] = {
    {"num", build_num, 1},     {"var", build_var, 1},   {"vector", build_vector, 7},
    {"item", build_item, 2},   {"state", build_state, -3}, {"dis_call", build_dis_call, -3},
    {"args", build_args, -1},  {"first", build_first, 1}, {"param", build_param, 2},
    {"inner", build_inner, -2}, {"block", build_block, -3},
};

static int builder_fits(Builder *b, Py_ssize_t n) {
    if (b->size >= 0 ? n == b->size : n >= -b->size) return 1;
    PyErr_Format(PyExc_TypeError, "%U takes %s%zd children, got %zd", b->name, b->size >= 0 ? "" : "at least ",
                 b->size >= 0 ? b->size : -b->size, n);
    return 0;
}

static PyObject *builder_new(PyTypeObject *type, PyObject *args, PyObject *kw) {
    const char *kind;
    PyObject *node, *name, *fixed = NULL;
    if (!PyArg_ParseTuple(args, "sO!U|O!", &kind, &PyType_Type, &node, &name, &PyTuple_Type, &fixed)) return NULL;
    if (!PyType_IsSubtype((PyTypeObject *)node, &PyTuple_Type)) {
        PyErr_SetString(PyExc_TypeError, "a builder's node type must be a tuple type");
        return NULL;
    }
    for (size_t i = 0; i < sizeof builders / sizeof builders[0]; i++) {
        if (strcmp(builders[i].kind, kind) != 0) continue;
        Py_ssize_t nfixed = fixed != NULL ? PyTuple_GET_SIZE(fixed) : 0;
        if ((builders[i].fn == build_block) != (nfixed > 0) || nfixed > 6) { /* a Block's fields: 8 at most */
            PyErr_Format(PyExc_ValueError, "a %s builder %s fixed fields", kind,
                         builders[i].fn == build_block ? "needs 1 to 6" : "takes no");
            return NULL;
        }
        Builder *b = (Builder *)type->tp_alloc(type, 0);
        if (b == NULL) return NULL;
        b->fn = builders[i].fn;
        b->size = builders[i].size;
        b->node = (PyTypeObject *)Py_NewRef(node);
        b->name = Py_NewRef(name);
        b->fixed = fixed ? Py_NewRef(fixed) : PyTuple_New(0);
        if (b->fixed == NULL) {
            Py_DECREF(b);
            return NULL;
        }
        return (PyObject *)b;
    }
    PyErr_Format(PyExc_ValueError, "no node builder of kind %s", kind);
    return NULL;
}

static void builder_dealloc(Builder *b) {
    Py_XDECREF(b->node);
    Py_XDECREF(b->name);
    Py_XDECREF(b->fixed);
    Py_TYPE(b)->tp_free((PyObject *)b);
}

/* the Builder on a list of children (Tokens and nodes, none tagged) */
static PyObject *build_from_list(Builder *b, PyObject *c) {
    Py_ssize_t n = PyList_GET_SIZE(c);
    return builder_fits(b, n) ? b->fn(NULL, b, ((PyListObject *)c)->ob_item, n) : NULL;
}

/* builder(children): Lark's parser calls it with the children as a list */
static PyObject *builder_call(Builder *b, PyObject *args, PyObject *kw) {
    PyObject *c;
    if (!PyArg_ParseTuple(args, "O!", &PyList_Type, &c)) return NULL;
    return build_from_list(b, c);
}

static PyMemberDef builder_members[] = {
    {"__name__", T_OBJECT_EX, offsetof(Builder, name), READONLY, "the rule it builds"},
    {"node", T_OBJECT_EX, offsetof(Builder, node), READONLY, "the syntax node type it makes"},
    {NULL, 0, 0, 0, NULL},
};

static PyTypeObject BuilderType = {
    PyVarObject_HEAD_INIT(NULL, 0).tp_name = "fdd_lang.native._cparse.Builder",
    .tp_basicsize = sizeof(Builder),
    .tp_dealloc = (destructor)builder_dealloc,
    .tp_call = (ternaryfunc)builder_call,
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_doc = "Builder(kind, node, name[, fixed]): a rule's callback written in C (num, var, vector, item, "
              "state, dis_call, args, first, param, inner, block: fixed = its kind and the node's defaults)",
    .tp_new = builder_new,
    .tp_members = builder_members,
};

/* ------------------------------------------------------------------ slotted objects made fast

   `Maker(cls, names)`: a constructor taking one positional value per name and storing each into that
   slot of a new `cls` (span.fast_new: the IR's frozen slotted dataclasses and spans, whose __init__
   only stores its fields). Lowering makes some 25 of these an object; a type call through the
   Python __init__ costs ~10 times as much. */

typedef struct {
    PyObject_HEAD
    vectorcallfunc vectorcall;
    PyTypeObject *cls;
    PyObject *names;
    Py_ssize_t n;
    Py_ssize_t offs[16];
} Maker;

static PyObject *maker_call(Maker *m, PyObject *const *args, size_t nargsf, PyObject *kwnames) {
    Py_ssize_t n = PyVectorcall_NARGS(nargsf);
    if ((kwnames != NULL && PyTuple_GET_SIZE(kwnames)) || n != m->n) {
        PyErr_Format(PyExc_TypeError, "%s() takes %zd positional values (%R), got %zd%s", m->cls->tp_name, m->n,
                     m->names, n, kwnames != NULL && PyTuple_GET_SIZE(kwnames) ? " and keywords" : "");
        return NULL;
    }
    PyObject *o = m->cls->tp_alloc(m->cls, 0);
    if (o == NULL) return NULL;
    for (Py_ssize_t i = 0; i < n; i++) SLOT(o, m->offs[i]) = Py_NewRef(args[i]);
    return o;
}

static PyObject *maker_new(PyTypeObject *type, PyObject *args, PyObject *kw) {
    PyObject *cls, *names;
    if (!PyArg_ParseTuple(args, "O!O!", &PyType_Type, &cls, &PyTuple_Type, &names)) return NULL;
    Py_ssize_t n = PyTuple_GET_SIZE(names);
    if (n > 16) {
        PyErr_SetString(PyExc_ValueError, "a Maker stores at most 16 slots");
        return NULL;
    }
    if (((PyTypeObject *)cls)->tp_dictoffset != 0) {
        PyErr_Format(PyExc_TypeError, "%R has a __dict__: a Maker is for slotted classes", cls);
        return NULL;
    }
    Maker *m = (Maker *)type->tp_alloc(type, 0);
    if (m == NULL) return NULL;
    m->vectorcall = (vectorcallfunc)maker_call;
    m->cls = (PyTypeObject *)Py_NewRef(cls);
    m->names = Py_NewRef(names);
    m->n = n;
    for (Py_ssize_t i = 0; i < n; i++) {
        PyObject *d = PyObject_GetAttr(cls, PyTuple_GET_ITEM(names, i));
        if (d == NULL) goto fail;
        int ok = Py_IS_TYPE(d, &PyMemberDescr_Type) &&
                 ((PyMemberDescrObject *)d)->d_member->type == T_OBJECT_EX;
        if (ok) m->offs[i] = ((PyMemberDescrObject *)d)->d_member->offset;
        Py_DECREF(d);
        if (!ok) {
            PyErr_Format(PyExc_TypeError, "%R.%U is not an object slot", cls, PyTuple_GET_ITEM(names, i));
            goto fail;
        }
    }
    return (PyObject *)m;
fail:
    Py_DECREF(m);
    return NULL;
}

static void maker_dealloc(Maker *m) {
    Py_XDECREF(m->cls);
    Py_XDECREF(m->names);
    Py_TYPE(m)->tp_free((PyObject *)m);
}

static PyMemberDef maker_members[] = {
    {"cls", T_OBJECT_EX, offsetof(Maker, cls), READONLY, "the class it makes"},
    {"names", T_OBJECT_EX, offsetof(Maker, names), READONLY, "the slots it stores, in order"},
    {NULL, 0, 0, 0, NULL},
};

static PyTypeObject MakerType = {
    PyVarObject_HEAD_INIT(NULL, 0).tp_name = "fdd_lang.native._cparse.Maker",
    .tp_basicsize = sizeof(Maker),
    .tp_dealloc = (destructor)maker_dealloc,
    .tp_call = PyVectorcall_Call,
    .tp_vectorcall_offset = offsetof(Maker, vectorcall),
    .tp_flags = Py_TPFLAGS_DEFAULT | Py_TPFLAGS_HAVE_VECTORCALL,
    .tp_doc = "Maker(cls, names): make(*values) -> a new cls with each named slot set to its value",
    .tp_new = maker_new,
    .tp_members = maker_members,
};

/* ------------------------------------------------------------------ the LALR table and its pass */

enum { M_PASS, M_LIST, M_BUILD, M_GROW, M_SELECT, M_FILTER, M_NATIVE };

typedef struct {
    int size, lhs, mode, expand1;
    PyObject *build;          /* the rule's callback, or NULL (the children as a list); a Builder in
                                 M_NATIVE (and possibly in M_SELECT, M_FILTER) */
    Py_ssize_t nexp, ninc;
    int *expanded;            /* M_SELECT: children to splice, right to left */
    int *inc_index;           /* M_FILTER: (index, splice?) per kept child */
    char *inc_splice;
} Rule;

typedef struct {
    PyObject_HEAD
    int nstates, nsyms, nrules, start, end, end_sym;
    int *act;                 /* nstates * nsyms: 0 none, s + 1 shift or goto s, -1 - r reduce by rule r */
    Rule *rules;
    PyObject *symbols;        /* terminal name -> symbol index */
} Table;

static void table_dealloc(Table *t) {
    if (t->rules) {
        for (int i = 0; i < t->nrules; i++) {
            Py_XDECREF(t->rules[i].build);
            PyMem_Free(t->rules[i].expanded);
            PyMem_Free(t->rules[i].inc_index);
            PyMem_Free(t->rules[i].inc_splice);
        }
        PyMem_Free(t->rules);
    }
    PyMem_Free(t->act);
    Py_XDECREF(t->symbols);
    Py_TYPE(t)->tp_free((PyObject *)t);
}

static int int_list(PyObject *seq, Py_ssize_t *n, int **out) {
    PyObject *f = PySequence_Fast(seq, "expected a sequence of ints");
    if (f == NULL) return -1;
    *n = PySequence_Fast_GET_SIZE(f);
    *out = PyMem_Calloc(*n ? *n : 1, sizeof(int));
    if (*out == NULL) {
        Py_DECREF(f);
        PyErr_NoMemory();
        return -1;
    }
    for (Py_ssize_t i = 0; i < *n; i++) {
        long v = PyLong_AsLong(PySequence_Fast_GET_ITEM(f, i));
        if (v == -1 && PyErr_Occurred()) {
            Py_DECREF(f);
            return -1;
        }
        (*out)[i] = (int)v;
    }
    Py_DECREF(f);
    return 0;
}

/* Table(nstates, nsyms, actions: bytes of native int, rules, symbols, start, end, end_symbol); a rule
   is (size, lhs symbol, mode, callback or None, expand1, spliced children, [(index, splice), ...]) */
static PyObject *table_new(PyTypeObject *type, PyObject *args, PyObject *kw) {
    int nstates, nsyms, start, end, end_sym;
    Py_buffer actions;
    PyObject *rules, *symbols;
    if (!PyArg_ParseTuple(args, "iiy*O!O!iii", &nstates, &nsyms, &actions, &PyList_Type, &rules, &PyDict_Type,
                          &symbols, &start, &end, &end_sym))
        return NULL;
    Table *t = (Table *)type->tp_alloc(type, 0);
    if (t == NULL) {
        PyBuffer_Release(&actions);
        return NULL;
    }
    if (nstates <= 0 || nsyms <= 0 || actions.len != (Py_ssize_t)nstates * nsyms * (Py_ssize_t)sizeof(int) ||
        start < 0 || start >= nstates || end < 0 || end >= nstates || end_sym < 0 || end_sym >= nsyms) {
        PyBuffer_Release(&actions);
        PyErr_SetString(PyExc_ValueError, "inconsistent table dimensions");
        goto fail;
    }
    t->nstates = nstates;
    t->nsyms = nsyms;
    t->start = start;
    t->end = end;
    t->end_sym = end_sym;
    t->act = PyMem_Malloc(actions.len);
    if (t->act == NULL) {
        PyBuffer_Release(&actions);
        PyErr_NoMemory();
        goto fail;
    }
    memcpy(t->act, actions.buf, actions.len);
    PyBuffer_Release(&actions);
    t->symbols = Py_NewRef(symbols);
    t->nrules = (int)PyList_GET_SIZE(rules);
    t->rules = PyMem_Calloc(t->nrules ? t->nrules : 1, sizeof(Rule));
    if (t->rules == NULL) {
        PyErr_NoMemory();
        goto fail;
    }
    for (int i = 0; i < t->nrules; i++) {
        Rule *r = &t->rules[i];
        PyObject *build, *exp, *inc;
        if (!PyArg_ParseTuple(PyList_GET_ITEM(rules, i), "iiiOpOO", &r->size, &r->lhs, &r->mode, &build,
                              &r->expand1, &exp, &inc))
            goto fail;
        if (r->size < 0 || r->lhs < 0 || r->lhs >= nsyms || r->mode < M_PASS || r->mode > M_NATIVE ||
            (r->mode == M_PASS && r->size != 1) || (r->mode == M_GROW && r->size != 2)) {
            PyErr_Format(PyExc_ValueError, "rule %d is inconsistent", i);
            goto fail;
        }
        r->build = build == Py_None ? NULL : Py_NewRef(build);
        if (r->mode == M_NATIVE &&
            (r->build == NULL || !Py_IS_TYPE(build, &BuilderType) || r->expand1 ||
             !builder_fits((Builder *)build, r->size)))
            goto fail_native;
        if (int_list(exp, &r->nexp, &r->expanded) < 0) goto fail;
        PyObject *f = PySequence_Fast(inc, "to_include must be a sequence");
        if (f == NULL) goto fail;
        r->ninc = PySequence_Fast_GET_SIZE(f);
        r->inc_index = PyMem_Calloc(r->ninc ? r->ninc : 1, sizeof(int));
        r->inc_splice = PyMem_Calloc(r->ninc ? r->ninc : 1, 1);
        if (r->inc_index == NULL || r->inc_splice == NULL) {
            Py_DECREF(f);
            PyErr_NoMemory();
            goto fail;
        }
        for (Py_ssize_t k = 0; k < r->ninc; k++) {
            int idx, sp;
            if (!PyArg_ParseTuple(PySequence_Fast_GET_ITEM(f, k), "ip", &idx, &sp)) {
                Py_DECREF(f);
                goto fail;
            }
            if (idx < 0 || idx >= r->size) {
                Py_DECREF(f);
                PyErr_Format(PyExc_ValueError, "rule %d keeps a child it does not have", i);
                goto fail;
            }
            r->inc_index[k] = idx;
            r->inc_splice[k] = (char)sp;
        }
        Py_DECREF(f);
        for (Py_ssize_t k = 0; k < r->nexp; k++)
            if (r->expanded[k] < 0 || r->expanded[k] >= r->size) {
                PyErr_Format(PyExc_ValueError, "rule %d splices a child it does not have", i);
                goto fail;
            }
    }
    for (Py_ssize_t k = 0; k < (Py_ssize_t)nstates * nsyms; k++) {
        int a = t->act[k];
        if (a > nstates || a < -t->nrules) {
            PyErr_SetString(PyExc_ValueError, "an action leads outside the table");
            goto fail;
        }
    }
    return (PyObject *)t;
fail_native:
    if (!PyErr_Occurred()) PyErr_SetString(PyExc_ValueError, "a native rule needs a Builder and no expansion");
fail:
    Py_DECREF(t);
    return NULL;
}

/* The value of a reduction whose children are the fresh list `c` (stolen): Lark's tree builder. */
static PyObject *tail(Rule *r, PyObject *c) {
    if (r->build == NULL) return c;
    if (r->expand1 && PyList_GET_SIZE(c) == 1) {
        PyObject *v = Py_NewRef(PyList_GET_ITEM(c, 0));
        Py_DECREF(c);
        return v;
    }
    PyObject *v;
    if (Py_IS_TYPE(r->build, &BuilderType)) {
        v = build_from_list((Builder *)r->build, c);
    } else {
        v = PyObject_CallOneArg(r->build, c);
    }
    Py_DECREF(c);
    return v;
}

static PyObject *reduce(Rule *r, PyObject *c) {
    switch (r->mode) {
    case M_LIST:
        return c;
    case M_BUILD:
        return tail(r, c);
    case M_GROW: { /* `x*` growing on the left: the list so far, one more item */
        PyObject *items = PyList_GET_ITEM(c, 0);
        if (PyList_Append(items, PyList_GET_ITEM(c, 1)) < 0) {
            Py_DECREF(c);
            return NULL;
        }
        Py_INCREF(items);
        Py_DECREF(c);
        return items;
    }
    case M_SELECT: /* every child kept, the inlined ones spliced in place */
        for (Py_ssize_t k = 0; k < r->nexp; k++) {
            int at = r->expanded[k];
            PyObject *part = Py_NewRef(PyList_GET_ITEM(c, at));
            int e = PySequence_SetSlice(c, at, at + 1, part);
            Py_DECREF(part);
            if (e < 0) {
                Py_DECREF(c);
                return NULL;
            }
        }
        return tail(r, c);
    case M_FILTER: {
        PyObject *out = PyList_New(0);
        if (out == NULL) {
            Py_DECREF(c);
            return NULL;
        }
        for (Py_ssize_t k = 0; k < r->ninc; k++) {
            PyObject *x = PyList_GET_ITEM(c, r->inc_index[k]);
            int e;
            if (r->inc_splice[k]) {
                Py_ssize_t m = PyList_GET_SIZE(out);
                e = PySequence_SetSlice(out, m, m, x);
            } else {
                e = PyList_Append(out, x);
            }
            if (e < 0) {
                Py_DECREF(out);
                Py_DECREF(c);
                return NULL;
            }
        }
        Py_DECREF(c);
        return tail(r, out);
    }
    }
    Py_DECREF(c);
    PyErr_SetString(PyExc_SystemError, "unknown reduction mode");
    return NULL;
}

typedef struct {
    int *ss;
    PyObject **vs;
    Py_ssize_t n, cap; /* ss holds n + 1 states (the start below), vs n values */
} Stack;

static inline void drop(PyObject *x) { /* a stack value let go: a tagged token holds no reference */
    if (!IS_TAGGED(x)) Py_DECREF(x);
}

static int push(Stack *s, int state, PyObject *value) { /* steals value */
    if (s->n + 1 >= s->cap) {
        Py_ssize_t cap = s->cap * 2;
        int *ss = PyMem_Realloc(s->ss, (cap + 1) * sizeof(int));
        if (ss == NULL) goto nomem;
        s->ss = ss;
        PyObject **vs = PyMem_Realloc(s->vs, cap * sizeof(PyObject *));
        if (vs == NULL) goto nomem;
        s->vs = vs;
        s->cap = cap;
    }
    s->vs[s->n] = value;
    s->ss[++s->n] = state;
    return 0;
nomem:
    drop(value);
    PyErr_NoMemory();
    return -1;
}

/* A Builder's reduction of children on the stack, the inlined lists among them (`expanded`) spliced into
   a C array instead of a Python list: the tokens stay tagged. The children are dropped. */
static PyObject *native_select(GToks *toks, Rule *r, PyObject **c) {
    Builder *b = (Builder *)r->build;
    Py_ssize_t m = 0;
    PyObject *small[32], **flat = small, *v = NULL;
    for (int k = 0; k < r->size; k++) {
        int spliced = 0;
        for (Py_ssize_t e = 0; e < r->nexp; e++) spliced |= r->expanded[e] == k;
        if (spliced && !PyList_Check(c[k])) {
            PyErr_SetString(PyExc_SystemError, "an inlined rule's value is not a list");
            goto done;
        }
        m += spliced ? PyList_GET_SIZE(c[k]) : 1;
    }
    if (m > 32 && (flat = PyMem_Malloc(m * sizeof *flat)) == NULL) {
        PyErr_NoMemory();
        goto done;
    }
    Py_ssize_t j = 0;
    for (int k = 0; k < r->size; k++) {
        int spliced = 0;
        for (Py_ssize_t e = 0; e < r->nexp; e++) spliced |= r->expanded[e] == k;
        if (spliced)
            for (Py_ssize_t i = 0; i < PyList_GET_SIZE(c[k]); i++) flat[j++] = PyList_GET_ITEM(c[k], i);
        else
            flat[j++] = c[k];
    }
    if (builder_fits(b, m)) v = b->fn(toks, b, flat, m);
done:
    if (flat != small) PyMem_Free(flat);
    for (int k = 0; k < r->size; k++) drop(c[k]);
    return v;
}

/* Reduce by rule r: pop its children, build its value, push the goto. 0, or -1 with an exception. */
static int do_reduce(Table *t, Stack *s, Rule *r, GToks *toks) {
    if (r->mode == M_PASS) { /* a `?rule` of one symbol: the child stays, only the state moves */
        if (s->n < 1) {
            PyErr_SetString(PyExc_SystemError, "LALR stack underflow");
            return -1;
        }
        int g = t->act[s->ss[s->n - 1] * t->nsyms + r->lhs];
        if (g <= 0) goto bad_goto;
        s->ss[s->n] = g - 1;
        return 0;
    }
    if (r->size > s->n) {
        PyErr_SetString(PyExc_SystemError, "LALR stack underflow");
        return -1;
    }
    PyObject *v;
    s->n -= r->size;
    PyObject **c = s->vs + s->n;
    if (r->mode == M_NATIVE) { /* the children where they lie: no list (the size was checked at load) */
        Builder *b = (Builder *)r->build;
        v = b->fn(toks, b, c, r->size);
        for (int k = 0; k < r->size; k++) drop(c[k]);
    } else if (r->mode == M_SELECT && r->build != NULL && Py_IS_TYPE(r->build, &BuilderType) && !r->expand1) {
        v = native_select(toks, r, c);
    } else { /* a list of the children, each token a Token: what Lark's callbacks take */
        PyObject *list = PyList_New(r->size);
        if (list == NULL) {
            for (int k = 0; k < r->size; k++) drop(c[k]);
            return -1;
        }
        int failed = 0;
        for (int k = 0; k < r->size; k++) { /* the children are moved into it (a slot left NULL on failure) */
            PyObject *x = c[k];
            if (IS_TAGGED(x) && (x = gtok_object(&toks->t[UNTAG(x)])) == NULL) failed = 1;
            PyList_SET_ITEM(list, k, x);
        }
        if (failed) {
            Py_DECREF(list);
            return -1;
        }
        v = reduce(r, list);
    }
    if (v == NULL) return -1;
    int g = t->act[s->ss[s->n] * t->nsyms + r->lhs];
    if (g <= 0) {
        Py_DECREF(v);
        goto bad_goto;
    }
    return push(s, g - 1, v);
bad_goto:
    PyErr_SetString(PyExc_SystemError, "LALR table has no goto after a reduction");
    return -1;
}

static int symbol_for(Table *t, PyObject *ttype) {
    PyObject *v = PyDict_GetItemWithError(t->symbols, ttype);
    if (v == NULL) return PyErr_Occurred() ? -2 : -1;
    return (int)PyLong_AsLong(v);
}

static int symbol_of(Table *t, PyObject *tok) {
    if (Py_IS_TYPE(tok, token_type)) return symbol_for(t, SLOT(tok, off_type));
    PyObject *ttype = PyObject_GetAttr(tok, s_type);
    if (ttype == NULL) return -2;
    int sym = symbol_for(t, ttype);
    Py_DECREF(ttype);
    return sym;
}

/* The LALR pass over a statement's tokens: the objects of `tokens` (a list), or else those of `toks`,
   which are pushed tagged. The start rule's value, or parser._MISS at the first token the table rejects. */
static PyObject *run(Table *t, PyObject *tokens, GToks *toks) {
    Py_ssize_t n = tokens != NULL ? PyList_GET_SIZE(tokens) : toks->n;
    Stack s = {NULL, NULL, 0, n + 16};
    PyObject *result = NULL;
    s.ss = PyMem_Malloc((s.cap + 1) * sizeof(int));
    s.vs = PyMem_Malloc(s.cap * sizeof(PyObject *));
    if (s.ss == NULL || s.vs == NULL) {
        PyErr_NoMemory();
        goto done;
    }
    s.ss[0] = t->start;
    int nsyms = t->nsyms;
    for (Py_ssize_t i = 0; i < n; i++) {
        PyObject *tok = tokens != NULL ? PyList_GET_ITEM(tokens, i) : TAGGED(i);
        int sym = tokens != NULL ? symbol_of(t, tok) : symbol_for(t, toks->t[i].type);
        if (sym == -2) goto done;
        if (sym < 0 || sym >= nsyms) goto missed;
        for (;;) {
            int a = t->act[s.ss[s.n] * nsyms + sym];
            if (a > 0) {
                if (push(&s, a - 1, tokens != NULL ? Py_NewRef(tok) : tok) < 0) goto done;
                break;
            }
            if (a == 0) goto missed;
            if (do_reduce(t, &s, &t->rules[-1 - a], toks) < 0) goto done;
        }
    }
    for (;;) { /* the end of the statement: reduce until the start symbol is reduced */
        int a = t->act[s.ss[s.n] * nsyms + t->end_sym];
        if (a >= 0) goto missed;
        Rule *r = &t->rules[-1 - a];
        if (do_reduce(t, &s, r, toks) < 0) goto done;
        if (r->mode != M_PASS && s.ss[s.n] == t->end) {
            PyObject *v = s.vs[s.n - 1];
            result = IS_TAGGED(v) ? gtok_object(&toks->t[UNTAG(v)]) : Py_NewRef(v);
            goto done;
        }
    }
missed:
    result = Py_NewRef(miss);
done:
    if (s.vs)
        for (Py_ssize_t k = 0; k < s.n; k++) drop(s.vs[k]);
    PyMem_Free(s.ss);
    PyMem_Free(s.vs);
    return result;
}

/* parse(tokens) -> the start rule's value, or parser._MISS at the first token the table rejects */
static PyObject *table_parse(Table *t, PyObject *tokens) {
    if (!PyList_Check(tokens)) {
        PyErr_SetString(PyExc_TypeError, "parse takes a list of tokens");
        return NULL;
    }
    if (check_configured() < 0) return NULL;
    return run(t, tokens, NULL);
}

/* parse_at(scans, line, index, end_line, end_index, classic_words, extended_words, puncts)
   -> (node, tokens, diags, tainted, classic): convert_range and parse in one, the tokens made objects
   only where Python needs them. node is parser._MISS where the table rejects the statement (or it has
   no tokens); then `tokens` holds them all (for the recovery), else it is None. */
static PyObject *table_parse_at(Table *t, PyObject *args) {
    PyObject *scans, *cwords, *ewords, *puncts, *lines = NULL, *r = NULL;
    Py_ssize_t line, index, end_line, end_index, k;
    Item *items = NULL;
    int classic;
    GToks g = {0};
    if (!PyArg_ParseTuple(args, "O!nnnnO!O!O!", &PyList_Type, &scans, &line, &index, &end_line, &end_index,
                          &PyDict_Type, &cwords, &PyDict_Type, &ewords, &PyDict_Type, &puncts))
        return NULL;
    if (check_configured() < 0) return NULL;
    PyObject *diags = PyList_New(0), *tainted = PySet_New(NULL), *node = NULL, *toks = NULL;
    if (diags == NULL || tainted == NULL) goto done;
    if (range_items(scans, line, index, end_line, end_index, &items, &k, &lines, &classic) < 0) goto done;
    if (convert_items(items, k, classic, classic ? cwords : ewords, puncts, &g, diags, tainted) < 0) goto done;
    node = g.n ? run(t, NULL, &g) : Py_NewRef(miss);
    if (node == NULL) goto done;
    toks = node == miss ? gtoks_list(&g) : Py_NewRef(Py_None);
    if (toks == NULL) goto done;
    r = PyTuple_Pack(5, node, toks, diags, tainted, classic ? Py_True : Py_False);
done:
    Py_XDECREF(node);
    Py_XDECREF(toks);
    Py_XDECREF(diags);
    Py_XDECREF(tainted);
    gtoks_clear(&g);
    PyMem_Free(items);
    Py_XDECREF(lines);
    return r;
}

static PyMethodDef table_methods[] = {
    {"parse", (PyCFunction)table_parse, METH_O,
     "parse(tokens): the statement's node, or parser._MISS where the table rejects a token"},
    {"parse_at", (PyCFunction)table_parse_at, METH_VARARGS,
     "parse_at(scans, line, index, end_line, end_index, classic_words, extended_words, puncts) -> "
     "(node, tokens, diags, tainted, classic)"},
    {NULL, NULL, 0, NULL},
};

static PyTypeObject TableType = {
    PyVarObject_HEAD_INIT(NULL, 0).tp_name = "fdd_lang.native._cparse.Table",
    .tp_basicsize = sizeof(Table),
    .tp_dealloc = (destructor)table_dealloc,
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_doc = "A Lark LALR table recoded into arrays, with each rule's reduction (see parser._load_table).",
    .tp_methods = table_methods,
    .tp_new = table_new,
};

/* ------------------------------------------------------------------ copies with one slot replaced
 * replaced(objects, values, field) -> [copy, ...]: each object of `objects` (all of the class
 * that owns the member descriptor `field`, a slotted class without __dict__) copied slot by slot,
 * its `field` slot set to the matching value. What lowering does to every classic object below an
 * inserted line (its auto name's number moves: lower._renumber), and the checks to the cache entry
 * of each; in Python each copy stored its slots through their descriptors, ~1 us an object. No
 * __init__ runs: for a dataclass whose fields are all plain init fields and that has no
 * __post_init__ (the IR's object, the checks' entry), the copy is the one `dataclasses.replace`
 * makes.
 */
static PyObject *replaced(PyObject *self, PyObject *args) {
    PyObject *objs, *values, *field;
    if (!PyArg_ParseTuple(args, "O!O!O:replaced", &PyList_Type, &objs, &PyList_Type, &values, &field)) return NULL;
    if (!PyObject_TypeCheck(field, &PyMemberDescr_Type)) {
        PyErr_SetString(PyExc_TypeError, "replaced: field must be a slot's member descriptor");
        return NULL;
    }
    PyMemberDef *fm = ((PyMemberDescrObject *)field)->d_member;
    PyTypeObject *tp = ((PyMemberDescrObject *)field)->d_common.d_type;
    if (tp->tp_dictoffset != 0 || tp->tp_members == NULL || tp->tp_base != &PyBaseObject_Type ||
        fm->type != T_OBJECT_EX) {
        PyErr_Format(PyExc_TypeError, "replaced: %s is not a slotted class of object fields", tp->tp_name);
        return NULL;
    }
    Py_ssize_t n = PyList_GET_SIZE(objs);
    if (PyList_GET_SIZE(values) != n) {
        PyErr_SetString(PyExc_ValueError, "replaced: as many values as objects");
        return NULL;
    }
    PyObject *out = PyList_New(n);
    if (out == NULL) return NULL;
    for (Py_ssize_t i = 0; i < n; i++) {
        PyObject *o = PyList_GET_ITEM(objs, i);
        if (Py_TYPE(o) != tp) {
            PyErr_Format(PyExc_TypeError, "replaced: a %s among the %s objects", Py_TYPE(o)->tp_name, tp->tp_name);
            Py_DECREF(out);
            return NULL;
        }
        PyObject *c = tp->tp_alloc(tp, 0); /* every slot NULL: safe for the collector meanwhile */
        if (c == NULL) {
            Py_DECREF(out);
            return NULL;
        }
        for (PyMemberDef *m = tp->tp_members; m->name != NULL; m++) {
            if (m->type != T_OBJECT_EX || m->offset == tp->tp_weaklistoffset) continue;
            PyObject *v = *(PyObject **)((char *)o + m->offset);
            Py_XINCREF(v);
            *(PyObject **)((char *)c + m->offset) = v;
        }
        PyObject *value = PyList_GET_ITEM(values, i);
        Py_INCREF(value);
        Py_XSETREF(*(PyObject **)((char *)c + fm->offset), value);
        PyList_SET_ITEM(out, i, c);
    }
    return out;
}

static PyMethodDef methods[] = {
    {"configure", configure, METH_VARARGS,
     "configure(Token, header_prefix, miss): the parser's token class and constants"},
    {"configure_lexer", configure_lexer, METH_VARARGS,
     "configure_lexer(LineTok, LineScan, kinds): the lexer's types and token kinds"},
    {"scan_line", scan_line, METH_VARARGS, "scan_line(line, in_comment) -> LineScan"},
    {"next_fast", next_fast, METH_VARARGS, "next_fast(scans, start, stop) -> the first fast line's index, or stop"},
    {"scan_lines", scan_lines, METH_VARARGS,
     "scan_lines(lines, start, stop, in_comment, into, old, classic, seen) -> (scans, scanned, fast)"},
    {"convert_range", convert_range, METH_VARARGS,
     "convert_range(scans, line, index, end_line, end_index, classic_words, extended_words, puncts)"},
    {"summarize", summarize, METH_VARARGS, "summarize(tokens, depth, statement_words) -> LineSummary"},
    {"walk", walk, METH_VARARGS, "walk(scans, start, sync_from, statement_words, Stmt) -> (stmts, tilde, synced)"},
    {"convert", convert, METH_VARARGS,
     "convert(rel_tokens, classic, words, puncts) -> (tokens, diags, tainted)"},
    {"replaced", replaced, METH_VARARGS,
     "replaced(objects, values, field) -> copies of the slotted objects, `field` set to each value"},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "fdd_lang.native._cparse", "The front end's per-token loop (fdd_lang/parser.py).", -1,
    methods,
};

PyMODINIT_FUNC PyInit__cparse(void) {
    if (PyType_Ready(&TableType) < 0 || PyType_Ready(&BuilderType) < 0 || PyType_Ready(&MakerType) < 0)
        return NULL;
    PyObject *m = PyModule_Create(&module);
    if (m == NULL) return NULL;
    if (PyModule_AddObjectRef(m, "Table", (PyObject *)&TableType) < 0 ||
        PyModule_AddObjectRef(m, "Builder", (PyObject *)&BuilderType) < 0 ||
        PyModule_AddObjectRef(m, "Maker", (PyObject *)&MakerType) < 0) {
        Py_DECREF(m);
        return NULL;
    }
    return m;
}
