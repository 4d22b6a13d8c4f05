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

/* a read-only float64 buffer of exactly n doubles, or NULL with an exception set */
static inline int get(PyObject *obj, Py_buffer *view, Py_ssize_t n, int writable, const char *name) {
    int flags = PyBUF_C_CONTIGUOUS | PyBUF_FORMAT | (writable ? PyBUF_WRITABLE : 0);
    if (PyObject_GetBuffer(obj, view, flags) < 0)
        return -1;
    if (view->itemsize != 8 || view->format == NULL || strcmp(view->format, "d") != 0 ||
        view->len != n * 8) {
        PyErr_Format(PyExc_ValueError, MODULE_NAME ": %s must be %zd contiguous float64 values",
                     name, n);
        PyBuffer_Release(view);
        return -1;
    }
    return 0;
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

static inline void release(Buffers *b) {
    for (int k = 0; k < b->got; k++)
        PyBuffer_Release(&b->v[k]);
}

#endif
