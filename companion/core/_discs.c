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
 * areas times their count.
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
    int64_t c0, c1; /* columns [c0, c1), clipped to the grid */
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

/* Sort a row's runs by first column: a row holds tens of runs, mostly in order. */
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
    Run *runs = NULL;
    Py_ssize_t *first = NULL, *fill = NULL;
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
    /* bucket the runs by row: count, prefix-sum, place */
    first = (Py_ssize_t *)calloc((size_t)rows + 1, sizeof(Py_ssize_t));
    if (first == NULL) {
        PyErr_NoMemory();
        goto done;
    }
    int64_t r0, r1;
    for (Py_ssize_t k = 0; k < n; k++)
        if (rows_of(centers, radii, k, rows, cols, &r0, &r1))
            for (int64_t row = r0; row <= r1; row++)
                first[row + 1]++;
    for (Py_ssize_t row = 0; row < rows; row++)
        first[row + 1] += first[row];
    runs = (Run *)malloc((size_t)(first[rows] > 0 ? first[rows] : 1) * sizeof(Run));
    fill = (Py_ssize_t *)malloc((size_t)rows * sizeof(Py_ssize_t));
    if (runs == NULL || fill == NULL) {
        PyErr_NoMemory();
        goto done;
    }
    memcpy(fill, first, (size_t)rows * sizeof(Py_ssize_t));
    for (Py_ssize_t k = 0; k < n; k++) {
        if (!rows_of(centers, radii, k, rows, cols, &r0, &r1))
            continue;
        const int64_t r = centers[2 * k], c = centers[2 * k + 1], rad = radii[k];
        for (int64_t row = r0; row <= r1; row++) {
            int64_t w = half_width(kind, rad, row - r);
            int64_t c0 = c - w, c1 = c + w + 1;
            runs[fill[row]++] = (Run){c0 < 0 ? 0 : c0, c1 > cols ? cols : c1}; /* may be empty */
        }
    }
    unsigned char *bools = (unsigned char *)ov.buf;
    float *floats = (float *)ov.buf;
    const float v = (float)value;
    for (Py_ssize_t row = 0; row < rows; row++) {
        Run *a = runs + first[row];
        const Py_ssize_t len = first[row + 1] - first[row];
        sort_runs(a, len);
        const Py_ssize_t base = row * cols;
        Py_ssize_t i = 0;
        while (i < len) {
            int64_t c0 = a[i].c0, c1 = a[i].c1;
            for (i++; i < len && a[i].c0 <= c1; i++)
                if (a[i].c1 > c1)
                    c1 = a[i].c1;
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
    free(runs);
    free(first);
    free(fill);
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
