/* A plain C A* of companion.core.search's model, the benchmark's compiled peer.
 *
 * Written the way one would write it without tuning: arrays allocated and
 * initialised per call, a binary heap with lazy deletion, bounds checks in the
 * neighbour loop. Same model (8-connected, straight 1, diagonal `diag`, no
 * corner cutting, octile heuristic) and the same open-list order (f, then
 * larger g as float32, then lower index), so it expands the same cells and the benchmark
 * compares implementations, not tie-breaking luck.
 * Built by tools/bench_search.py with `gcc -O2 -shared -fPIC`, called via ctypes.
 */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>

typedef struct { double f, g; int idx; } Item;

static int less(const Item *a, const Item *b)
{
    if (a->f != b->f) return a->f < b->f;
    if ((float)a->g != (float)b->g) return (float)a->g > (float)b->g;
    return a->idx < b->idx;
}

static double octile(int r, int c, int gr, int gc, double diag)
{
    int dr = abs(r - gr), dc = abs(c - gc);
    return dr > dc ? dr + (diag - 1.0) * dc : dc + (diag - 1.0) * dr;
}

/* Returns the path cost (or -1 when unreachable); *expanded gets the closed
 * count; path (room for rows * cols ints) gets the cell indices goal to start
 * and *path_len their number. */
double ref_astar(const unsigned char *blocked, int rows, int cols, int start, int goal,
                 double diag, long long *expanded, int *path, int *path_len)
{
    int n = rows * cols;
    double *g = malloc(sizeof(double) * n);
    unsigned char *closed = calloc(n, 1);
    int *parent = malloc(sizeof(int) * n);
    int cap = 1024, len = 0;
    Item *heap = malloc(sizeof(Item) * cap);
    for (int i = 0; i < n; i++) g[i] = INFINITY;
    int gr = goal / cols, gc = goal % cols;
    static const int DR[8] = {-1, 1, 0, 0, -1, -1, 1, 1};
    static const int DC[8] = {0, 0, -1, 1, -1, 1, -1, 1};
    double result = -1.0;
    *expanded = 0;
    *path_len = 0;

    g[start] = 0.0;
    parent[start] = -1;
    heap[len++] = (Item){octile(start / cols, start % cols, gr, gc, diag), 0.0, start};
    while (len > 0) {
        Item top = heap[0];
        Item last = heap[--len];
        int i = 0;
        for (;;) { /* sift down */
            int c = 2 * i + 1;
            if (c >= len) break;
            if (c + 1 < len && less(&heap[c + 1], &heap[c])) c++;
            if (!less(&heap[c], &last)) break;
            heap[i] = heap[c];
            i = c;
        }
        if (len > 0) heap[i] = last;
        int cur = top.idx;
        if (closed[cur] || top.g != g[cur]) continue;
        closed[cur] = 1;
        (*expanded)++;
        if (cur == goal) {
            result = g[cur];
            int m = 0;
            for (int p = cur; p >= 0; p = parent[p]) path[m++] = p;
            *path_len = m;
            break;
        }
        int r = cur / cols, c = cur % cols;
        for (int k = 0; k < 8; k++) {
            int nr = r + DR[k], nc = c + DC[k];
            if (nr < 0 || nr >= rows || nc < 0 || nc >= cols) continue;
            int nb = nr * cols + nc;
            if (blocked[nb] || closed[nb]) continue;
            double step = 1.0;
            if (k >= 4) {
                if (blocked[r * cols + nc] || blocked[nr * cols + c]) continue;
                step = diag;
            }
            double ng = g[cur] + step;
            if (!(ng < g[nb])) continue;
            g[nb] = ng;
            parent[nb] = cur;
            if (len == cap) { cap *= 2; heap = realloc(heap, sizeof(Item) * cap); }
            Item it = {ng + octile(nr, nc, gr, gc, diag), ng, nb};
            int j = len++;
            while (j > 0) { /* sift up */
                int p = (j - 1) / 2;
                if (!less(&it, &heap[p])) break;
                heap[j] = heap[p];
                j = p;
            }
            heap[j] = it;
        }
    }
    free(g); free(closed); free(parent); free(heap);
    return result;
}
