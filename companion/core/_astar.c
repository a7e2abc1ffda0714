/* The search kernel behind companion.core.search: A* / Dijkstra on an 8-connected
 * grid, written against the plain CPython API and the buffer protocol.
 *
 * Model (the caller validates inputs; see companion/core/search.py):
 *   - cells are row-major indices into a C-contiguous bool array `blocked`;
 *   - straight moves have length 1, diagonal moves length `diag`
 *     (sqrt(2) in octile mode, 1.4 in the paper's mode);
 *   - a diagonal move needs both orthogonal neighbours free (no corner cutting);
 *   - a move into cell c costs length * (1 + cost[c]) when a cost layer is
 *     given (float64, or float32 read as the same doubles);
 *   - closed cells are never reopened (the paper's algorithm; with the octile
 *     heuristic, or the guided one (_guide.h), both consistent, this loses
 *     nothing);
 *   - the open list is ordered by f, then larger g (compared after rounding
 *     to float32), then lower cell index: a total order, so the result does
 *     not depend on heap layout or neighbour order, and a plain heapq
 *     reference reproduces it exactly.
 *
 * Speed: per-cell state lives in one reused workspace; a generation stamp
 * marks which cells the current search has touched, so a search costs what it
 * expands, not O(cells) of initialisation. The open list is a 4-ary heap of
 * 16-byte integer keys with decrease-key (each open cell once: with lazy
 * deletion half the pops were dead entries), behind a short sorted "front"
 * that takes the successors which pop next anyway; the open list, not the
 * grid, dominates the time. (Tried and dropped: lazy deletion, slower even
 * with a cost layer; the heap positions in an array apart from Node; a ring
 * of f-buckets ahead of the heap, which kept the heap at a few hundred
 * entries and made the guided search no faster.) The GIL is held throughout
 * because the workspace is shared; searches are short. tools/bench_search.py
 * measures it against a plain C A* (tools/bench/ref_astar.c) and other peers.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <limits.h>
#include <math.h>

#define H_OCTILE 0
#define H_MANHATTAN 1
#define H_ZERO 2
#define H_GUIDED 3 /* octile, raised by the coarse guide (_guide.h) */

/* cost layer kinds */
#define COST_NONE 0
#define COST_F64 1
#define COST_F32 2

typedef struct {
    double g;
    int32_t pos;    /* while open: its entry's place in the heap */
    uint32_t stamp; /* == gen: open (g valid); == gen + 1: closed; else unseen */
} Node;

/* Open-list entry: one unsigned 128-bit key. High 64 bits: the IEEE bits of
 * f (for non-negative doubles they order like the values); then the
 * complemented bits of g rounded to float32 (larger g first); then the cell
 * index. One integer comparison gives the whole order (f, larger g, index). */
typedef unsigned __int128 Entry;

static inline uint64_t
dbits(double x)
{
    uint64_t u;
    memcpy(&u, &x, sizeof u);
    return u;
}

static inline Entry
entry_make(double f, double g, uint32_t idx)
{
    float g32 = (float)g;
    uint32_t gb;
    memcpy(&gb, &g32, sizeof gb);
    return ((Entry)dbits(f) << 64) | ((Entry)(uint32_t)~gb << 32) | idx;
}

static inline uint32_t
entry_idx(Entry e)
{
    return (uint32_t)e;
}

static Node *ws_nodes = NULL;
/* apart from Node: written on every improvement, read only at the end */
static int32_t *ws_parent = NULL;
static Py_ssize_t ws_cap = 0;
static uint32_t ws_gen = 0;
static Entry *heap = NULL; /* a 4-ary heap, 0-based; children 4i+1..4i+4 share a cache line */
static Entry *heap_base = NULL;
static Py_ssize_t heap_cap = 0;
static Py_ssize_t heap_len = 0;

/* (Re)allocate the heap with room for cap entries, keeping its contents;
 * heap[1] sits on a 64-byte boundary, so each group of 4 siblings fills one
 * cache line. */
static int
heap_alloc(Py_ssize_t cap)
{
    void *mem = NULL;
    if (posix_memalign(&mem, 64, (size_t)(cap + 4) * sizeof(Entry)) != 0) {
        PyErr_NoMemory();
        return -1;
    }
    Entry *h = (Entry *)mem + 3;
    if (heap != NULL) {
        memcpy(h, heap, (size_t)heap_len * sizeof(Entry));
        free(heap_base);
    }
    heap_base = (Entry *)mem;
    heap = h;
    heap_cap = cap;
    return 0;
}

/* Start a search over n cells: returns the generation, or 0 on memory error. */
static uint32_t
workspace_begin(Py_ssize_t n)
{
    if (n > ws_cap) {
        free(ws_nodes);
        free(ws_parent);
        ws_nodes = (Node *)calloc((size_t)n, sizeof(Node));
        ws_parent = (int32_t *)malloc((size_t)n * sizeof(int32_t));
        if (ws_nodes == NULL || ws_parent == NULL) {
            free(ws_nodes);
            free(ws_parent);
            ws_nodes = NULL;
            ws_parent = NULL;
            ws_cap = 0;
            PyErr_NoMemory();
            return 0;
        }
        ws_cap = n;
        ws_gen = 0;
    }
    if (ws_gen >= UINT32_MAX - 4) {
        for (Py_ssize_t i = 0; i < ws_cap; i++)
            ws_nodes[i].stamp = 0;
        ws_gen = 0;
    }
    ws_gen += 2;
    if (heap == NULL && heap_alloc(1 << 14) < 0)
        return 0;
    heap_len = 0;
    return ws_gen;
}

static int
heap_grow(void)
{
    return heap_alloc(heap_cap * 2);
}

static inline void
heap_place(Py_ssize_t i, Entry e)
{
    heap[i] = e;
    ws_nodes[(uint32_t)e].pos = (int32_t)i;
}

static inline void
heap_sift_up(Py_ssize_t i, Entry e)
{
    while (i > 0) {
        Py_ssize_t p = (i - 1) >> 2;
        if (!(e < heap[p]))
            break;
        heap_place(i, heap[p]);
        i = p;
    }
    heap_place(i, e);
}

static inline void
heap_sift_down(Py_ssize_t i, Entry e)
{
    const Py_ssize_t n = heap_len;
    for (;;) {
        Py_ssize_t c = 4 * i + 1;
        if (c >= n)
            break;
        Py_ssize_t m = c, end = c + 4 < n ? c + 4 : n;
        for (Py_ssize_t k = c + 1; k < end; k++)
            m = heap[k] < heap[m] ? k : m;
        if (!(heap[m] < e))
            break;
        heap_place(i, heap[m]);
        i = m;
    }
    heap_place(i, e);
}

/* Bottom-up deletion: walk the hole down to a leaf along the smallest child
 * (branch-free), then sift the last entry up from there (it is usually large
 * and rises little). */
static inline Entry
heap_remove_top(void)
{
    Entry top = heap[0];
    Entry last = heap[--heap_len];
    const Py_ssize_t n = heap_len;
    Py_ssize_t i = 0, c;
    while ((c = 4 * i + 1) + 3 < n) {
        Py_ssize_t x = c + (heap[c + 1] < heap[c]);
        Py_ssize_t y = c + 2 + (heap[c + 3] < heap[c + 2]);
        Py_ssize_t m = heap[y] < heap[x] ? y : x;
        heap_place(i, heap[m]);
        i = m;
    }
    if (c < n) {
        Py_ssize_t m = c;
        for (Py_ssize_t k = c + 1; k < n; k++)
            m = heap[k] < heap[m] ? k : m;
        heap_place(i, heap[m]);
        i = m;
    }
    if (n > 0)
        heap_sift_up(i, last);
    return top;
}

/* The front: up to FRONT_CAP entries, each smaller than every heap entry,
 * sorted descending (the minimum last); a cell in the front has
 * pos = -(slot + 1). A* mostly pushes successors that sort before everything
 * already open (same f, larger g) and pops them next: they pass through this
 * short array instead of the heap. */
#ifndef FRONT_CAP /* tests build it small to exercise the overflow */
#define FRONT_CAP 16
#endif
static Entry front[FRONT_CAP];
static int front_len = 0;

static inline void
front_place(int j, Entry e)
{
    front[j] = e;
    ws_nodes[(uint32_t)e].pos = -(j + 1);
}

/* Remove the entry at heap position i. */
static inline void
heap_delete(Py_ssize_t i)
{
    Entry last = heap[--heap_len];
    if (i == heap_len)
        return;
    if (i > 0 && last < heap[(i - 1) >> 2])
        heap_sift_up(i, last);
    else
        heap_sift_down(i, last);
}

static inline int
heap_insert(Entry e)
{
    if (heap_len == heap_cap && heap_grow() < 0)
        return -1;
    heap_sift_up(heap_len++, e);
    return 0;
}

/* Put a cell that is in neither structure into the open list. */
static inline int
open_insert(Entry e)
{
    if (heap_len > 0 && !(e < heap[0]))
        return heap_insert(e);
    if (front_len == FRONT_CAP) {
        if (front[0] < e) /* larger than the whole front: the heap's new top */
            return heap_insert(e);
        if (heap_insert(front[0]) < 0) /* the largest front entry moves to the heap */
            return -1;
        for (int j = 1; j < FRONT_CAP; j++)
            front_place(j - 1, front[j]);
        front_len--;
    }
    int i = front_len++;
    while (i > 0 && front[i - 1] < e) {
        front_place(i, front[i - 1]);
        i--;
    }
    front_place(i, e);
    return 0;
}

/* Insert a cell, or move its entry when it is already open (decrease-key:
 * the open list holds each open cell once). */
static inline int
heap_push_cell(double f, double g, uint32_t idx, int is_open)
{
    Entry e = entry_make(f, g, idx);
    if (is_open) {
        int32_t pos = ws_nodes[idx].pos;
        if (pos < 0) { /* in the front: take it out, insert anew */
            for (int j = -pos; j < front_len; j++)
                front_place(j - 1, front[j]);
            front_len--;
            return open_insert(e);
        }
        Py_ssize_t i = pos;
        if (e < heap[0]) { /* now below the heap's top: it belongs in the front */
            heap_delete(i);
            return open_insert(e);
        }
        /* a lower g almost always lowers f; if rounding keeps f, the key rises */
        if (i > 0 && e < heap[(i - 1) >> 2])
            heap_sift_up(i, e);
        else
            heap_sift_down(i, e);
        return 0;
    }
    return open_insert(e);
}

static inline Entry
heap_pop(void)
{
    if (front_len > 0)
        return front[--front_len];
    return heap_remove_top();
}

static inline double
heuristic(int kind, Py_ssize_t r, Py_ssize_t c, Py_ssize_t gr, Py_ssize_t gc, double dm1)
{
    if (kind == H_ZERO)
        return 0.0;
    Py_ssize_t dr = r > gr ? r - gr : gr - r;
    Py_ssize_t dc = c > gc ? c - gc : gc - c;
    if (kind == H_MANHATTAN)
        return (double)(dr + dc);
    /* octile: max + (diag - 1) * min, same operation order as the reference */
    return dr > dc ? (double)dr + dm1 * (double)dc : (double)dc + dm1 * (double)dr;
}

/* The cell path from the search tree, start to `end`, as bytes of int64
 * (row, col) pairs: numpy reads it with frombuffer, no copy. */
static PyObject *
path_bytes(Py_ssize_t end, Py_ssize_t cols)
{
    Py_ssize_t len = 0;
    for (int32_t i = (int32_t)end; i >= 0; i = ws_parent[i])
        len++;
    PyObject *out = PyBytes_FromStringAndSize(NULL, len * 2 * (Py_ssize_t)sizeof(int64_t));
    if (out == NULL)
        return NULL;
    int64_t *p = (int64_t *)PyBytes_AS_STRING(out);
    Py_ssize_t k = len;
    for (int32_t i = (int32_t)end; i >= 0; i = ws_parent[i]) {
        k--;
        p[2 * k] = i / cols;
        p[2 * k + 1] = i % cols;
    }
    return out;
}

#include "_guide.h"

typedef struct {
    const unsigned char *blk;
    const void *cost; /* NULL: no cost layer */
    int cost_kind;    /* COST_NONE, COST_F64, COST_F32 */
    Guide guide;      /* H_GUIDED only */
    Py_ssize_t rows, cols;
    Py_ssize_t start, goal; /* goal < 0: no goal (flood) */
    double diag;
    /* flood only: stop at the first cell at squared distance d2 from (tr, tc) */
    Py_ssize_t tr, tc;
    long long d2;
    long long expanded;
} Search;

static inline double
cell_cost(const void *cost, int kind, Py_ssize_t i)
{
    return kind == COST_F32 ? (double)((const float *)cost)[i] : ((const double *)cost)[i];
}

/* h of a cell: the kind's formula, with the guide on top for H_GUIDED */
static inline double
cell_h(int kind, const Guide *G, Py_ssize_t r, Py_ssize_t c, Py_ssize_t gr, Py_ssize_t gc, double dm1)
{
    if (kind == H_GUIDED) {
        double h = heuristic(H_OCTILE, r, c, gr, gc, dm1);
        return G->active ? guide_h(G, r, c, h) : h;
    }
    return heuristic(kind, r, c, gr, gc, dm1);
}

/* A cell the guide cannot connect to the goal (h = inf) is never opened. */
#define RELAX(NB, STEP, NR, NC)                                                       \
    do {                                                                              \
        Py_ssize_t nb_ = (NB);                                                        \
        Node *m_ = &nodes[nb_];                                                       \
        double ng_ = g + (ckind ? (STEP) * (1.0 + cell_cost(cost, ckind, nb_)) : (STEP)); \
        const int open_ = m_->stamp == gen;                                           \
        if (open_) {                                                                  \
            if (!(ng_ < m_->g))                                                       \
                break;                                                                \
        }                                                                             \
        else if (m_->stamp == gen + 1)                                                \
            break;                                                                    \
        const double h_ = cell_h(hkind, G, (NR), (NC), gr, gc, dm1);                  \
        if (hkind == H_GUIDED && !(h_ < INFINITY))                                    \
            break;                                                                    \
        m_->stamp = gen;                                                              \
        m_->g = ng_;                                                                  \
        parent[nb_] = (int32_t)idx;                                                   \
        if (heap_push_cell(ng_ + h_, ng_, (uint32_t)nb_, open_) < 0)                  \
            return -2;                                                                \
    } while (0)

/* Returns the goal index when reached, -1 when the open list runs dry, -2 on
 * memory error. With goal < 0 (flood: a Dijkstra, h = 0) the goal is the first
 * cell closed at squared distance s->d2 from (tr, tc): cells close in (g,
 * index) order, so of the cells at that distance it is the one of least g,
 * then least index. */
static inline __attribute__((always_inline)) Py_ssize_t
run(Search *s, const int hkind, const int ckind, const int flood)
{
    const unsigned char *blk = s->blk;
    const void *cost = s->cost;
    const Guide *G = &s->guide;
    const Py_ssize_t rows = s->rows, cols = s->cols, goal = s->goal;
    const Py_ssize_t gr = flood ? 0 : goal / cols, gc = flood ? 0 : goal % cols;
    const double diag = s->diag, dm1 = s->diag - 1.0;
    uint32_t gen = workspace_begin(rows * cols);
    if (gen == 0)
        return -2;
    Node *nodes = ws_nodes;
    int32_t *parent = ws_parent;
    long long expanded = 0;
    Py_ssize_t start = s->start;

    heap_len = 0;
    front_len = 0;
    const double h0 = cell_h(hkind, G, start / cols, start % cols, gr, gc, dm1);
    if (!(h0 < INFINITY)) { /* the guide proves the goal out of reach */
        s->expanded = 0;
        return -1;
    }
    nodes[start].stamp = gen;
    nodes[start].g = 0.0;
    parent[start] = -1;
    if (heap_push_cell(h0, 0.0, (uint32_t)start, 0) < 0)
        return -2;

    while (heap_len > 0 || front_len > 0) {
        Entry e = heap_pop();
        const Py_ssize_t idx = entry_idx(e);
        Node *n = &nodes[idx];
        const double g = n->g;
        const Py_ssize_t r = (Py_ssize_t)((uint32_t)idx / (uint32_t)cols), c = idx - r * cols;
        n->stamp = gen + 1;
        expanded++;
        if (flood) {
            const long long dr = (long long)(r - s->tr), dc = (long long)(c - s->tc);
            if (dr * dr + dc * dc == s->d2) {
                s->expanded = expanded;
                return idx;
            }
        }
        else if (idx == goal) {
            s->expanded = expanded;
            return idx;
        }
        const int up = r > 0 && !blk[idx - cols];
        const int down = r + 1 < rows && !blk[idx + cols];
        const int left = c > 0 && !blk[idx - 1];
        const int right = c + 1 < cols && !blk[idx + 1];
        if (up)
            RELAX(idx - cols, 1.0, r - 1, c);
        if (down)
            RELAX(idx + cols, 1.0, r + 1, c);
        if (left)
            RELAX(idx - 1, 1.0, r, c - 1);
        if (right)
            RELAX(idx + 1, 1.0, r, c + 1);
        if (up && left && !blk[idx - cols - 1])
            RELAX(idx - cols - 1, diag, r - 1, c - 1);
        if (up && right && !blk[idx - cols + 1])
            RELAX(idx - cols + 1, diag, r - 1, c + 1);
        if (down && left && !blk[idx + cols - 1])
            RELAX(idx + cols - 1, diag, r + 1, c - 1);
        if (down && right && !blk[idx + cols + 1])
            RELAX(idx + cols + 1, diag, r + 1, c + 1);
    }
    s->expanded = expanded;
    return -1;
}

#define RUN_COSTS(H, FLOOD)                                                                \
    (s->cost_kind == COST_F32   ? run(s, (H), COST_F32, (FLOOD))                            \
     : s->cost_kind == COST_F64 ? run(s, (H), COST_F64, (FLOOD))                            \
                                : run(s, (H), COST_NONE, (FLOOD)))

static Py_ssize_t
dispatch(Search *s, int hkind, int flood)
{
    if (flood)
        return RUN_COSTS(H_ZERO, 1);
    switch (hkind) {
    case H_OCTILE:
        return RUN_COSTS(H_OCTILE, 0);
    case H_MANHATTAN:
        return RUN_COSTS(H_MANHATTAN, 0);
    case H_GUIDED:
        return RUN_COSTS(H_GUIDED, 0);
    default:
        return RUN_COSTS(H_ZERO, 0);
    }
}

/* The cost buffer's element kind from its format ("d" or "f", native order). */
static int
cost_kind_of(const Py_buffer *view)
{
    const char *fmt = view->format ? view->format : "B";
    if (*fmt == '@' || *fmt == '=' || *fmt == '<')
        fmt++;
    if (fmt[0] == 'd' && fmt[1] == '\0' && view->itemsize == 8)
        return COST_F64;
    if (fmt[0] == 'f' && fmt[1] == '\0' && view->itemsize == 4)
        return COST_F32;
    return COST_NONE;
}

/* Borrow the grid buffers; returns 0 on success (views must then be released). */
static int
get_buffers(PyObject *blocked, PyObject *cost, Py_ssize_t rows, Py_ssize_t cols,
            Py_buffer *bview, Py_buffer *cview, Search *s)
{
    if (rows <= 0 || cols <= 0 || rows > INT32_MAX / cols) {
        PyErr_SetString(PyExc_ValueError, "grid shape out of range");
        return -1;
    }
    if (PyObject_GetBuffer(blocked, bview, PyBUF_SIMPLE) < 0)
        return -1;
    if (bview->len != rows * cols) {
        PyBuffer_Release(bview);
        PyErr_SetString(PyExc_ValueError, "blocked buffer size does not match the shape");
        return -1;
    }
    s->blk = (const unsigned char *)bview->buf;
    s->cost = NULL;
    s->cost_kind = COST_NONE;
    s->guide.active = 0;
    if (cost != Py_None) {
        if (PyObject_GetBuffer(cost, cview, PyBUF_C_CONTIGUOUS | PyBUF_FORMAT) < 0) {
            PyBuffer_Release(bview);
            return -1;
        }
        int kind = cost_kind_of(cview);
        if (kind == COST_NONE || cview->len != rows * cols * cview->itemsize) {
            PyBuffer_Release(cview);
            PyBuffer_Release(bview);
            PyErr_SetString(PyExc_ValueError,
                            "cost buffer must be float64 or float32 of the grid's shape");
            return -1;
        }
        s->cost = cview->buf;
        s->cost_kind = kind;
    }
    s->rows = rows;
    s->cols = cols;
    return 0;
}

static void
release_buffers(Search *s, Py_buffer *bview, Py_buffer *cview)
{
    if (s->cost != NULL)
        PyBuffer_Release(cview);
    PyBuffer_Release(bview);
}

static int
check_cell(Py_ssize_t i, Py_ssize_t n, const char *what)
{
    if (i < 0 || i >= n) {
        PyErr_Format(PyExc_ValueError, "%s index out of range", what);
        return -1;
    }
    return 0;
}

PyDoc_STRVAR(astar_doc,
"astar(blocked, cost, rows, cols, start, goal, diag, heuristic, guide_shift=3)\n"
"-> (path_bytes or None, cost, expanded)\n\n"
"A* from flat index start to goal; heuristic 0 octile, 1 Manhattan, 2 none,\n"
"3 octile raised by the coarse guide on 2^guide_shift-cell blocks (_guide.h).\n"
"cost: None, or a C-contiguous float64 or float32 array of the grid's shape.\n"
"path_bytes holds int64 (row, col) pairs, start to goal; None when unreachable.\n"
"Inputs are trusted: companion.core.search validates them.");

static PyObject *
py_astar(PyObject *self, PyObject *args)
{
    PyObject *blocked, *cost;
    Py_ssize_t rows, cols, start, goal;
    double diag;
    int hkind, shift = 3;
    if (!PyArg_ParseTuple(args, "OOnnnndi|i", &blocked, &cost, &rows, &cols, &start, &goal,
                          &diag, &hkind, &shift))
        return NULL;
    if (shift < 1 || shift > 6) {
        PyErr_SetString(PyExc_ValueError, "guide_shift must be 1..6");
        return NULL;
    }
    Py_buffer bview, cview;
    Search s;
    if (get_buffers(blocked, cost, rows, cols, &bview, &cview, &s) < 0)
        return NULL;
    if (check_cell(start, rows * cols, "start") < 0 || check_cell(goal, rows * cols, "goal") < 0) {
        release_buffers(&s, &bview, &cview);
        return NULL;
    }
    s.start = start;
    s.goal = goal;
    s.diag = diag;
    s.expanded = 0;
    if (hkind == H_GUIDED &&
        guide_build(&s.guide, s.blk, s.cost, s.cost_kind, rows, cols, goal / cols, goal % cols, diag,
                    shift) < 0) {
        release_buffers(&s, &bview, &cview);
        return NULL;
    }
    Py_ssize_t end = dispatch(&s, hkind, 0);
    release_buffers(&s, &bview, &cview);
    if (end == -2)
        return NULL;
    if (end < 0)
        return Py_BuildValue("(OdL)", Py_None, 0.0, s.expanded);
    PyObject *path = path_bytes(end, cols);
    if (path == NULL)
        return NULL;
    return Py_BuildValue("(NdL)", path, ws_nodes[end].g, s.expanded);
}

/* The free cells reachable from the free start by the search's moves, each
 * visited once (breadth-first, with the parent array as the queue): returns
 * how many (-1 on memory error), in *d2 the least squared distance to
 * (tr, tc) among them and in *at the cell at it, or -1 when several are. */
static long long
reach(const Search *s, long long *d2, Py_ssize_t *at)
{
    const unsigned char *blk = s->blk;
    const Py_ssize_t rows = s->rows, cols = s->cols;
    const uint32_t gen = workspace_begin(rows * cols);
    if (gen == 0)
        return -1;
    Node *nodes = ws_nodes;
    int32_t *queue = ws_parent;
    Py_ssize_t head = 0, tail = 0, best_at = -1;
    long long best = LLONG_MAX;
    nodes[s->start].stamp = gen;
    queue[tail++] = (int32_t)s->start;
#define VISIT(NB)                                   \
    do {                                            \
        const Py_ssize_t nb_ = (NB);                \
        if (nodes[nb_].stamp != gen) {              \
            nodes[nb_].stamp = gen;                 \
            queue[tail++] = (int32_t)nb_;           \
        }                                           \
    } while (0)
    while (head < tail) {
        const Py_ssize_t idx = queue[head++];
        const Py_ssize_t r = idx / cols, c = idx - r * cols;
        const long long dr = (long long)(r - s->tr), dc = (long long)(c - s->tc);
        const long long d = dr * dr + dc * dc;
        if (d < best) {
            best = d;
            best_at = idx;
        }
        else if (d == best)
            best_at = -1;
        const int up = r > 0 && !blk[idx - cols];
        const int down = r + 1 < rows && !blk[idx + cols];
        const int left = c > 0 && !blk[idx - 1];
        const int right = c + 1 < cols && !blk[idx + 1];
        if (up)
            VISIT(idx - cols);
        if (down)
            VISIT(idx + cols);
        if (left)
            VISIT(idx - 1);
        if (right)
            VISIT(idx + 1);
        if (up && left && !blk[idx - cols - 1])
            VISIT(idx - cols - 1);
        if (up && right && !blk[idx - cols + 1])
            VISIT(idx - cols + 1);
        if (down && left && !blk[idx + cols - 1])
            VISIT(idx + cols - 1);
        if (down && right && !blk[idx + cols + 1])
            VISIT(idx + cols + 1);
    }
#undef VISIT
    *d2 = best;
    *at = best_at;
    return (long long)tail;
}

PyDoc_STRVAR(nearest_doc,
"nearest(blocked, cost, rows, cols, start, target, diag) -> (cell, expanded)\n\n"
"The flat index of the free cell reachable from start (a free cell) nearest to\n"
"target by Euclidean cell distance (ties: lower path cost, then lower index),\n"
"and how many cells are reachable. A breadth-first pass finds the distance;\n"
"only when several cells share it does a Dijkstra from start run, up to the\n"
"first of them it closes.");

static PyObject *
py_nearest(PyObject *self, PyObject *args)
{
    PyObject *blocked, *cost;
    Py_ssize_t rows, cols, start, target;
    double diag;
    if (!PyArg_ParseTuple(args, "OOnnnnd", &blocked, &cost, &rows, &cols, &start, &target, &diag))
        return NULL;
    Py_buffer bview, cview;
    Search s;
    if (get_buffers(blocked, cost, rows, cols, &bview, &cview, &s) < 0)
        return NULL;
    if (check_cell(start, rows * cols, "start") < 0 || check_cell(target, rows * cols, "target") < 0) {
        release_buffers(&s, &bview, &cview);
        return NULL;
    }
    s.start = start;
    s.goal = -1;
    s.tr = target / cols;
    s.tc = target % cols;
    s.diag = diag;
    s.expanded = 0;
    Py_ssize_t at;
    const long long reachable = reach(&s, &s.d2, &at);
    if (reachable >= 0 && at < 0)
        at = dispatch(&s, H_ZERO, 1); /* always found: the tied cells are reachable */
    release_buffers(&s, &bview, &cview);
    if (reachable < 0 || at == -2)
        return NULL;
    if (at < 0) {
        PyErr_SetString(PyExc_SystemError, "nearest: the flood missed the reachable cells");
        return NULL;
    }
    return Py_BuildValue("(nL)", at, reachable);
}

PyDoc_STRVAR(escape_doc,
"escape(blocked, cost, rows, cols, start, diag) -> (path_bytes, cost, expanded) or None\n\n"
"Shortest way out of blocked cells: Dijkstra from start over every cell (all\n"
"8 moves, blocked or not) until the first free cell is closed (ties: lower\n"
"index). None when the grid has no free cell.");

static PyObject *
py_escape(PyObject *self, PyObject *args)
{
    PyObject *blocked, *cost;
    Py_ssize_t rows, cols, start;
    double diag;
    if (!PyArg_ParseTuple(args, "OOnnnd", &blocked, &cost, &rows, &cols, &start, &diag))
        return NULL;
    Py_buffer bview, cview;
    Search s;
    if (get_buffers(blocked, cost, rows, cols, &bview, &cview, &s) < 0)
        return NULL;
    if (check_cell(start, rows * cols, "start") < 0) {
        release_buffers(&s, &bview, &cview);
        return NULL;
    }
    uint32_t gen = workspace_begin(rows * cols);
    if (gen == 0) {
        release_buffers(&s, &bview, &cview);
        return NULL;
    }
    const unsigned char *blk = s.blk;
    const void *cst = s.cost;
    const int ckind = s.cost_kind;
    Node *nodes = ws_nodes;
    long long expanded = 0;
    Py_ssize_t found = -1;
    heap_len = 0;
    front_len = 0;
    nodes[start].stamp = gen;
    nodes[start].g = 0.0;
    ws_parent[start] = -1;
    int err = heap_push_cell(0.0, 0.0, (uint32_t)start, 0);
    while (!err && (heap_len > 0 || front_len > 0)) {
        Entry e = heap_pop();
        Py_ssize_t idx = entry_idx(e);
        Node *n = &nodes[idx];
        const double eg = n->g;
        n->stamp = gen + 1;
        expanded++;
        if (!blk[idx]) {
            found = idx;
            break;
        }
        Py_ssize_t r = idx / cols, c = idx - r * cols;
        for (int dr = -1; dr <= 1 && !err; dr++) {
            for (int dc = -1; dc <= 1; dc++) {
                Py_ssize_t nr = r + dr, nc = c + dc;
                if ((dr == 0 && dc == 0) || nr < 0 || nr >= rows || nc < 0 || nc >= cols)
                    continue;
                Py_ssize_t nb = nr * cols + nc;
                Node *m = &nodes[nb];
                double step = (dr != 0 && dc != 0) ? diag : 1.0;
                double ng = eg + (ckind ? step * (1.0 + cell_cost(cst, ckind, nb)) : step);
                const int open = m->stamp == gen;
                if (m->stamp == gen + 1 || (open && !(ng < m->g)))
                    continue;
                m->stamp = gen;
                m->g = ng;
                ws_parent[nb] = (int32_t)idx;
                if (heap_push_cell(ng, ng, (uint32_t)nb, open) < 0) {
                    err = 1;
                    break;
                }
            }
        }
    }
    release_buffers(&s, &bview, &cview);
    if (err)
        return NULL;
    if (found < 0)
        Py_RETURN_NONE;
    PyObject *path = path_bytes(found, cols);
    if (path == NULL)
        return NULL;
    return Py_BuildValue("(NdL)", path, nodes[found].g, expanded);
}

/* Supercover traversal of the segment between the centres of cells
 * (r0, c0) and (r1, c1): every cell the segment touches, and at an exact
 * corner crossing all four cells around the corner. Row boundary i (1..nr)
 * is crossed at t = (i - 1/2) / nr, column boundary j at (j - 1/2) / nc;
 * comparing (2i - 1) * nc with (2j - 1) * nr keeps it in exact integers.
 *
 * With a cost layer it also prices the segment as the search prices moves,
 * but exactly: its length (in cells) times (1 + cost) of each cell, split by
 * the parameter t at which the segment enters and leaves the cell (a corner
 * crossing spends no length in the two side cells, which must still be
 * free). Returns -1 when the segment touches a blocked cell (blk NULL:
 * nothing is), else its price (cost NULL: 0, only freedom is asked). */
static double
segment_cost(const unsigned char *blk, const void *cost, int kind, Py_ssize_t cols, Py_ssize_t r0,
             Py_ssize_t c0, Py_ssize_t r1, Py_ssize_t c1)
{
    const long long nr = r1 > r0 ? r1 - r0 : r0 - r1;
    const long long nc = c1 > c0 ? c1 - c0 : c0 - c1;
    const Py_ssize_t sr = r1 > r0 ? 1 : -1, sc = c1 > c0 ? 1 : -1;
    Py_ssize_t r = r0, c = c0;
    if (blk != NULL && blk[r * cols + c])
        return -1.0;
    double sum = 0.0, t_prev = 0.0;
    long long i = 1, j = 1;
    while (i <= nr || j <= nc) {
        long long a = i <= nr ? (2 * i - 1) * nc : LLONG_MAX;
        long long b = j <= nc ? (2 * j - 1) * nr : LLONG_MAX;
        if (cost != NULL) {
            double t = a <= b ? (double)(2 * i - 1) / (double)(2 * nr) : (double)(2 * j - 1) / (double)(2 * nc);
            sum += (t - t_prev) * (1.0 + cell_cost(cost, kind, r * cols + c));
            t_prev = t;
        }
        if (a < b) {
            r += sr;
            i++;
        }
        else if (b < a) {
            c += sc;
            j++;
        }
        else { /* through a corner: the two side cells count too */
            if (blk != NULL && (blk[(r + sr) * cols + c] || blk[r * cols + c + sc]))
                return -1.0;
            r += sr;
            c += sc;
            i++;
            j++;
        }
        if (blk != NULL && blk[r * cols + c])
            return -1.0;
    }
    if (cost == NULL)
        return 0.0;
    sum += (1.0 - t_prev) * (1.0 + cell_cost(cost, kind, r * cols + c));
    return sum * sqrt((double)(nr * nr + nc * nc));
}

static int
segment_free(const unsigned char *blk, Py_ssize_t cols, Py_ssize_t r0, Py_ssize_t c0, Py_ssize_t r1,
             Py_ssize_t c1)
{
    return segment_cost(blk, NULL, COST_NONE, cols, r0, c0, r1, c1) >= 0.0;
}

/* May the pruned path go straight from cells[a] to cells[b]? Free, and with a
 * cost layer no dearer than the path's own stretch from a to b (up to float
 * rounding: a straight run of steps costs the same as the leg along it). */
static int
leg_ok(const Search *s, const double *upto, const int64_t *p, Py_ssize_t a, Py_ssize_t b)
{
    if (upto == NULL)
        return segment_free(s->blk, s->cols, p[2 * a], p[2 * a + 1], p[2 * b], p[2 * b + 1]);
    double leg = segment_cost(s->blk, s->cost, s->cost_kind, s->cols, p[2 * a], p[2 * a + 1], p[2 * b],
                              p[2 * b + 1]);
    double own = upto[b] - upto[a];
    return leg >= 0.0 && leg <= own + 1e-9 * (1.0 + own);
}

PyDoc_STRVAR(line_free_doc,
"line_free(blocked, rows, cols, r0, c0, r1, c1) -> bool\n\n"
"True when no cell the centre-to-centre segment touches is blocked (cells in range).");

static PyObject *
py_line_free(PyObject *self, PyObject *args)
{
    PyObject *blocked;
    Py_ssize_t rows, cols, r0, c0, r1, c1;
    if (!PyArg_ParseTuple(args, "Onnnnnn", &blocked, &rows, &cols, &r0, &c0, &r1, &c1))
        return NULL;
    Py_buffer bview, cview;
    Search s;
    if (get_buffers(blocked, Py_None, rows, cols, &bview, &cview, &s) < 0)
        return NULL;
    if (r0 < 0 || r0 >= rows || r1 < 0 || r1 >= rows || c0 < 0 || c0 >= cols || c1 < 0 ||
        c1 >= cols) {
        release_buffers(&s, &bview, &cview);
        PyErr_SetString(PyExc_ValueError, "cell out of range");
        return NULL;
    }
    int ok = segment_free(s.blk, cols, r0, c0, r1, c1);
    release_buffers(&s, &bview, &cview);
    return PyBool_FromLong(ok);
}

PyDoc_STRVAR(prune_doc,
"prune(blocked, rows, cols, cells, first, cost=None) -> bytes of int64 (row, col) pairs\n\n"
"cells: C-contiguous int64 (N, 2) buffer of in-range cells. Keeps cells[0..first]\n"
"as they are, then greedily keeps the furthest cell visible from the last kept\n"
"one; the last cell is always kept. With a cost layer (float64 or float32 of the\n"
"grid's shape) a cell is visible only if the straight leg to it costs no more\n"
"(segment_cost) than the stretch of the path it replaces.");

static PyObject *
py_prune(PyObject *self, PyObject *args)
{
    PyObject *blocked, *cells_obj, *cost = Py_None;
    Py_ssize_t rows, cols, first;
    if (!PyArg_ParseTuple(args, "OnnOn|O", &blocked, &rows, &cols, &cells_obj, &first, &cost))
        return NULL;
    Py_buffer bview, cview, pview;
    Search s;
    if (get_buffers(blocked, cost, rows, cols, &bview, &cview, &s) < 0)
        return NULL;
    if (PyObject_GetBuffer(cells_obj, &pview, PyBUF_SIMPLE) < 0) {
        release_buffers(&s, &bview, &cview);
        return NULL;
    }
    const int64_t *p = (const int64_t *)pview.buf;
    Py_ssize_t n = pview.len / (Py_ssize_t)(2 * sizeof(int64_t));
    PyObject *out = NULL;
    int64_t *keep = (int64_t *)malloc((size_t)(n > 0 ? n : 1) * 2 * sizeof(int64_t));
    /* with a cost layer: the path's own price from cells[0] to cells[k], step by step */
    double *upto = s.cost != NULL ? (double *)malloc((size_t)(n > 0 ? n : 1) * sizeof(double)) : NULL;
    if (keep == NULL || (s.cost != NULL && upto == NULL)) {
        PyErr_NoMemory();
        goto done;
    }
    for (Py_ssize_t k = 0; k < n; k++) {
        if (p[2 * k] < 0 || p[2 * k] >= rows || p[2 * k + 1] < 0 || p[2 * k + 1] >= cols) {
            PyErr_SetString(PyExc_ValueError, "cell out of range");
            goto done;
        }
    }
    if (upto != NULL && n > 0) {
        upto[0] = 0.0; /* the steps priced as they are, blocked or not (an escape) */
        for (Py_ssize_t k = 1; k < n; k++)
            upto[k] = upto[k - 1] + segment_cost(NULL, s.cost, s.cost_kind, cols, p[2 * (k - 1)],
                                                 p[2 * (k - 1) + 1], p[2 * k], p[2 * k + 1]);
    }
    Py_ssize_t m = 0;
    if (first >= n)
        first = n - 1;
    for (Py_ssize_t k = 0; k <= first && k < n; k++) {
        keep[2 * m] = p[2 * k];
        keep[2 * m + 1] = p[2 * k + 1];
        m++;
    }
    Py_ssize_t anchor = first;
    while (anchor >= 0 && anchor < n - 1) {
        Py_ssize_t k = anchor + 1; /* the next cell is kept even if the step is not free */
        while (k + 1 < n && leg_ok(&s, upto, p, anchor, k + 1))
            k++;
        keep[2 * m] = p[2 * k];
        keep[2 * m + 1] = p[2 * k + 1];
        m++;
        anchor = k;
    }
    out = PyBytes_FromStringAndSize((const char *)keep, m * 2 * (Py_ssize_t)sizeof(int64_t));
done:
    free(keep);
    free(upto);
    PyBuffer_Release(&pview);
    release_buffers(&s, &bview, &cview);
    return out;
}

static PyObject *
py_release(PyObject *self, PyObject *unused)
{
    free(ws_nodes);
    free(ws_parent);
    ws_nodes = NULL;
    ws_parent = NULL;
    ws_cap = 0;
    ws_gen = 0;
    free(heap_base);
    heap_base = NULL;
    free(guide_mem);
    guide_mem = NULL;
    guide_cap = 0;
    heap = NULL;
    heap_cap = 0;
    heap_len = 0;
    Py_RETURN_NONE;
}

static PyMethodDef methods[] = {
    {"astar", py_astar, METH_VARARGS, astar_doc},
    {"nearest", py_nearest, METH_VARARGS, nearest_doc},
    {"escape", py_escape, METH_VARARGS, escape_doc},
    {"line_free", py_line_free, METH_VARARGS, line_free_doc},
    {"prune", py_prune, METH_VARARGS, prune_doc},
    {"release", py_release, METH_NOARGS, "Free the reused search workspace."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "companion.core._astar",
    "Compiled A* kernel for companion.core.search (inputs are validated there).", -1, methods,
};

PyMODINIT_FUNC
PyInit__astar(void)
{
    return PyModule_Create(&module);
}
