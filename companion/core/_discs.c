/* Rasterising footprints (companion.core.inflation): the union of many
 * discs, diamonds or crosses, each given by a centre cell and a radius in
 * cells, written into a bool grid (set to 1) or a float32 grid (set to a
 * value).
 *
 * Every footprint is one run of columns per row offset (half-width
 * w(dr): cross n at dr = 0 else 0; diamond n - |dr|; disk isqrt(n^2 - dr^2),
 * exactly as inflation._half_widths), so the union is computed row by row:
 * the runs of every footprint crossing a row are sorted by their first
 * column, merged, and each merged run is written once. Overlapping animals
 * (a herd's swept discs overlap heavily) cost their outlines, not their
 * areas times their count. The sweep keeps the footprints crossing the
 * current row in the previous row's order, which changes little from one
 * row to the next, so the insertion sort has little to do.
 *
 * Inputs are trusted: companion.core.inflation validates them.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#define FP_CROSS 0
#define FP_DIAMOND 1
#define FP_DISK 2

typedef struct {
    int64_t c0, c1; /* this row's columns [c0, c1), clipped to the grid (may be empty) */
    Py_ssize_t k;   /* the footprint */
} Run;

/* floor(sqrt(x)) for 0 <= x < 2^62, exact. */
static int64_t
isqrt64(int64_t x)
{
    int64_t r = (int64_t)sqrt((double)x);
    while (r > 0 && r * r > x)
        r--;
    while ((r + 1) * (r + 1) <= x)
        r++;
    return r;
}

static int64_t
half_width(int kind, int64_t n, int64_t dr)
{
    int64_t a = dr < 0 ? -dr : dr;
    if (kind == FP_CROSS)
        return a == 0 ? n : 0;
    if (kind == FP_DIAMOND)
        return n - a;
    return isqrt64(n * n - a * a);
}

/* Sort runs by first column; they arrive mostly in order. */
static void
sort_runs(Run *a, Py_ssize_t n)
{
    for (Py_ssize_t i = 1; i < n; i++) {
        Run x = a[i];
        Py_ssize_t j = i;
        while (j > 0 && a[j - 1].c0 > x.c0) {
            a[j] = a[j - 1];
            j--;
        }
        a[j] = x;
    }
}

/* The on-grid row range [*r0, *r1] of footprint k; 0 when it misses the grid. */
static int
rows_of(const int64_t *centers, const int64_t *radii, Py_ssize_t k, Py_ssize_t rows, Py_ssize_t cols,
        int64_t *r0, int64_t *r1)
{
    int64_t r = centers[2 * k], c = centers[2 * k + 1], rad = radii[k];
    if (r + rad < 0 || r - rad >= rows || c + rad < 0 || c - rad >= cols)
        return 0;
    *r0 = r - rad < 0 ? 0 : r - rad;
    *r1 = r + rad >= rows ? rows - 1 : r + rad;
    return 1;
}

/* Footprints by first on-grid row, for the sweep to pick up in order. */
typedef struct {
    int64_t r0, r1;
    Py_ssize_t k;
} Span;

static int
by_first_row(const void *pa, const void *pb)
{
    const Span *a = (const Span *)pa, *b = (const Span *)pb;
    if (a->r0 != b->r0)
        return a->r0 < b->r0 ? -1 : 1;
    return a->k < b->k ? -1 : a->k > b->k;
}

PyDoc_STRVAR(paint_doc,
"paint(out, rows, cols, centers, radii, footprint, value) -> None\n\n"
"out: C-contiguous bool (value ignored: cells set to True) or float32 (cells\n"
"set to value) array of rows x cols. centers: int64 (N, 2) (row, col), may lie\n"
"off the grid; radii: int64 (N,) >= 0; footprint 0 cross, 1 diamond, 2 disk.");

static PyObject *
py_paint(PyObject *self, PyObject *args)
{
    PyObject *out_obj, *centers_obj, *radii_obj;
    Py_ssize_t rows, cols;
    int kind;
    double value;
    if (!PyArg_ParseTuple(args, "OnnOOid", &out_obj, &rows, &cols, &centers_obj, &radii_obj, &kind,
                          &value))
        return NULL;
    Py_buffer ov, cv, rv;
    if (PyObject_GetBuffer(out_obj, &ov, PyBUF_C_CONTIGUOUS | PyBUF_FORMAT | PyBUF_WRITABLE) < 0)
        return NULL;
    if (PyObject_GetBuffer(centers_obj, &cv, PyBUF_C_CONTIGUOUS) < 0) {
        PyBuffer_Release(&ov);
        return NULL;
    }
    if (PyObject_GetBuffer(radii_obj, &rv, PyBUF_C_CONTIGUOUS) < 0) {
        PyBuffer_Release(&cv);
        PyBuffer_Release(&ov);
        return NULL;
    }
    PyObject *result = NULL;
    Span *spans = NULL;
    Run *active = NULL;
    const char *fmt = ov.format ? ov.format : "B";
    const int is_float = fmt[0] == 'f' && ov.itemsize == 4;
    const int is_bool = (fmt[0] == '?' || fmt[0] == 'B' || fmt[0] == 'b') && ov.itemsize == 1;
    const Py_ssize_t n = rv.len / (Py_ssize_t)sizeof(int64_t);
    if ((!is_float && !is_bool) || ov.len != rows * cols * ov.itemsize ||
        cv.len != 2 * n * (Py_ssize_t)sizeof(int64_t)) {
        PyErr_SetString(PyExc_ValueError, "paint: bad buffer shapes or dtypes");
        goto done;
    }
    const int64_t *centers = (const int64_t *)cv.buf;
    const int64_t *radii = (const int64_t *)rv.buf;
    spans = (Span *)malloc((size_t)(n > 0 ? n : 1) * sizeof(Span));
    active = (Run *)malloc((size_t)(n > 0 ? n : 1) * sizeof(Run));
    if (spans == NULL || active == NULL) {
        PyErr_NoMemory();
        goto done;
    }
    Py_ssize_t ns = 0;
    for (Py_ssize_t k = 0; k < n; k++) {
        int64_t r0, r1;
        if (rows_of(centers, radii, k, rows, cols, &r0, &r1))
            spans[ns++] = (Span){r0, r1, k};
    }
    qsort(spans, (size_t)ns, sizeof(Span), by_first_row);
    unsigned char *bools = (unsigned char *)ov.buf;
    float *floats = (float *)ov.buf;
    const float v = (float)value;
    Py_ssize_t next = 0, len = 0;
    for (Py_ssize_t row = 0; row < rows && (next < ns || len > 0); row++) {
        /* drop the footprints that ended, keeping the order; take on those that start */
        Py_ssize_t kept = 0;
        for (Py_ssize_t i = 0; i < len; i++) {
            const Py_ssize_t k = active[i].k;
            if (centers[2 * k] + radii[k] >= row)
                active[kept++] = active[i];
        }
        len = kept;
        while (next < ns && spans[next].r0 == row)
            active[len++] = (Run){0, 0, spans[next++].k};
        if (len == 0) {
            if (next < ns)
                row = spans[next].r0 - 1; /* skip to the next footprint's first row */
            continue;
        }
        for (Py_ssize_t i = 0; i < len; i++) {
            const Py_ssize_t k = active[i].k;
            const int64_t c = centers[2 * k + 1];
            const int64_t w = half_width(kind, radii[k], row - centers[2 * k]);
            const int64_t c0 = c - w, c1 = c + w + 1;
            active[i].c0 = c0 < 0 ? 0 : c0;
            active[i].c1 = c1 > cols ? cols : c1;
        }
        sort_runs(active, len);
        const Py_ssize_t base = row * cols;
        Py_ssize_t i = 0;
        while (i < len) {
            int64_t c0 = active[i].c0, c1 = active[i].c1;
            for (i++; i < len && active[i].c0 <= c1; i++)
                if (active[i].c1 > c1)
                    c1 = active[i].c1;
            if (c0 >= c1)
                continue;
            if (is_bool)
                memset(bools + base + c0, 1, (size_t)(c1 - c0));
            else
                for (int64_t x = c0; x < c1; x++)
                    floats[base + x] = v;
        }
    }
    result = Py_None;
    Py_INCREF(result);
done:
    free(spans);
    free(active);
    PyBuffer_Release(&rv);
    PyBuffer_Release(&cv);
    PyBuffer_Release(&ov);
    return result;
}

static PyMethodDef methods[] = {
    {"paint", py_paint, METH_VARARGS, paint_doc},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "companion.core._discs",
    "Compiled footprint rasteriser for companion.core.inflation (inputs are validated there).", -1,
    methods,
};

PyMODINIT_FUNC
PyInit__discs(void)
{
    return PyModule_Create(&module);
}
