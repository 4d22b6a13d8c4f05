/*
 * The two sequential passes of TOPP-RA (colift.topp.reachability), compiled.
 *
 * The same arithmetic as the pure-Python loops of colift/topp/passes.py, in the same order,
 * so both give bitwise the same profile (tests/test_native.py); built without
 * floating-point contraction (setup.py) for that reason. Only the Python C API and the
 * buffer protocol are used: no numpy headers are needed to build it.
 *
 * Rows gu u + gx x + g0 <= 0, each (N, m) row-major float64, at each grid point. Each
 * is split as colift.topp.rows._lines splits it: a zero-inertia row (|gu| <= ztol
 * (|gx| + |g0| + 1)) bounds x alone, any other bounds u by the line p + q x with
 * p = -g0/gu, q = -gx/gu, from below (gu < 0) or above (gu > 0); a line whose p is not
 * finite is inactive. h2[i] = 1 / (2 delta_i), delta[i] = s[i+1] - s[i].
 */
#define MODULE_NAME "_passes"
#include "_buffers.h"
#include <math.h>

enum { ZERO = 0, UPPER = 1, LOWER = 2, NONE = 3 };

static inline int line_of(double gu, double gx, double g0, double ztol, double *p, double *q) {
    const double scale = fabs(gx) + fabs(g0) + 1.0;
    if (fabs(gu) <= ztol * scale)
        return ZERO;
    *p = -g0 / gu;
    *q = -gx / gu;
    if (!isfinite(*p))
        return NONE;
    return gu > 0.0 ? UPPER : (gu < 0.0 ? LOWER : NONE);
}

static double tol_of(double v) {
    double a = fabs(v);
    return 1e-9 * (a > 1.0 ? a : 1.0);
}

/*
 * backward(N, m, gu, gx, g0, ztol, h2, xmin, xmax, x_end, K_lo, K_hi) -> i or -1
 *
 * Fills K_lo[i], K_hi[i] from i = N - 2 down (K_lo[N-1] = K_hi[N-1] = x_end on entry is
 * the caller's); returns the stage where controllability was lost, or -1.
 */
static PyObject *backward(PyObject *self, PyObject *args) {
    (void)self;
    PyObject *o[8];
    double x_end, ztol;
    Py_ssize_t N, m;
    if (!PyArg_ParseTuple(args, "nnOOOdOOOdOO", &N, &m, &o[0], &o[1], &o[2], &ztol, &o[3],
                          &o[4], &o[5], &x_end, &o[6], &o[7]))
        return NULL;
    if (!sizes_ok(N, m))
        return NULL;
    const char *names[8] = {"gu", "gx", "g0", "h2", "xmin", "xmax", "K_lo", "K_hi"};
    const Py_ssize_t sizes[8] = {N * m, N * m, N * m, N, N, N, N, N};
    Buffers b;
    if (get_all(&b, o, sizes, names, 8, 6) < 0) {
        release(&b);
        return NULL;
    }
    const double *gu = b.v[0].buf, *gx = b.v[1].buf, *g0 = b.v[2].buf;
    const double *h2s = b.v[3].buf, *xmin = b.v[4].buf, *xmax = b.v[5].buf;
    double *Klo = b.v[6].buf, *Khi = b.v[7].buf;
    Py_ssize_t fail = -1;
    Py_BEGIN_ALLOW_THREADS
    double klo = x_end, khi = x_end;
    for (Py_ssize_t i = N - 2; i >= 0; i--) {
        const double h2 = h2s[i];
        double hi = xmax[i], lo = xmin[i], p = 0.0, q = 0.0;
        int dead = 0;
        for (Py_ssize_t j = i * m; j < (i + 1) * m; j++) {
            const int kind = line_of(gu[j], gx[j], g0[j], ztol, &p, &q);
            if (kind == LOWER) { /* with x_{i+1} <= khi */
                const double a1 = q + h2;
                if (a1 != 0.0) {
                    const double c = h2 / a1, d = -p / a1, val = c * khi + d;
                    if (a1 > 0.0) {
                        if (val < hi) hi = val;
                    } else if (val > lo) {
                        lo = val;
                    }
                } else if (khi * h2 - p < 0.0) {
                    dead = 1;
                }
            } else if (kind == UPPER) { /* with x_{i+1} >= klo */
                const double a2 = -h2 - q;
                if (a2 != 0.0) {
                    const double c = -h2 / a2, d = p / a2, val = c * klo + d;
                    if (a2 > 0.0) {
                        if (val < hi) hi = val;
                    } else if (val > lo) {
                        lo = val;
                    }
                } else if (p - klo * h2 < 0.0) {
                    dead = 1;
                }
            }
        }
        if (dead) {
            lo = 1.0;
            hi = 0.0;
        }
        if (lo > hi + tol_of(hi)) {
            fail = i;
            break;
        }
        if (lo > hi) lo = hi;
        klo = lo > 0.0 ? lo : 0.0;
        khi = hi;
        Klo[i] = klo;
        Khi[i] = khi;
    }
    Py_END_ALLOW_THREADS
    release(&b);
    return PyLong_FromSsize_t(fail);
}

/*
 * forward(N, m, gu, gx, g0, ztol, h2, delta, K_lo, K_hi, x0, x, u) -> None
 *
 * The greedy pass from x[0] = x0: the largest s-ddot at each stage that keeps
 * x_{i+1} in [K_lo, K_hi] (K_lo >= 0 here).
 */
static PyObject *forward(PyObject *self, PyObject *args) {
    (void)self;
    PyObject *o[9];
    double x0, ztol;
    Py_ssize_t N, m;
    if (!PyArg_ParseTuple(args, "nnOOOdOOOOdOO", &N, &m, &o[0], &o[1], &o[2], &ztol, &o[3],
                          &o[4], &o[5], &o[6], &x0, &o[7], &o[8]))
        return NULL;
    if (!sizes_ok(N, m))
        return NULL;
    const char *names[9] = {"gu", "gx", "g0", "h2", "delta", "K_lo", "K_hi", "x", "u"};
    const Py_ssize_t sizes[9] = {N * m, N * m, N * m, N, N - 1, N, N, N, N - 1};
    Buffers b;
    if (get_all(&b, o, sizes, names, 9, 7) < 0) {
        release(&b);
        return NULL;
    }
    const double *gu = b.v[0].buf, *gx = b.v[1].buf, *g0 = b.v[2].buf;
    const double *h2s = b.v[3].buf, *delta = b.v[4].buf, *Kl = b.v[5].buf, *Kh = b.v[6].buf;
    double *x = b.v[7].buf, *u = b.v[8].buf;
    double xi = x0, p = 0.0, q = 0.0;
    Py_BEGIN_ALLOW_THREADS
    x[0] = xi;
    for (Py_ssize_t i = 0; i + 1 < N; i++) {
        const double h2 = h2s[i];
        double u_hi = (Kh[i + 1] - xi) * h2, u_lo = (Kl[i + 1] - xi) * h2;
        for (Py_ssize_t j = i * m; j < (i + 1) * m; j++) {
            const int kind = line_of(gu[j], gx[j], g0[j], ztol, &p, &q);
            if (kind == UPPER) {
                const double val = q * xi + p;
                if (val < u_hi) u_hi = val;
            } else if (kind == LOWER) {
                const double val = q * xi + p;
                if (val > u_lo) u_lo = val;
            }
        }
        const double ui = u_hi >= u_lo ? u_hi : u_lo;
        double xn = xi + 2.0 * delta[i] * ui;
        if (Kl[i + 1] > xn) xn = Kl[i + 1];
        if (0.0 > xn) xn = 0.0;
        if (xn > Kh[i + 1]) xn = Kh[i + 1];
        u[i] = (xn - xi) * h2;
        x[i + 1] = xn;
        xi = xn;
    }
    Py_END_ALLOW_THREADS
    release(&b);
    Py_RETURN_NONE;
}

/* phi(x) = min(upper lines) - max(lower lines) at one point, and its active slope */
static double gap(const double *gu, const double *gx, const double *g0, Py_ssize_t m,
                  double ztol, double x, double *slope) {
    double U = INFINITY, L = -INFINITY, su = 0.0, sl = 0.0, p = 0.0, q = 0.0;
    int first_u = 1, first_l = 1;
    for (Py_ssize_t j = 0; j < m; j++) {
        const int kind = line_of(gu[j], gx[j], g0[j], ztol, &p, &q);
        if (kind == UPPER) {
            const double val = p + q * x;
            if (first_u || val < U) {
                U = val;
                su = q;
                first_u = 0;
            }
        } else if (kind == LOWER) {
            const double val = p + q * x;
            if (first_l || val > L) {
                L = val;
                sl = q;
                first_l = 0;
            }
        }
    }
    *slope = su - sl;
    const double phi = U - L;
    return isnan(phi) ? INFINITY : phi;
}

/* Newton from x on the concave phi towards its outermost root; NAN if none */
static double newton(const double *gu, const double *gx, const double *g0, Py_ssize_t m,
                     double ztol, double x, double direction, int max_iter, int *stuck) {
    for (int it = 0; it < max_iter; it++) {
        double slope;
        const double phi = gap(gu, gx, g0, m, ztol, x, &slope);
        const double tol = 1e-12 * (1.0 + fabs(x) * fabs(slope));
        if (!(phi < -tol))
            return x;
        if (slope * direction <= 0.0)
            return NAN;
        x = x - phi / slope;
    }
    *stuck = 1;
    return x;
}

/*
 * interval(N, m, gu, gx, g0, ztol, x_cap, lower, xmin, xmax) -> bool (terminated)
 *
 * colift.topp.interval.x_interval at each point: the admissible x = s-dot^2 in
 * [lo0, hi0] (the zero-inertia rows' bounds, x >= 0, x <= x_cap), exact; xmin = inf and
 * xmax = 0 where none is admissible. With lower = 0 xmin is lo0 only.
 */
static PyObject *interval(PyObject *self, PyObject *args) {
    (void)self;
    PyObject *o[5];
    double ztol, x_cap;
    int lower, max_iter;
    Py_ssize_t N, m;
    if (!PyArg_ParseTuple(args, "nnOOOddpiOO", &N, &m, &o[0], &o[1], &o[2], &ztol, &x_cap,
                          &lower, &max_iter, &o[3], &o[4]))
        return NULL;
    if (!sizes_ok(N, m))
        return NULL;
    const char *names[5] = {"gu", "gx", "g0", "xmin", "xmax"};
    const Py_ssize_t sizes[5] = {N * m, N * m, N * m, N, N};
    Buffers b;
    if (get_all(&b, o, sizes, names, 5, 3) < 0) {
        release(&b);
        return NULL;
    }
    const double *gu = b.v[0].buf, *gx = b.v[1].buf, *g0 = b.v[2].buf;
    double *xmin = b.v[3].buf, *xmax = b.v[4].buf;
    int stuck = 0;
    Py_BEGIN_ALLOW_THREADS
    for (Py_ssize_t i = 0; i < N; i++) {
        const double *GU = gu + i * m, *GX = gx + i * m, *G0 = g0 + i * m;
        double lo0 = 0.0, hi0 = INFINITY, p, q;
        for (Py_ssize_t j = 0; j < m; j++) {
            if (line_of(GU[j], GX[j], G0[j], ztol, &p, &q) != ZERO)
                continue;
            /* gx x <= -g0 */
            const double alpha = GX[j], beta = -G0[j];
            if (alpha > 0.0) {
                const double r = beta / alpha;
                if (!isnan(r) && r < hi0) hi0 = r;
            } else if (alpha < 0.0) {
                const double r = beta / alpha;
                if (!isnan(r) && r > lo0) lo0 = r;
            } else if (beta < 0.0) {
                lo0 = INFINITY;
            }
        }
        if (x_cap < hi0) hi0 = x_cap;
        double hi = NAN, lo = NAN;
        if (!(lo0 > hi0)) {
            hi = newton(GU, GX, G0, m, ztol, hi0, -1.0, max_iter, &stuck);
            lo = lower ? newton(GU, GX, G0, m, ztol, lo0, 1.0, max_iter, &stuck) : lo0;
        }
        if (isnan(hi) || isnan(lo)) {
            hi = 0.0;
            lo = INFINITY;
        }
        xmin[i] = lo;
        xmax[i] = hi;
    }
    Py_END_ALLOW_THREADS
    release(&b);
    return PyBool_FromLong(!stuck);
}

/*
 * bounds_at(N, m, gu, gx, g0, x, out) -> None
 *
 * colift.topp.rows.sddot_bounds_at at one x (N,): out (N, 2) = [s-ddot min, max] of the
 * rows gu u + gx x + g0 <= 0, the same arithmetic as numpy's: rhs = -(gx x + g0) and
 * rhs / gu for the rows with gu > 0 (upper) and gu < 0 (lower); a row without u
 * (gu == 0) whose rhs is below -1e-9 (1 + |g0|) empties the range (out = [inf, -inf]).
 * A NaN bound propagates, as numpy's min and max do.
 */
static PyObject *bounds_at(PyObject *self, PyObject *args) {
    (void)self;
    PyObject *o[5];
    Py_ssize_t N, m;
    if (!PyArg_ParseTuple(args, "nnOOOOO", &N, &m, &o[0], &o[1], &o[2], &o[3], &o[4]))
        return NULL;
    if (!sizes_ok(N, m))
        return NULL;
    const char *names[5] = {"gu", "gx", "g0", "x", "out"};
    const Py_ssize_t sizes[5] = {N * m, N * m, N * m, N, 2 * N};
    Buffers b;
    if (get_all(&b, o, sizes, names, 5, 4) < 0) {
        release(&b);
        return NULL;
    }
    const double *gu = b.v[0].buf, *gx = b.v[1].buf, *g0 = b.v[2].buf, *x = b.v[3].buf;
    double *out = b.v[4].buf;
    Py_BEGIN_ALLOW_THREADS
    for (Py_ssize_t i = 0; i < N; i++) {
        const double *GU = gu + i * m, *GX = gx + i * m, *G0 = g0 + i * m;
        const double xi = x[i];
        double lo = -INFINITY, hi = INFINITY;
        int bad = 0, lo_nan = 0, hi_nan = 0;
        for (Py_ssize_t j = 0; j < m; j++) {
            const double t = GX[j] * xi;
            const double rhs = -(t + G0[j]);
            const double a = GU[j];
            if (a > 0.0) {
                const double v = rhs / a;
                if (isnan(v))
                    hi_nan = 1;
                else if (v < hi)
                    hi = v;
            } else if (a < 0.0) {
                const double v = rhs / a;
                if (isnan(v))
                    lo_nan = 1;
                else if (v > lo)
                    lo = v;
            } else if (a == 0.0 && rhs < -1e-9 * (1.0 + fabs(G0[j]))) {
                bad = 1;
            }
        }
        out[2 * i] = bad ? INFINITY : (lo_nan ? NAN : lo);
        out[2 * i + 1] = bad ? -INFINITY : (hi_nan ? NAN : hi);
    }
    Py_END_ALLOW_THREADS
    release(&b);
    Py_RETURN_NONE;
}

/* the first i with n[i] outside [0, N), or -1 */
static Py_ssize_t first_bad_stage(const long long *n, Py_ssize_t t, Py_ssize_t N) {
    for (Py_ssize_t i = 0; i < t; i++)
        if (n[i] < 0 || n[i] >= N)
            return i;
    return -1;
}

/* the ValueError of a stage out of range (NULL, for the caller to return) */
static PyObject *bad_stage(Py_ssize_t i, Py_ssize_t N) {
    PyErr_Format(PyExc_ValueError, MODULE_NAME ": n[%zd] is not a stage of 0..%zd", i, N - 1);
    return NULL;
}

/*
 * envelope(P, g, N, t, coef, n, u, x, largest, out, which) -> None
 *
 * colift.topp.envelope._envelope: coef (P, 3, g, N) the members' coefficients of
 * (u, x, 1) per group and stage; at the points (u[i], x[i]) of stages n[i] (t,), out
 * (g, t) the largest (largest = 1) or smallest member's value a u + b x + c (formed in
 * that order, as numpy's), and which (g, t, int64) the first member that attains it.
 * A stage outside [0, N) is refused.
 */
static PyObject *envelope(PyObject *self, PyObject *args) {
    (void)self;
    PyObject *o[6];
    Py_ssize_t P, g, N, t;
    int largest;
    if (!PyArg_ParseTuple(args, "nnnnOOOOpOO", &P, &g, &N, &t, &o[0], &o[1], &o[2], &o[3],
                          &largest, &o[4], &o[5]))
        return NULL;
    if (P < 1 || g < 1 || !fits(g, 3) || !sizes_ok(N, 3 * g) || !sizes_ok(P, 3 * g * N) ||
        !sizes_ok(g, t)) {
        if (!PyErr_Occurred())
            PyErr_Format(PyExc_ValueError, MODULE_NAME ": bad sizes P = %zd, g = %zd", P, g);
        return NULL;
    }
    const Py_ssize_t sizes[6] = {P * 3 * g * N, t, t, t, g * t, g * t};
    const char *names[6] = {"coef", "n", "u", "x", "out", "which"};
    Buffers b;
    if (get_kinds(&b, o, sizes, names, "diddDI", 6) < 0) {
        release(&b);
        return NULL;
    }
    const double *coef = b.v[0].buf, *u = b.v[2].buf, *x = b.v[3].buf;
    const long long *n = b.v[1].buf;
    double *out = b.v[4].buf;
    long long *which = b.v[5].buf;
    const Py_ssize_t bad = first_bad_stage(n, t, N);
    if (bad < 0) {
        Py_BEGIN_ALLOW_THREADS
        const Py_ssize_t stride_c = g * N, stride_p = 3 * g * N;
        for (Py_ssize_t j = 0; j < g; j++) {
            double *oj = out + j * t;
            long long *wj = which + j * t;
            for (Py_ssize_t i = 0; i < t; i++) {
                const double *c = coef + j * N + n[i];
                double best = 0.0;
                long long arg = 0;
                for (Py_ssize_t p = 0; p < P; p++) {
                    const double *cp = c + p * stride_p;
                    double v = cp[0] * u[i];
                    v = v + cp[stride_c] * x[i];
                    v = v + cp[2 * stride_c];
                    if (p == 0 || (largest ? v > best : v < best)) {
                        best = v;
                        arg = p;
                    }
                }
                oj[i] = best;
                wj[i] = arg;
            }
        }
        Py_END_ALLOW_THREADS
    }
    release(&b);
    if (bad >= 0)
        return bad_stage(bad, N);
    Py_RETURN_NONE;
}

/*
 * cut_rows(P, g, N, F, t, lo, hi, nu_pos, nu_neg, st, c, pl, ph, out) -> None
 *
 * colift.topp.envelope.choice_rows: the rows (t, 3) of the exact conditions c[i] at
 * stages st[i] with the members pl[i, j] (lower bounds) and ph[i, j] (upper) of each
 * group j. lo, hi (P, 3, g, N) are the members' coefficients of (u, x, 1), nu_pos,
 * nu_neg (N, F, g) the facets' positive and negative parts. A facet (c < F) is
 * sum_j nu_pos lo + sum_j nu_neg hi, each sum from 0 in the order of j (numpy's
 * einsum's); a group's own condition (c = F + j) is lo_j - hi_j. Indices out of range
 * are refused.
 */
static PyObject *cut_rows(PyObject *self, PyObject *args) {
    (void)self;
    PyObject *o[9];
    Py_ssize_t P, g, N, F, t;
    if (!PyArg_ParseTuple(args, "nnnnnOOOOOOOOO", &P, &g, &N, &F, &t, &o[0], &o[1], &o[2],
                          &o[3], &o[4], &o[5], &o[6], &o[7], &o[8]))
        return NULL;
    if (P < 1 || g < 1 || F < 0 || t < 0 || !fits(g, 3) || !sizes_ok(N, 3 * g) ||
        !sizes_ok(P, 3 * g * N) || !fits(F, g) || !sizes_ok(N, F * g) ||
        (t > 0 && !sizes_ok(t, g))) {
        if (!PyErr_Occurred())
            PyErr_Format(PyExc_ValueError, MODULE_NAME ": bad sizes P = %zd, g = %zd", P, g);
        return NULL;
    }
    Buffers b;
    const Py_ssize_t sizes[9] = {P * 3 * g * N, P * 3 * g * N, N * F * g, N * F * g,
                                 t, t, t * g, t * g, 3 * t};
    const char *names[9] = {"lo", "hi", "nu_pos", "nu_neg", "st", "c", "pl", "ph", "out"};
    const int fail = get_kinds(&b, o, sizes, names, "ddddiiiiD", 9) < 0;
    Py_ssize_t bad = -1;
    if (!fail) {
        const double *lo = b.v[0].buf, *hi = b.v[1].buf, *np_ = b.v[2].buf, *nn = b.v[3].buf;
        const long long *st = b.v[4].buf, *c = b.v[5].buf, *pl = b.v[6].buf, *ph = b.v[7].buf;
        double *out = b.v[8].buf;
        for (Py_ssize_t i = 0; i < t && bad < 0; i++) {
            if (st[i] < 0 || st[i] >= N || c[i] < 0 || c[i] >= F + g)
                bad = i;
            for (Py_ssize_t j = 0; j < g && bad < 0; j++)
                if (pl[i * g + j] < 0 || pl[i * g + j] >= P || ph[i * g + j] < 0 ||
                    ph[i * g + j] >= P)
                    bad = i;
        }
        if (bad < 0) {
            Py_BEGIN_ALLOW_THREADS
            const Py_ssize_t sk = g * N, sp = 3 * g * N;
            for (Py_ssize_t i = 0; i < t; i++) {
                const Py_ssize_t s = st[i];
                const long long *PL = pl + i * g, *PH = ph + i * g;
                for (Py_ssize_t k = 0; k < 3; k++) {
                    double row;
                    if (c[i] < F) {
                        const double *a = np_ + (s * F + c[i]) * g, *b = nn + (s * F + c[i]) * g;
                        double up = 0.0, down = 0.0;
                        for (Py_ssize_t j = 0; j < g; j++)
                            up += a[j] * lo[PL[j] * sp + k * sk + j * N + s];
                        for (Py_ssize_t j = 0; j < g; j++)
                            down += b[j] * hi[PH[j] * sp + k * sk + j * N + s];
                        row = up + down;
                    } else {
                        const Py_ssize_t j = c[i] - F;
                        row = lo[PL[j] * sp + k * sk + j * N + s] - hi[PH[j] * sp + k * sk + j * N + s];
                    }
                    out[3 * i + k] = row;
                }
            }
            Py_END_ALLOW_THREADS
        }
    }
    release(&b);
    if (fail)
        return NULL;
    if (bad >= 0) {
        PyErr_Format(PyExc_ValueError, MODULE_NAME ": condition %zd names a stage, condition or "
                     "member out of range", bad);
        return NULL;
    }
    Py_RETURN_NONE;
}

/*
 * conditions(P, g, N, F, t, lo, hi, nu, n, u, x, value, scale, pl, ph) -> None
 *
 * colift.topp.envelope.exact_conditions at the points (u[i], x[i]) of stages n[i]: each
 * group's L_j (the largest member of lo) and H_j (the smallest of hi), as envelope()
 * forms them (lo, hi here (N, P, 3, g): a stage's coefficients side by side), with the members in pl, ph (g, t); value (t, F + g) the facets
 * sum_k nu[n, f, k] [L, H]_k (each sum from 0 in the order of k; numpy's product sums in its own order, so the facets
 * agree to round-off) and L_j - H_j; scale (t,) the terms' size
 * g (max_j |L_j| + max_j |H_j|). A stage outside [0, N) is refused.
 */
static PyObject *conditions(PyObject *self, PyObject *args) {
    (void)self;
    PyObject *o[10];
    Py_ssize_t P, g, N, F, t;
    if (!PyArg_ParseTuple(args, "nnnnnOOOOOOOOOO", &P, &g, &N, &F, &t, &o[0], &o[1], &o[2],
                          &o[3], &o[4], &o[5], &o[6], &o[7], &o[8], &o[9]))
        return NULL;
    if (P < 1 || g < 1 || g > 256 || F < 0 || t < 0 || !sizes_ok(N, 3 * g) ||
        !sizes_ok(P, 3 * g * N) || !fits(F, 2 * g) || !sizes_ok(N, 2 * F * g) ||
        (t > 0 && !sizes_ok(t, F + g))) {
        if (!PyErr_Occurred())
            PyErr_Format(PyExc_ValueError, MODULE_NAME ": bad sizes P = %zd, g = %zd", P, g);
        return NULL;
    }
    Buffers b;
    const Py_ssize_t sizes[10] = {P * 3 * g * N, P * 3 * g * N, N * F * 2 * g, t, t, t,
                                  t * (F + g), t, g * t, g * t};
    const char *names[10] = {"lo", "hi", "nu", "n", "u", "x", "value", "scale", "pl", "ph"};
    const int fail = get_kinds(&b, o, sizes, names, "dddiddDDII", 10) < 0;
    Py_ssize_t bad = -1;
    if (!fail) {
        const double *lo = b.v[0].buf, *hi = b.v[1].buf, *nu = b.v[2].buf;
        const double *u = b.v[4].buf, *x = b.v[5].buf;
        const long long *n = b.v[3].buf;
        double *value = b.v[6].buf, *scale = b.v[7].buf;
        long long *pl = b.v[8].buf, *ph = b.v[9].buf;
        bad = first_bad_stage(n, t, N);
        if (bad < 0) {
            Py_BEGIN_ALLOW_THREADS
            const Py_ssize_t sk = g, sp = 3 * g;
            double LH[512];
            for (Py_ssize_t i = 0; i < t; i++) {
                const Py_ssize_t s = n[i];
                const double ui = u[i], xi = x[i];
                const double *cl = lo + s * P * 3 * g, *ch = hi + s * P * 3 * g;
                double mL = 0.0, mH = 0.0;
                /* the first member of the largest (smallest) value, without branches:
                   the comparisons are as unpredictable as the payloads */
                for (Py_ssize_t j = 0; j < g; j++) {
                    double bl = (cl[j] * ui + cl[sk + j] * xi) + cl[2 * sk + j];
                    double bh = (ch[j] * ui + ch[sk + j] * xi) + ch[2 * sk + j];
                    long long al = 0, ah = 0;
                    for (Py_ssize_t p = 1; p < P; p++) {
                        const double *ql = cl + p * sp + j, *qh = ch + p * sp + j;
                        double wl = ql[0] * ui;
                        wl = wl + ql[sk] * xi;
                        wl = wl + ql[2 * sk];
                        double wh = qh[0] * ui;
                        wh = wh + qh[sk] * xi;
                        wh = wh + qh[2 * sk];
                        const int gl = wl > bl, gh = wh < bh;
                        bl = gl ? wl : bl;
                        al = gl ? p : al;
                        bh = gh ? wh : bh;
                        ah = gh ? p : ah;
                    }
                    LH[j] = bl;
                    LH[g + j] = bh;
                    pl[j * t + i] = al;
                    ph[j * t + i] = ah;
                    const double fl = fabs(bl), fh = fabs(bh);
                    mL = (j == 0 || fl > mL) ? fl : mL;
                    mH = (j == 0 || fh > mH) ? fh : mH;
                }
                double *vi = value + i * (F + g);
                const double *nf = nu + s * F * 2 * g;
                /* each facet's sum from 0 in the order of k; a facet reads k + 1 of the g
                   groups, each in one of its two parts: the zero terms (two thirds) are
                   skipped, which leaves every sum as it is (finite bounds) */
                for (Py_ssize_t f = 0; f < F; f++) {
                    const double *row = nf + f * 2 * g;
                    double acc = 0.0;
                    for (Py_ssize_t k = 0; k < 2 * g; k++)
                        if (row[k] != 0.0)
                            acc += row[k] * LH[k];
                    vi[f] = acc;
                }
                for (Py_ssize_t j = 0; j < g; j++)
                    vi[F + j] = LH[j] - LH[g + j];
                scale[i] = (double)g * (mL + mH);
            }
            Py_END_ALLOW_THREADS
        }
    }
    release(&b);
    if (fail)
        return NULL;
    if (bad >= 0)
        return bad_stage(bad, N);
    Py_RETURN_NONE;
}

/*
 * zoom(K, S, R, first, inner, last, tol, gain, step_min, out, top) -> None
 *
 * colift.planning.continuous._zoom_of_parts: the samples [first, inner..., last] (K, R),
 * (K, S, R), (K, R) of each interval and row; top (K, R) their largest, and out[k] = 1
 * where a row whose top exceeds (1 + tol/2)/2 has a parabola through three
 * neighbouring samples, concave with its vertex between the outer two, peaking above
 * both 1 + tol/2 and top + gain, or a step between neighbours above step_min with
 * top + step above 1 + tol/2: the same arithmetic as numpy's, the same decisions (a NaN
 * estimate or step, from infinite or huge samples, propagates as in np.maximum).
 */
static PyObject *zoom(PyObject *self, PyObject *args) {
    (void)self;
    PyObject *o[5];
    Py_ssize_t K, S, R;
    double tol, gain, step_min;
    if (!PyArg_ParseTuple(args, "nnnOOOdddOO", &K, &S, &R, &o[0], &o[1], &o[2], &tol, &gain,
                          &step_min, &o[3], &o[4]))
        return NULL;
    if (K < 0 || S < 0 || S > 64 || !fits(R, S + 2) || !sizes_ok(K > 0 ? K : 1, R * (S + 2))) {
        if (!PyErr_Occurred())
            PyErr_Format(PyExc_ValueError, MODULE_NAME ": bad sizes K = %zd, S = %zd", K, S);
        return NULL;
    }
    Buffers b;
    const Py_ssize_t sizes[5] = {K * R, K * S * R, K * R, K, K * R};
    const char *names[5] = {"first", "inner", "last", "out", "top"};
    const int fail = get_kinds(&b, o, sizes, names, "dddID", 5) < 0;
    if (!fail) {
        const double *first = b.v[0].buf, *inner = b.v[1].buf, *last = b.v[2].buf;
        long long *out = b.v[3].buf;
        double *top = b.v[4].buf;
        const double lim = 1.0 + tol / 2, cut = 0.5 * (1.0 + tol / 2);
        Py_BEGIN_ALLOW_THREADS
        double col[66];
        for (Py_ssize_t k = 0; k < K; k++) {
            long long flag = 0;
            for (Py_ssize_t r = 0; r < R; r++) {
                const Py_ssize_t at = k * R + r;
                double t = first[at] > last[at] ? first[at] : last[at];
                if (isnan(first[at]) || isnan(last[at]))
                    t = NAN;
                for (Py_ssize_t j = 0; j < S; j++) {
                    const double w = inner[(k * S + j) * R + r];
                    t = (isnan(t) || isnan(w)) ? NAN : (w > t ? w : t);
                }
                top[at] = t;
                if (flag || !(t > cut))
                    continue;
                col[0] = first[at];
                for (Py_ssize_t j = 0; j < S; j++)
                    col[j + 1] = inner[(k * S + j) * R + r];
                col[S + 1] = last[at];
                double est = -INFINITY, step = 0.0;
                for (Py_ssize_t j = 0; j + 2 < S + 2; j++) {
                    const double a = col[j], b = col[j + 1], c = col[j + 2];
                    const double curv = (a - 2.0 * b) + c;
                    const double off = (a - c) / (2.0 * curv);
                    const double d = c - a;
                    const double peak = b - (d * d) / (8.0 * curv);
                    /* np.maximum's: a NaN (inf or huge samples) propagates */
                    if (curv < 0 && fabs(off) <= 1.0)
                        est = (isnan(est) || isnan(peak)) ? NAN : (peak > est ? peak : est);
                }
                for (Py_ssize_t j = 0; j + 1 < S + 2; j++) {
                    const double d = fabs(col[j + 1] - col[j]);
                    step = (isnan(step) || isnan(d)) ? NAN : (d > step ? d : step);
                }
                if ((est > lim && est > t + gain) || (step > step_min && t + step > lim))
                    flag = 1;
            }
            out[k] = flag;
        }
        Py_END_ALLOW_THREADS
    }
    release(&b);
    if (fail)
        return NULL;
    Py_RETURN_NONE;
}

static PyMethodDef methods[] = {
    {"zoom", zoom, METH_VARARGS, "Intervals whose samples suggest a peak between them."},
    {"conditions", conditions, METH_VARARGS, "Exact conditions of a payload set at points."},
    {"cut_rows", cut_rows, METH_VARARGS, "Rows of exact conditions with chosen members."},
    {"bounds_at", bounds_at, METH_VARARGS, "Admissible s-ddot range at one s-dot^2 per point."},
    {"envelope", envelope, METH_VARARGS, "Largest or smallest member of each group at points."},
    {"backward", backward, METH_VARARGS, "TOPP-RA backward pass (controllable sets)."},
    {"forward", forward, METH_VARARGS, "TOPP-RA forward greedy pass."},
    {"interval", interval, METH_VARARGS, "Admissible s-dot^2 at each point (x_interval)."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT,
    "_passes",
    "The sequential passes of TOPP-RA and the exact MVC, compiled.",
    -1,
    methods,
    NULL,
    NULL,
    NULL,
    NULL,
};

PyMODINIT_FUNC PyInit__passes(void) { return PyModule_Create(&module); }
