/* The guided heuristic of companion.core.search (heuristic="guided"): a
 * consistent lower bound on the cost to the goal that knows about walls and
 * cost layers, from a Dijkstra on a coarse lattice. Included by _astar.c.
 *
 * Construction (B = 2^shift fine cells a side; see search.py for the proof):
 *   - lattice node (i, j) sits at fine coordinates (i B - B/2 - 1/2,
 *     j B - B/2 - 1/2); square (q, p) has corners (q, p) "a", (q+1, p) "b",
 *     (q, p+1) "c", (q+1, p+1) "d", and holds fine cell (r, c) when
 *     q = (r + B/2) >> shift, p = (c + B/2) >> shift;
 *   - W(q, p) = min of (1 + cost) (1 without a layer) over the free cells of
 *     rows (q-1) B + B/2 - 1 .. q B + B/2, columns likewise (inf if none):
 *     every cell a move can enter while its segment touches the square (the
 *     cell is at most one cell away from any point of the segment);
 *   - D = Dijkstra on the lattice from the goal square's corners (seeded with
 *     W(goal square) x octile distance to the goal): axis edges B W, diagonal
 *     edges diag B W, W the smaller of the squares beside an axis edge, the
 *     square's own for a diagonal; no edge where W is inf;
 *   - each square is split into 4 triangles by its centre; the centre value
 *     is the largest that keeps every triangle's gradient inside the octile
 *     dual ball of radius W (|gx|, |gy| <= W, |gx| + |gy| <= diag W);
 *   - I(r, c) = that piecewise-linear function at the cell centre;
 *     h = max(octile, kappa (I(cell) - I(goal))), kappa = 1 - 2^-30 leaving
 *     room for the guide's own rounding. Cells whose square the lattice
 *     cannot reach from the goal cannot reach it either: h = inf.
 * tests/core/reference_search.py builds the same numbers in plain Python.
 */
#include <math.h>
#include <string.h>

#define GUIDE_KAPPA (1.0 - 0x1p-30)
/* a centre interval may be empty by rounding only: beyond this, fall back */
#define GUIDE_TOLERANCE 1e-10

/* Where a cell centre lies in its square: the triangle's edge corners
 * (indices into a square's a, b, c, d) and the two weights of
 * I = P0 + alpha (P1 - P0) + beta (2 centre - P0 - P1). */
typedef struct {
    double alpha, beta;
    int32_t i0, i1;
} GuideSpot;

typedef struct {
    int active; /* 0: the plain octile heuristic */
    int shift;
    Py_ssize_t nqr, nqc; /* squares */
    double *sq;          /* per square a, b, c, d, centre; a = inf: unreachable */
    GuideSpot *spot;     /* B x B: by the cell's (row, col) offset in its square */
    double ig;           /* I(goal) */
} Guide;

static double *guide_mem = NULL;
static Py_ssize_t guide_cap = 0;

/* The lattice Dijkstra's open list: a binary heap of node indices keyed by
 * D, with each node's place in it (pos = place + 1; 0: not queued; -1:
 * done), so a node is queued once and moved up when its D drops. Any exact
 * Dijkstra gives the same D: a node's D is the least D[u] + w over the
 * neighbours u of smaller D (a neighbour of equal D cannot lower it, as
 * adding w >= 0 never rounds below D[u]), whatever order ties pop in. */
static inline void
guide_sift_up(int32_t *h, int32_t *pos, const double *D, Py_ssize_t i, int32_t u)
{
    const double d = D[u];
    while (i > 0) {
        const Py_ssize_t p = (i - 1) >> 1;
        if (!(d < D[h[p]]))
            break;
        h[i] = h[p];
        pos[h[i]] = (int32_t)(i + 1);
        i = p;
    }
    h[i] = u;
    pos[u] = (int32_t)(i + 1);
}

static inline int32_t
guide_pop(int32_t *h, int32_t *pos, const double *D, Py_ssize_t *n)
{
    const int32_t top = h[0], last = h[--(*n)];
    pos[top] = -1;
    if (*n == 0)
        return top;
    const double d = D[last];
    Py_ssize_t i = 0;
    for (;;) {
        Py_ssize_t c = 2 * i + 1;
        if (c >= *n)
            break;
        if (c + 1 < *n && D[h[c + 1]] < D[h[c]])
            c++;
        if (!(D[h[c]] < d))
            break;
        h[i] = h[c];
        pos[h[i]] = (int32_t)(i + 1);
        i = c;
    }
    h[i] = last;
    pos[last] = (int32_t)(i + 1);
    return top;
}

/* The triangle of the cell at offset (ku, kv) in its square, at
 * fu = (ku + 1/2) / B, fv = (kv + 1/2) / B: nearest the side fu = 0 (a-c),
 * fv = 0 (a-b), fu = 1 (b-d) or fv = 1 (c-d). */
static GuideSpot
guide_spot(int ku, int kv, int shift)
{
    const double inv = 1.0 / (double)((Py_ssize_t)1 << shift);
    const double fu = (double)ku * inv + 0.5 * inv, fv = (double)kv * inv + 0.5 * inv;
    if (fu <= fv && fu <= 1.0 - fv)
        return (GuideSpot){fv, fu, 0, 2};
    if (fv <= fu && fv <= 1.0 - fu)
        return (GuideSpot){fu, fv, 0, 1};
    if (fu >= fv)
        return (GuideSpot){fv, 1.0 - fu, 1, 3};
    return (GuideSpot){fu, 1.0 - fv, 2, 3};
}

/* The unscaled potential at fine cell (r, c); inf when unreachable. */
static inline __attribute__((always_inline)) double
guide_eval(const Guide *G, Py_ssize_t r, Py_ssize_t c)
{
    const int s = G->shift;
    const Py_ssize_t half = ((Py_ssize_t)1 << s) >> 1, mask = ((Py_ssize_t)1 << s) - 1;
    const Py_ssize_t q = (r + half) >> s, p = (c + half) >> s;
    const double *x = G->sq + 5 * (q * G->nqc + p);
    if (!(x[0] < INFINITY))
        return INFINITY;
    const GuideSpot t = G->spot[(((r + half) & mask) << s) | ((c + half) & mask)];
    const double p0 = x[t.i0], p1 = x[t.i1];
    return p0 + t.alpha * (p1 - p0) + t.beta * (2.0 * x[4] - p0 - p1);
}

static inline __attribute__((always_inline)) double
guide_h(const Guide *G, Py_ssize_t r, Py_ssize_t c, double octile)
{
    double v = GUIDE_KAPPA * (guide_eval(G, r, c) - G->ig);
    return v > octile ? v : octile; /* inf stays inf */
}

static inline double
guide_octile(double dr, double dc, double dm1)
{
    return dr > dc ? dr + dm1 * dc : dc + dm1 * dr;
}

/* Build the guide for a search to (gr, gc); returns 0, or -1 on memory
 * error. G->active is 0 when a square's centre interval came out empty
 * beyond rounding (the search then runs on the plain octile heuristic). */
static int
guide_build(Guide *G, const unsigned char *blk, const void *cost, int ckind, Py_ssize_t rows,
            Py_ssize_t cols, Py_ssize_t gr, Py_ssize_t gc, double diag, int shift)
{
    const Py_ssize_t B = (Py_ssize_t)1 << shift, half = B >> 1;
    const Py_ssize_t nqr = ((rows - 1 + half) >> shift) + 1, nqc = ((cols - 1 + half) >> shift) + 1;
    const Py_ssize_t nnr = nqr + 1, nnc = nqc + 1;
    const double dB = (double)B;
    G->active = 0;
    G->shift = shift;
    G->nqr = nqr;
    G->nqc = nqc;
    /* arena: a row of scratch, W, the padded lattice's 4 edge arrays and D,
     * the Dijkstra's heap and places (two int32 per node, in one double),
     * squares, spots */
    const Py_ssize_t npad = (nnr + 2) * (nnc + 2);
    const Py_ssize_t need = cols + nqr * nqc + 6 * npad + 5 * nqr * nqc +
                            B * B * (Py_ssize_t)(sizeof(GuideSpot) / sizeof(double));
    if (need > guide_cap) {
        free(guide_mem);
        guide_mem = (double *)malloc((size_t)need * sizeof(double));
        if (guide_mem == NULL) {
            guide_cap = 0;
            PyErr_NoMemory();
            return -1;
        }
        guide_cap = need;
    }
    double *scratch = guide_mem;
    double *W = scratch + cols;
    double *Dp = W + nqr * nqc; /* 4 edge arrays, then D, on the padded lattice */
    int32_t *heap = (int32_t *)(Dp + 5 * npad), *pos = heap + npad;
    double *sq = Dp + 6 * npad;
    GuideSpot *spot = (GuideSpot *)(sq + 5 * nqr * nqc);
    G->sq = sq;
    G->spot = spot;
    for (int ku = 0; ku < B; ku++)
        for (int kv = 0; kv < B; kv++)
            spot[(ku << shift) | kv] = guide_spot(ku, kv, shift);

    /* square weights: 1 + the cheapest free cell whose centre is within one
     * cell of the square, i.e. rows (q-1) B + B/2 - 1 .. q B + B/2 (and the
     * same for columns). Column-wise minima over a square row's B + 2 rows
     * first (elementwise: vectorised), then one pass along the row. */
    for (Py_ssize_t q = 0; q < nqr; q++) {
        Py_ssize_t r0 = (q - 1) * B + half - 1, r1 = q * B + half;
        r0 = r0 < 0 ? 0 : r0;
        r1 = r1 > rows - 1 ? rows - 1 : r1;
        double *wq = W + q * nqc;
        if (ckind == COST_F32) { /* min in float32: the same order as in double */
            float *t = (float *)scratch;
            for (Py_ssize_t c = 0; c < cols; c++)
                t[c] = INFINITY;
            for (Py_ssize_t r = r0; r <= r1; r++) {
                const unsigned char *b = blk + r * cols;
                const float *cr = (const float *)cost + r * cols;
                for (Py_ssize_t c = 0; c < cols; c++) {
                    const float x = cr[c], y = b[c] ? INFINITY : x;
                    t[c] = y < t[c] ? y : t[c];
                }
            }
            for (Py_ssize_t p = 0; p < nqc; p++) {
                Py_ssize_t c0 = (p - 1) * B + half - 1, c1 = p * B + half;
                c0 = c0 < 0 ? 0 : c0;
                c1 = c1 > cols - 1 ? cols - 1 : c1;
                float m = INFINITY;
                for (Py_ssize_t c = c0; c <= c1; c++)
                    m = t[c] < m ? t[c] : m;
                wq[p] = 1.0 + (double)m; /* inf stays inf */
            }
        }
        else if (ckind == COST_F64) {
            double *t = scratch;
            for (Py_ssize_t c = 0; c < cols; c++)
                t[c] = INFINITY;
            for (Py_ssize_t r = r0; r <= r1; r++) {
                const unsigned char *b = blk + r * cols;
                const double *cr = (const double *)cost + r * cols;
                for (Py_ssize_t c = 0; c < cols; c++) {
                    const double x = cr[c], y = b[c] ? INFINITY : x;
                    t[c] = y < t[c] ? y : t[c];
                }
            }
            for (Py_ssize_t p = 0; p < nqc; p++) {
                Py_ssize_t c0 = (p - 1) * B + half - 1, c1 = p * B + half;
                c0 = c0 < 0 ? 0 : c0;
                c1 = c1 > cols - 1 ? cols - 1 : c1;
                double m = INFINITY;
                for (Py_ssize_t c = c0; c <= c1; c++)
                    m = t[c] < m ? t[c] : m;
                wq[p] = 1.0 + m;
            }
        }
        else { /* no layer: 1 where the window has a free cell */
            unsigned char *t = (unsigned char *)scratch;
            memset(t, 1, (size_t)cols);
            for (Py_ssize_t r = r0; r <= r1; r++) {
                const unsigned char *b = blk + r * cols;
                for (Py_ssize_t c = 0; c < cols; c++)
                    t[c] &= b[c];
            }
            for (Py_ssize_t p = 0; p < nqc; p++) {
                Py_ssize_t c0 = (p - 1) * B + half - 1, c1 = p * B + half;
                c0 = c0 < 0 ? 0 : c0;
                c1 = c1 > cols - 1 ? cols - 1 : c1;
                wq[p] = memchr(t + c0, 0, (size_t)(c1 - c0 + 1)) ? 1.0 : INFINITY;
            }
        }
    }
#define GW(q, p) ((q) >= 0 && (q) < nqr && (p) >= 0 && (p) < nqc ? W[(q) * nqc + (p)] : INFINITY)

    /* lattice Dijkstra from the goal square's corners, on a copy of the
     * lattice with a ring of edgeless nodes around it (no bounds checks);
     * each node's edges to the right, down, down-right, down-left first */
    const Py_ssize_t pc = nnc + 2, pn = (nnr + 2) * pc;
    double *er = Dp, *ed = er + pn, *edr = ed + pn, *edl = edr + pn;
    for (Py_ssize_t u = 0; u < pn; u++) {
        Dp[4 * pn + u] = INFINITY;
        pos[u] = 0;
        er[u] = ed[u] = edr[u] = edl[u] = INFINITY;
    }
    double *D = Dp + 4 * pn;
    for (Py_ssize_t i = 0; i < nnr; i++)
        for (Py_ssize_t j = 0; j < nnc; j++) {
            const Py_ssize_t u = (i + 1) * pc + j + 1;
            double w1, w2;
            if (j + 1 < nnc) { /* along a lattice row: the squares above and below */
                w1 = GW(i - 1, j), w2 = GW(i, j);
                er[u] = dB * (w1 < w2 ? w1 : w2);
            }
            if (i + 1 < nnr) {
                w1 = GW(i, j - 1), w2 = GW(i, j);
                ed[u] = dB * (w1 < w2 ? w1 : w2);
                if (j + 1 < nnc)
                    edr[u] = diag * (dB * GW(i, j));
                if (j > 0)
                    edl[u] = diag * (dB * GW(i, j - 1));
            }
        }
    const double dm1 = diag - 1.0;
    const Py_ssize_t qg = (gr + half) >> shift, pg = (gc + half) >> shift;
    const double wg = W[qg * nqc + pg];
    Py_ssize_t hn = 0;
    for (Py_ssize_t i = qg; i <= qg + 1; i++)
        for (Py_ssize_t j = pg; j <= pg + 1; j++) {
            double yr = (double)(i * B - half) - 0.5, yc = (double)(j * B - half) - 0.5;
            double seed = wg * guide_octile(fabs(yr - (double)gr), fabs(yc - (double)gc), dm1);
            const Py_ssize_t u = (i + 1) * pc + j + 1;
            D[u] = seed;
            guide_sift_up(heap, pos, D, hn++, (int32_t)u);
        }
    while (hn > 0) {
        const Py_ssize_t u = guide_pop(heap, pos, D, &hn);
        const double du = D[u];
        const Py_ssize_t nb[8] = {u + 1, u - 1, u + pc, u - pc, u + pc + 1, u - pc - 1, u + pc - 1, u - pc + 1};
        const double w8[8] = {er[u], er[u - 1], ed[u], ed[u - pc], edr[u], edr[u - pc - 1], edl[u], edl[u - pc + 1]};
        for (int k = 0; k < 8; k++) {
            const Py_ssize_t v = nb[k];
            if (!(w8[k] < INFINITY) || pos[v] < 0)
                continue;
            const double nd = du + w8[k];
            if (nd < D[v]) {
                D[v] = nd;
                guide_sift_up(heap, pos, D, pos[v] > 0 ? pos[v] - 1 : hn++, (int32_t)v);
            }
        }
    }
#undef GW

    /* the squares: corners and the largest admissible centre */
    for (Py_ssize_t q = 0; q < nqr; q++)
        for (Py_ssize_t p = 0; p < nqc; p++) {
            double *x = sq + 5 * (q * nqc + p);
            const double a = D[(q + 1) * pc + p + 1], b = D[(q + 2) * pc + p + 1];
            const double c = D[(q + 1) * pc + p + 2], d = D[(q + 2) * pc + p + 2];
            const double w = W[q * nqc + p];
            if (!(w < INFINITY && a < INFINITY && b < INFINITY && c < INFINITY && d < INFINITY)) {
                x[0] = x[1] = x[2] = x[3] = x[4] = INFINITY;
                continue;
            }
            const double bw = dB * w;
            const double ends[4][2] = {{a, c}, {a, b}, {b, d}, {c, d}};
            double lo = -INFINITY, hi = INFINITY;
            for (int k = 0; k < 4; k++) {
                const double p0 = ends[k][0], p1 = ends[k][1];
                const double mid = 0.5 * (p0 + p1);
                double room = diag - fabs(p1 - p0) / bw;
                room = room < 1.0 ? room : 1.0;
                const double rad = 0.5 * bw * room;
                lo = mid - rad > lo ? mid - rad : lo;
                hi = mid + rad < hi ? mid + rad : hi;
            }
            if (lo > hi) {
                if (lo - hi > GUIDE_TOLERANCE * bw)
                    return 0; /* not a Lipschitz lattice: keep the plain heuristic */
                hi = 0.5 * (lo + hi);
            }
            x[0] = a;
            x[1] = b;
            x[2] = c;
            x[3] = d;
            x[4] = hi;
        }
    G->ig = guide_eval(G, gr, gc);
    G->active = 1;
    return 0;
}
