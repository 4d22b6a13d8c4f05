/*
 * The buffer helpers of colift's compiled modules (_passes.c, _chain.c): float64
 * arguments as C-contiguous buffers of an exact length, through the buffer protocol
 * only (no numpy headers). Define MODULE_NAME (a string) before including this file.
 */
#ifndef COLIFT_BUFFERS_H
#define COLIFT_BUFFERS_H
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <string.h>

/* a C-contiguous buffer of exactly n float64 values (index = 0) or int64 values (index =
   1: numpy's intp on 64-bit platforms, format "l" or "q"), writable if asked; 0, or -1
   with a ValueError set and nothing held */
static inline int get_typed(PyObject *obj, Py_buffer *view, Py_ssize_t n, int writable,
                            int index, const char *name) {
    int flags = PyBUF_C_CONTIGUOUS | PyBUF_FORMAT | (writable ? PyBUF_WRITABLE : 0);
    if (PyObject_GetBuffer(obj, view, flags) < 0)
        return -1;
    const char *f = view->format;
    const int typed = f != NULL && (index ? (strcmp(f, "l") == 0 || strcmp(f, "q") == 0)
                                          : strcmp(f, "d") == 0);
    if (view->itemsize != 8 || !typed || view->len != n * 8) {
        PyErr_Format(PyExc_ValueError, MODULE_NAME ": %s must be %zd contiguous %s values", name,
                     n, index ? "int64" : "float64");
        PyBuffer_Release(view);
        return -1;
    }
    return 0;
}

/* a float64 buffer of exactly n doubles (get_typed) */
static inline int get(PyObject *obj, Py_buffer *view, Py_ssize_t n, int writable, const char *name) {
    return get_typed(obj, view, n, writable, 0, name);
}

/* N >= 1 points and m >= 0 rows whose N * m doubles fit a Py_ssize_t, else ValueError */
static inline int sizes_ok(Py_ssize_t N, Py_ssize_t m) {
    if (N < 1 || m < 0 || N > PY_SSIZE_T_MAX / 8 || (m > 0 && N > PY_SSIZE_T_MAX / 8 / m)) {
        PyErr_Format(PyExc_ValueError, MODULE_NAME ": bad sizes N = %zd, m = %zd", N, m);
        return 0;
    }
    return 1;
}

/* whether a * b doubles (a, b >= 0) fit a Py_ssize_t, computed without forming a * b: a
   size that is a product of two arguments must be checked so before it is formed (a
   wrapped product would let a tiny buffer through) */
static inline int fits(Py_ssize_t a, Py_ssize_t b) {
    return a >= 0 && b >= 0 && (a == 0 || b <= PY_SSIZE_T_MAX / 8 / a);
}

/* the buffers of a call, inputs first: those from first_out on are written */
typedef struct {
    Py_buffer v[12];
    int got;
} Buffers;

static inline int get_all(Buffers *b, PyObject **o, const Py_ssize_t *sizes, const char **names,
                   int n, int first_out) {
    for (b->got = 0; b->got < n; b->got++)
        if (get(o[b->got], &b->v[b->got], sizes[b->got], b->got >= first_out,
                names[b->got]) < 0)
            return -1;
    return 0;
}

/* the n buffers of a call by kind: 'd' float64 read, 'D' float64 written, 'i' int64 read,
   'I' int64 written (kinds[k] for o[k]); 0, or -1 with an exception set (release(b)
   then frees those got) */
static inline int get_kinds(Buffers *b, PyObject **o, const Py_ssize_t *sizes,
                            const char **names, const char *kinds, int n) {
    for (b->got = 0; b->got < n; b->got++) {
        const char k = kinds[b->got];
        const int index = k == 'i' || k == 'I', writable = k == 'D' || k == 'I';
        if (get_typed(o[b->got], &b->v[b->got], sizes[b->got], writable, index,
                      names[b->got]) < 0)
            return -1;
    }
    return 0;
}

static inline void release(Buffers *b) {
    for (int k = 0; k < b->got; k++)
        PyBuffer_Release(&b->v[k]);
}

#endif
