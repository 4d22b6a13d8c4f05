/*
 * Kinematics of a serial chain of revolute joints, compiled (colift.robots.spatial.ik).
 *
 * The same quantities as the numpy functions of colift/spatial/ik.py that test the IK
 * seeds of many points at once (_batch_kinematics, _classical_acceleration and the
 * residual test of _seeded_batch), one point at a time instead of one joint at a time
 * over all points; they agree to round-off (tests/test_native.py), and Pinocchio is the
 * oracle of both (tests/test_spatial_ik.py). Only the Python C API and the buffer
 * protocol are used.
 *
 * The chain: n <= 6 joints from the root to the tool frame, each a 1-DoF revolute joint
 * about an axis of its own frame. Row k of `joints` (n, 14): the joint's placement in
 * its parent's frame (the previous joint's; the world for the first), R (3 x 3,
 * row-major) then p (3), the axis (0, 1, 2 = x, y, z) and the joint's index in q
 * (0 ... 5). `frame` (12): the tool frame's placement in the last joint's frame.
 * J (6 x 6, row-major, rows (v, omega)) is the tool frame's Jacobian at its origin in
 * world axes; a column whose joint is not on the chain is zero.
 */
#define MODULE_NAME "_chain"
#include "_buffers.h"
#include <math.h>
#include <stdio.h>

#define NQ 6

typedef struct {
    double R[9], p[3];
    int axis, iq;
} Joint;

static inline void mul33(const double *A, const double *B, double *C) {
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            C[3 * i + j] = A[3 * i] * B[j] + A[3 * i + 1] * B[3 + j] + A[3 * i + 2] * B[6 + j];
}

static inline void mul3v(const double *A, const double *v, double *out) {
    for (int i = 0; i < 3; i++)
        out[i] = A[3 * i] * v[0] + A[3 * i + 1] * v[1] + A[3 * i + 2] * v[2];
}

static inline void cross(const double *a, const double *b, double *out) {
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
}

/* the tool frame's rotation Rt and origin pt at q, and each joint's axis z[k] and
 * origin o[k] in world */
static void fk(const Joint *jt, int n, const double *frame, const double *q, double *Rt,
               double *pt, double (*z)[3], double (*o)[3]) {
    double R[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, p[3] = {0, 0, 0}, Rpl[9], t[3];
    for (int k = 0; k < n; k++) {
        mul33(R, jt[k].R, Rpl);
        mul3v(R, jt[k].p, t);
        const int ax = jt[k].axis, a = (ax + 1) % 3, b = (ax + 2) % 3;
        const double c = cos(q[jt[k].iq]), s = sin(q[jt[k].iq]);
        for (int i = 0; i < 3; i++) {
            o[k][i] = p[i] + t[i];
            z[k][i] = Rpl[3 * i + ax];
            /* Rpl Rot_axis(q): the axis column stays, the other two turn by q */
            R[3 * i + ax] = Rpl[3 * i + ax];
            R[3 * i + a] = c * Rpl[3 * i + a] + s * Rpl[3 * i + b];
            R[3 * i + b] = c * Rpl[3 * i + b] - s * Rpl[3 * i + a];
            p[i] = o[k][i];
        }
    }
    mul33(R, frame, Rt);
    mul3v(R, frame + 9, t);
    for (int i = 0; i < 3; i++)
        pt[i] = p[i] + t[i];
}

/* LU factorisation with partial pivoting of a 6 x 6 row-major A in place (LAPACK's
 * dgetrf's choice of pivots); 1 if a pivot is exactly zero (numpy's solve raises then) */
static int lu6(double *A, int *piv) {
    for (int k = 0; k < NQ; k++) {
        int p = k;
        for (int i = k + 1; i < NQ; i++)
            if (fabs(A[NQ * i + k]) > fabs(A[NQ * p + k]))
                p = i;
        piv[k] = p;
        if (A[NQ * p + k] == 0.0)
            return 1;
        if (p != k)
            for (int j = 0; j < NQ; j++) {
                const double tmp = A[NQ * k + j];
                A[NQ * k + j] = A[NQ * p + j];
                A[NQ * p + j] = tmp;
            }
        for (int i = k + 1; i < NQ; i++) {
            const double l = A[NQ * i + k] / A[NQ * k + k];
            A[NQ * i + k] = l;
            for (int j = k + 1; j < NQ; j++)
                A[NQ * i + j] -= l * A[NQ * k + j];
        }
    }
    return 0;
}

/* x = A^-1 b from lu6's factors, in place */
static void solve6(const double *LU, const int *piv, double *x) {
    for (int k = 0; k < NQ; k++)
        if (piv[k] != k) {
            const double tmp = x[k];
            x[k] = x[piv[k]];
            x[piv[k]] = tmp;
        }
    for (int i = 1; i < NQ; i++)
        for (int j = 0; j < i; j++)
            x[i] -= LU[NQ * i + j] * x[j];
    for (int i = NQ - 1; i >= 0; i--) {
        for (int j = i + 1; j < NQ; j++)
            x[i] -= LU[NQ * i + j] * x[j];
        x[i] /= LU[NQ * i + i];
    }
}

/* J-dot q-dot of the tool origin (the classical acceleration at q-ddot = 0), rows
 * (linear, angular), for the axes z, origins o of fk and the rates qd */
static void classical_acceleration(const Joint *jt, int n, const double (*z)[3],
                                   const double (*o)[3], const double *pt, const double *qd,
                                   double *acc) {
    double w[3] = {0, 0, 0}, zd[NQ][3], vt[3] = {0, 0, 0}, r[3], c[3], vk[3] = {0, 0, 0};
    double prev[3] = {0, 0, 0}, c2[3];
    for (int k = 0; k < n; k++) { /* z-dot_k = omega_{k-1} x z_k; the tool's velocity */
        const double qk = qd[jt[k].iq];
        cross(w, z[k], zd[k]);
        for (int i = 0; i < 3; i++) {
            w[i] += z[k][i] * qk;
            r[i] = pt[i] - o[k][i];
        }
        cross(z[k], r, c);
        for (int i = 0; i < 3; i++)
            vt[i] += c[i] * qk;
    }
    for (int i = 0; i < 6; i++)
        acc[i] = 0.0;
    w[0] = w[1] = w[2] = 0.0;
    for (int k = 0; k < n; k++) {
        const double qk = qd[jt[k].iq];
        for (int i = 0; i < 3; i++)
            r[i] = o[k][i] - prev[i];
        cross(w, r, c); /* the velocity of joint k's origin */
        for (int i = 0; i < 3; i++) {
            vk[i] += c[i];
            r[i] = pt[i] - o[k][i];
        }
        cross(zd[k], r, c);
        for (int i = 0; i < 3; i++)
            r[i] = vt[i] - vk[i];
        cross(z[k], r, c2);
        for (int i = 0; i < 3; i++) {
            acc[i] += (c[i] + c2[i]) * qk;
            acc[3 + i] += zd[k][i] * qk;
            w[i] += z[k][i] * qk;
            prev[i] = o[k][i];
        }
    }
}

/* whether J^T J - shift I (J 6 x 6, row-major) has a Cholesky factor: positive
 * definite, every sigma(J)^2 > shift */
static int gram_ok(const double *J, double shift) {
    double G[NQ][NQ];
    for (int i = 0; i < NQ; i++)
        for (int j = 0; j <= i; j++) {
            double g = 0.0;
            for (int r = 0; r < NQ; r++)
                g += J[NQ * r + i] * J[NQ * r + j];
            G[i][j] = g;
        }
    for (int i = 0; i < NQ; i++)
        G[i][i] -= shift;
    for (int j = 0; j < NQ; j++) { /* G = L L^T, the lower triangle in place */
        double d = G[j][j];
        for (int k = 0; k < j; k++)
            d -= G[j][k] * G[j][k];
        if (!(d > 0.0))
            return 0;
        d = sqrt(d);
        G[j][j] = d;
        for (int i = j + 1; i < NQ; i++) {
            double e = G[i][j];
            for (int k = 0; k < j; k++)
                e -= G[i][k] * G[j][k];
            G[i][j] = e / d;
        }
    }
    return 1;
}

/* the chain's joints from the (n, 14) rows; 0, or -1 with ValueError */
static int read_joints(const double *rows, Py_ssize_t n, Joint *jt) {
    for (Py_ssize_t k = 0; k < n; k++) {
        const double *row = rows + 14 * k;
        const double ax = row[12], iq = row[13];
        if (!(ax == 0.0 || ax == 1.0 || ax == 2.0) || !(iq >= 0.0 && iq < NQ) ||
            iq != (double)(int)iq) {
            char msg[160]; /* PyErr_Format has no %g */
            snprintf(msg, sizeof msg,
                     "_chain: joint %zd has axis %g and index %g (want 0, 1 or 2 and 0 ... 5)",
                     k, ax, iq);
            PyErr_SetString(PyExc_ValueError, msg);
            return -1;
        }
        for (int i = 0; i < 9; i++)
            jt[k].R[i] = row[i];
        for (int i = 0; i < 3; i++)
            jt[k].p[i] = row[9 + i];
        jt[k].axis = (int)ax;
        jt[k].iq = (int)iq;
    }
    return 0;
}

/*
 * seeded(M, n, joints, frame, q, Rd, pd, dX, ddX, tol2, trace_min, shift,
 *        status, J, dq, ddq) -> (number of converged points, all_gram_ok)
 *
 * At each of M points: the forward kinematics of the seed q (M, 6), J, and the residual
 * |(R^T (p_d - p), vee(R^T R_d))|^2 against the target pose Rd (M, 3, 3), pd (M, 3).
 * Converged: residual below tol2 and trace(R^T R_d) above trace_min; then
 * q' = J^-1 X' and q'' = J^-1 (X'' - J-dot q') for X' = dX, X'' = ddX (M, 6).
 * status[k] = 0 (not converged; dq, ddq NaN), 1 (converged), 2 (converged, J exactly
 * singular; dq, ddq NaN). J is filled at every point; all_gram_ok: whether every
 * J^T J - shift I is positive definite (gram's test at every point).
 */
static PyObject *seeded(PyObject *self, PyObject *args) {
    (void)self;
    PyObject *o[11];
    Py_ssize_t M, n;
    double tol2, trace_min, shift;
    if (!PyArg_ParseTuple(args, "nnOOOOOOOdddOOOO", &M, &n, &o[0], &o[1], &o[2], &o[3], &o[4],
                          &o[5], &o[6], &tol2, &trace_min, &shift, &o[7], &o[8], &o[9], &o[10]))
        return NULL;
    if (!sizes_ok(M, 36))
        return NULL;
    if (n < 1 || n > NQ) {
        PyErr_Format(PyExc_ValueError, "_chain: n = %zd joints (want 1 ... 6)", n);
        return NULL;
    }
    const char *names[11] = {"joints", "frame", "q",      "Rd", "pd", "dX",
                             "ddX",    "status", "J",     "dq", "ddq"};
    const Py_ssize_t sizes[11] = {14 * n, 12, 6 * M, 9 * M, 3 * M, 6 * M,
                                  6 * M,  M,  36 * M, 6 * M, 6 * M};
    Buffers b;
    Joint jt[NQ];
    if (get_all(&b, o, sizes, names, 11, 7) < 0 || read_joints(b.v[0].buf, n, jt) < 0) {
        release(&b);
        return NULL;
    }
    const double *frame = b.v[1].buf, *q = b.v[2].buf, *Rd = b.v[3].buf, *pd = b.v[4].buf;
    const double *dX = b.v[5].buf, *ddX = b.v[6].buf;
    double *status = b.v[7].buf, *Jout = b.v[8].buf, *dq = b.v[9].buf, *ddq = b.v[10].buf;
    Py_ssize_t converged = 0;
    int all_ok = 1;
    Py_BEGIN_ALLOW_THREADS
    for (Py_ssize_t m = 0; m < M; m++) {
        double R[9], p[3], z[NQ][3], og[NQ][3], r[3], c[3];
        const double *qm = q + 6 * m, *Rm = Rd + 9 * m, *pm = pd + 3 * m;
        double *J = Jout + 36 * m, *v = dq + 6 * m, *a = ddq + 6 * m;
        fk(jt, (int)n, frame, qm, R, p, z, og);
        for (int i = 0; i < 36; i++)
            J[i] = 0.0;
        for (int k = 0; k < n; k++) {
            for (int i = 0; i < 3; i++)
                r[i] = p[i] - og[k][i];
            cross(z[k], r, c);
            for (int i = 0; i < 3; i++) {
                J[NQ * i + jt[k].iq] = c[i];
                J[NQ * (3 + i) + jt[k].iq] = z[k][i];
            }
        }
        /* (R^T R_d)_ij = col_i(R) . col_j(R_d) */
        double cd[3][3], trace = 0.0, res2 = 0.0;
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++)
                cd[i][j] = R[i] * Rm[j] + R[3 + i] * Rm[3 + j] + R[6 + i] * Rm[6 + j];
        trace = cd[0][0] + cd[1][1] + cd[2][2];
        const double w[3] = {0.5 * (cd[2][1] - cd[1][2]), 0.5 * (cd[0][2] - cd[2][0]),
                             0.5 * (cd[1][0] - cd[0][1])};
        for (int i = 0; i < 3; i++) {
            const double e = R[i] * (pm[0] - p[0]) + R[3 + i] * (pm[1] - p[1]) +
                             R[6 + i] * (pm[2] - p[2]);
            res2 += e * e + w[i] * w[i];
        }
        if (all_ok && !gram_ok(J, shift))
            all_ok = 0;
        double LU[36];
        int piv[NQ];
        for (int i = 0; i < 36; i++)
            LU[i] = J[i];
        if (!(res2 < tol2 && trace > trace_min)) {
            status[m] = 0.0;
        } else if (lu6(LU, piv)) {
            status[m] = 2.0;
        } else {
            double acc[6];
            for (int i = 0; i < 6; i++)
                v[i] = dX[6 * m + i];
            solve6(LU, piv, v);
            classical_acceleration(jt, (int)n, (const double (*)[3])z, (const double (*)[3])og,
                                   p, v, acc);
            for (int i = 0; i < 6; i++)
                a[i] = ddX[6 * m + i] - acc[i];
            solve6(LU, piv, a);
            status[m] = 1.0;
            converged++;
            continue;
        }
        for (int i = 0; i < 6; i++)
            v[i] = a[i] = NAN;
    }
    Py_END_ALLOW_THREADS
    release(&b);
    return Py_BuildValue("nO", converged, all_ok ? Py_True : Py_False);
}

/*
 * gram(M, J, shift) -> k or -1
 *
 * The first point k whose J^T J - shift I (J (M, 6, 6)) has no Cholesky factor (is not
 * positive definite: some sigma(J)^2 <= shift), or -1 if every one has.
 */
static PyObject *gram(PyObject *self, PyObject *args) {
    (void)self;
    PyObject *o[1];
    Py_ssize_t M;
    double shift;
    if (!PyArg_ParseTuple(args, "nOd", &M, &o[0], &shift))
        return NULL;
    if (!sizes_ok(M, 36))
        return NULL;
    const char *names[1] = {"J"};
    const Py_ssize_t sizes[1] = {36 * M};
    Buffers b;
    if (get_all(&b, o, sizes, names, 1, 1) < 0) {
        release(&b);
        return NULL;
    }
    const double *Jall = b.v[0].buf;
    Py_ssize_t fail = -1;
    Py_BEGIN_ALLOW_THREADS
    for (Py_ssize_t m = 0; m < M; m++)
        if (!gram_ok(Jall + 36 * m, shift)) {
            fail = m;
            break;
        }
    Py_END_ALLOW_THREADS
    release(&b);
    return PyLong_FromSsize_t(fail);
}

static PyMethodDef methods[] = {
    {"seeded", seeded, METH_VARARGS, "Test IK seeds; J, q', q'' where they converged."},
    {"gram", gram, METH_VARARGS, "First point whose J^T J - shift I is not positive definite."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT,
    "_chain",
    "Kinematics of a serial chain of revolute joints, compiled.",
    -1,
    methods,
    NULL,
    NULL,
    NULL,
    NULL,
};

PyMODINIT_FUNC PyInit__chain(void) { return PyModule_Create(&module); }
