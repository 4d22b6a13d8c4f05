"""Exact stage rows where groups of rows share their η-coefficients, by cutting planes.

A set of payloads (issue 19) gives every joint one torque row per payload, and all of
them carry the same ``d_j η`` (``d_j = J_jᵀ B`` does not depend on the panel). So group
``j``'s rows hold for some ``η`` iff ``z_j = d_j η`` lies in ``[L_j, H_j]`` with
``L_j = max_p (lo_pj − y_pj)`` and ``H_j = min_p (hi_pj − y_pj)``, each affine in
``(u, x) = (s̈, ṡ²)`` per row. The zonotope facets ``ν`` of the groups' ``D``
(:func:`~colift.topp.eliminate.facet_normals`, as for one payload) then give the exact
projection: for ``μ = ±ν``, ``Σ_j max(μ_j, 0) L_j + min(μ_j, 0) H_j ≤ 0``, and
``L_j ≤ H_j``. Each is a maximum of affine rows, one per choice of a payload per group
(``P^(k+1)`` of them per facet), too many to list.

:class:`CutStages` keeps only the rows that bind: it plans on a subset (every facet with
the payloads that bind at rest), evaluates the exact conditions at each optimum the
planner uses (the MVC's top and bottom, the controllable sets' optima, the forward
pass's ``(s̈, ṡ²)``, the ``s̈`` range), adds the row of the payloads that are maximal
there wherever one is violated, and solves again. The subset's set contains the exact
one, so an optimum of it that satisfies the exact conditions is the exact optimum: the
same profile as every row listed, up to round-off.
"""

from __future__ import annotations

import logging
from collections.abc import Callable

import numpy as np

from .. import native
from .cut_store import CutStore, slots
from .groups import row_groups
from .interval import x_interval
from .profile import Profile
from .reachability import reachability
from .rows import Rows, sddot_bounds, sddot_bounds_at, with_rows_ahead
from .shared_rows import SharedRows, shared_rows

__all__ = [
    "CUT_RTOL",
    "MAX_ROUNDS",
    "CutStages",
    "SharedRows",
    "row_groups",
    "shared_rows",
]

log = logging.getLogger(__name__)

#: an exact condition counts as violated above this fraction of its terms' size
CUT_RTOL = 1e-11
#: cutting rounds per question before :class:`CutStages` hands it to its fallback
MAX_ROUNDS = 60
#: the most groups the compiled exact conditions take (their scratch row); more go
#: to numpy's
CONDITIONS_MAX_GROUPS = 256


def exact_conditions(
    sh: SharedRows,
    n: np.ndarray,
    u: np.ndarray,
    x: np.ndarray,
    backend: native.Backend | None = None,
) -> tuple[np.ndarray, np.ndarray, Callable[[np.ndarray, np.ndarray], Choice]]:
    """The exact conditions at the points ``(u, x)`` of stages ``n`` (t,). Returns their
    values (t, F + g; ``≤ 0`` where they hold: the facets, then ``L_j − H_j``), the size
    of their terms (t, 1), and a function of some of the points (positions ``i`` in the
    t) and conditions ``c`` giving the payloads maximal there (:data:`Choice`; their
    rows: :func:`choice_rows`).

    The members' bounds are evaluated with the points along the last axis, a member at
    a time (:attr:`SharedRows.by_member`: each product a long contiguous run), and the facets
    with the points of a stage side by side (``S`` slots: a stage is asked at most a
    few points at once), so each stage's normals are read once, not once per point (the
    same products, term by term, as point by point).

    Compiled (:mod:`colift.native`) a point at a time, up to
    :data:`CONDITIONS_MAX_GROUPS` groups: the same envelopes and members, the facets'
    sums in another order (equal to round-off)."""
    compiled = native.backend(backend, "exact_conditions") == "c"
    if compiled and n.size and sh.lo.shape[2] <= CONDITIONS_MAX_GROUPS:
        return _exact_compiled(sh, n, u, x)
    stages, at = np.unique(n, return_inverse=True)
    slot = slots(n)
    shape = (stages.size, int(slot.max(initial=-1)) + 1)
    lo, hi = sh.by_member
    L, pl_all = _envelope(lo, n, u, x, np.greater, backend)  # (g, t) each
    H, ph_all = _envelope(hi, n, u, x, np.less, backend)
    L, H = L.T, H.T  # (t, g)
    # the facets by one product per stage: the points of a stage side by side
    g = L.shape[1]
    LH = np.zeros((shape[0], 2 * g, shape[1]))
    LH[at, :, slot] = np.concatenate([L, H], 1)
    nu = sh.nu_both if stages.size == sh.N else sh.nu_both[stages]  # (all: no copy)
    facets = (nu @ LH)[at, :, slot]  # (t, F)
    value = np.concatenate([facets, L - H], 1)
    # the terms' size: ‖ν‖₁ ≤ √(k + 1) ≤ the number of groups, times the largest bound
    scale = (g * (np.abs(L).max(axis=1) + np.abs(H).max(axis=1)))[:, None]

    def choice(i: np.ndarray, c: np.ndarray) -> Choice:
        # the members that are maximal (minimal) there: the first of the largest
        # (smallest), as np.argmax (np.argmin) of the members' values would pick
        return n[i], c, pl_all[:, i].T, ph_all[:, i].T

    return value, scale, choice


def _exact_compiled(
    sh: SharedRows, n: np.ndarray, u: np.ndarray, x: np.ndarray
) -> tuple[np.ndarray, np.ndarray, Callable[[np.ndarray, np.ndarray], Choice]]:
    """:func:`exact_conditions` by ``colift._passes.conditions``."""
    lo, hi = sh.by_stage
    N, P, _, g = lo.shape
    F, t = sh.nu_both.shape[1], n.size
    value, scale = np.empty((t, F + g)), np.empty(t)
    low, high = np.empty((g, t), dtype=np.int64), np.empty((g, t), dtype=np.int64)
    n64 = np.ascontiguousarray(n, dtype=np.int64)
    native.kernels().conditions(
        P, g, N, F, t, lo, hi, native.f64(sh.nu_both), n64, native.f64(u), native.f64(x),
        value, scale, low, high,
    )

    def choice(i: np.ndarray, c: np.ndarray) -> Choice:
        return n[i], c, low[:, i].T, high[:, i].T

    return value, scale[:, None], choice


def _envelope(
    coef: np.ndarray,
    n: np.ndarray,
    u: np.ndarray,
    x: np.ndarray,
    beats: np.ufunc,
    backend: native.Backend | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """The largest (``beats = np.greater``) or smallest (``np.less``) member of each
    group at the points ``(u, x)`` of stages ``n`` (t,), (g, t), and which member it is
    (the first of equal ones, as ``np.argmax``/``np.argmin`` pick), (g, t): each
    member's ``a u + b x + c``, compiled (:mod:`colift.native`) or in numpy one member
    at a time (a few small arrays instead of one of every member); the same arithmetic,
    bitwise the same result."""
    P, _, g, N = coef.shape
    if native.backend(backend, "envelope") == "c" and n.size:
        t = n.size
        env, arg = np.empty((g, t)), np.empty((g, t), dtype=np.int64)
        n64 = np.ascontiguousarray(n, dtype=np.int64)
        largest = beats is np.greater
        native.kernels().envelope(
            P, g, N, t, native.f64(coef), n64, native.f64(u), native.f64(x), largest, env, arg
        )
        return env, arg
    out, which = np.empty(0), np.zeros(0, dtype=np.intp)
    for p in range(coef.shape[0]):
        a = coef[p].take(n, axis=2)
        v = a[0] * u
        v += a[1] * x
        v += a[2]
        if p == 0:
            out, which = v, np.zeros(v.shape, dtype=np.intp)
            continue
        new = beats(v, out)
        which[new] = p
        np.copyto(out, v, where=new)
    return out, which


#: exact conditions with a member chosen per group: stages ``st`` (t',), conditions
#: ``c`` (t',; the facets first, then the groups' ``L_j − H_j``), the members taken for
#: each group's ``L`` and ``H`` (t', g) each
Choice = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]


def choice_rows(
    sh: SharedRows, choice: Choice, backend: native.Backend | None = None
) -> np.ndarray:
    """The rows (t', 3; coefficients of ``(u, x, 1)``) of the exact conditions with the
    members of ``choice`` (:data:`Choice`). Whatever members are chosen, a row is implied
    by the exact conditions (each ``L_j`` is a maximum over the members, each ``H_j`` a
    minimum), so it is a valid cut of any :class:`SharedRows` of the same shape.
    Compiled (:mod:`colift.native`) or in numpy: the same sums in the same order."""
    st, c, pl, ph = choice
    F = sh.nu_pos.shape[1]
    if native.backend(backend, "choice_rows") == "c" and st.size:
        lo, hi = sh.by_member
        P, _, g, N = lo.shape
        out = np.empty((st.size, 3))
        i64 = [np.ascontiguousarray(a, dtype=np.int64) for a in (st, c, pl, ph)]
        nu = [native.f64(a) for a in (sh.nu_pos, sh.nu_neg)]
        native.kernels().cut_rows(P, g, N, F, st.size, lo, hi, *nu, *i64, out)
        return out
    # the members' coefficients once per run of conditions with the same stage and
    # members (a point's violated conditions come together), then one per condition
    if st.size:
        new = np.r_[True, (st[1:] != st[:-1]) | np.any(pl[1:] != pl[:-1], 1)]
        new[1:] |= np.any(ph[1:] != ph[:-1], 1)
        first = np.flatnonzero(new)
        run = np.cumsum(new) - 1
        cl, ch = (a[run] for a in _members(sh, st[first], pl[first], ph[first]))  # (t', g, 3)
    else:
        cl, ch = _members(sh, st, pl, ph)
    if F:
        f = np.minimum(c, F - 1)
        facet = np.einsum("tg,tgc->tc", sh.nu_pos[st, f], cl)
        facet += np.einsum("tg,tgc->tc", sh.nu_neg[st, f], ch)
    else:  # no facets (as many groups as η has coordinates): the groups' own rows only
        facet = np.zeros((st.size, 3))
    spread = np.flatnonzero(c >= F)  # the groups' own L_j − H_j ≤ 0
    if spread.size:
        j = c[spread] - F
        facet[spread] = cl[spread, j] - ch[spread, j]
    return facet


def _members(
    sh: SharedRows, st: np.ndarray, pl: np.ndarray, ph: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """The coefficients of ``(u, x, 1)`` of member ``pl`` (``ph``) of each group's lower
    (upper) bound at stages ``st`` (t,), (t, g, 3) each: ``sh.lo[:, st, j, pl[:, j]]``,
    read from :attr:`SharedRows.by_member` by flat index."""
    P, _, g, N = sh.by_member[0].shape
    out = []
    for coef, p in zip(sh.by_member, (pl, ph), strict=True):
        flat = coef.reshape(-1)
        at = (p * 3 * g + np.arange(g)[None, :]) * N + st[:, None]  # coefficient 0's
        got = np.empty(at.shape + (3,))
        for k in range(3):
            got[..., k] = flat.take(at + k * g * N)
        out.append(got)
    return out[0], out[1]


def _seed(sh: SharedRows) -> np.ndarray:
    """Every facet's row at every stage with the payloads that bind at rest, (N, F, 3)."""
    lv, hv = sh.lo[2], sh.hi[2]  # at (u, x) = (0, 0)
    pl, ph = np.argmax(lv, axis=2), np.argmin(hv, axis=2)
    cl, ch = _members(sh, np.arange(sh.N), pl, ph)  # (N, g, 3) each
    return np.asarray(sh.nu_pos @ cl + sh.nu_neg @ ch)


def _mid(lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """The middle of ``[lo, hi]``, its finite end where the other is not, else 0."""
    flo, fhi = np.isfinite(lo), np.isfinite(hi)
    with np.errstate(invalid="ignore"):
        mid = 0.5 * (lo + hi)
    return np.where(flo & fhi, mid, np.where(flo, lo, np.where(fhi, hi, 0.0)))


def _u_at(rows: Rows, x: np.ndarray, backend: native.Backend | None = None) -> np.ndarray:
    """The ``s̈`` range of ``rows`` at ``ṡ² = x`` (N,), (N, 2)."""
    return sddot_bounds(rows.gu, rows.gx, rows.g0, x, backend)


def _u_ats(
    rows: Rows, xs: list[np.ndarray], backend: native.Backend | None = None
) -> list[np.ndarray]:
    """:func:`_u_at` at each ``ṡ²`` of ``xs``."""
    return sddot_bounds_at(rows.gu, rows.gx, rows.g0, xs, backend)


class CutStages:
    """The stage solver of :class:`SharedRows` (:class:`~colift.topp.stages.StageSolver`):
    the rows that bind, found by cutting planes, and ``fixed`` η-free rows (joint rates,
    the friction cap). Each question is answered exactly or, after :data:`MAX_ROUNDS`
    rounds, by ``fallback`` (the stage LPs of the same rows).

    Collocation; with ``grid`` (the plan's ``s``) interpolation: every stage also holds
    the next point's rows at its own ``s̈`` (:func:`~colift.topp.rows.with_rows_ahead`
    of the cuts), and each point ``(u, x)`` of stage ``i`` asked is also asked at stage
    ``i + 1`` as ``(u, x + 2Δ_i u)``: a cut found there is a row of point ``i + 1``, which
    stage ``i`` holds shifted. ``u_range`` and ``last_u`` are of the points' own rows.
    ``backend`` as for :func:`~colift.topp.reachability.reachability`: the compiled or
    the Python kernels, bitwise the same answers.
    """

    name = "cuts"

    def __init__(
        self,
        shared: SharedRows,
        fixed: Rows | None = None,
        fallback: Callable[[], object] | None = None,
        grid: np.ndarray | None = None,
        backend: native.Backend | None = None,
    ) -> None:
        self.shared = shared
        self.fixed = fixed
        #: the kernels' (:mod:`colift.native`): compiled by default, the same answers
        self.backend = native.backend(backend, "CutStages")
        #: 2Δ_i of the interpolation scheme (N − 1,), or None (collocation)
        self._d2 = None if grid is None else 2.0 * np.diff(np.asarray(grid, dtype=float))
        self._fallback_make = fallback
        self._fallback: object | None = None
        self._cuts = CutStore(shared.N, self._d2)
        #: the rows last formed of each kind, with the store's count of cuts then
        self._rows_made: dict[str, tuple[int, Rows]] = {}
        #: the fixed rows ahead, formed once (interpolation)
        self._fixed_ahead: Rows | None = None
        if fixed is not None and self._d2 is not None:
            both = with_rows_ahead(fixed, self._d2 / 2.0)
            m = fixed.m
            self._fixed_ahead = Rows(gu=both.gu[:, m:], gx=both.gx[:, m:], g0=both.g0[:, m:])
        self.rounds = 0
        self.fallbacks = 0
        #: the exact conditions cut so far (:data:`Choice` each), for :meth:`warm`
        self.choices: list[Choice] = []
        self._choice_rows: list[np.ndarray] = []  # the rows of each, (t', 3)
        # every facet with the payloads that bind at rest
        self._cuts.seed(_seed(shared))
        # the points already found exact, per kind of question: a point asked again
        # unchanged is not evaluated again
        self._known: dict[str, tuple[np.ndarray, np.ndarray]] = {}

    @property
    def rows(self) -> int:
        return self._all().m

    @property
    def ahead(self) -> bool:
        """Whether the stages hold the next point's rows too (interpolation)."""
        return self._d2 is not None

    def _all(self) -> Rows:
        """The rows of each point itself: the fixed rows and the cuts (new arrays: the
        store's own change with its next addition; the same ones until then)."""
        return self._formed("all", self._form_all)

    def _form_all(self) -> Rows:
        cuts = self._cuts.rows()
        if self.fixed is None:
            return Rows(gu=cuts.gu.copy(), gx=cuts.gx.copy(), g0=cuts.g0.copy())
        return Rows.stack(self.fixed, cuts)

    def _stage(self) -> Rows:
        """The rows of each stage: its point's, and with interpolation the next's."""
        if self._d2 is None:
            return self._all()
        return self._formed("stage", self._form_stage)

    def _form_stage(self) -> Rows:
        cuts, ahead = self._cuts.rows(), self._cuts.ahead()
        if self.fixed is None or self._fixed_ahead is None:
            return Rows.stack(cuts, ahead)
        return Rows.stack(self.fixed, cuts, self._fixed_ahead, ahead)

    def _formed(self, what: str, form: Callable[[], Rows]) -> Rows:
        """The rows ``form`` makes, made again only after the store took new cuts."""
        got = self._rows_made.get(what)
        if got is None or got[0] != self._cuts.added:
            got = self._rows_made[what] = (self._cuts.added, form())
        return got[1]

    def _with_ahead(
        self, u: np.ndarray, x: np.ndarray, tags: tuple[str, ...]
    ) -> tuple[np.ndarray, np.ndarray, tuple[str, ...]]:
        """The points ``(u, x)`` (B, N) of the stages and, with interpolation, each one's
        end ``(u, x + 2Δu)`` at the next stage (B more rows, kinds ``"<tag> ahead"``)."""
        if self._d2 is None:
            return u, x, tags
        B = u.shape[0]
        ua, xa = np.full_like(u, np.nan), np.full_like(x, np.nan)
        ua[:, 1:] = u[:, :-1]
        xa[:, 1:] = x[:, :-1] + self._d2 * u[:, :-1]
        more = tuple(f"{t} ahead" for t in tags[:B])
        return np.concatenate([u, ua]), np.concatenate([x, xa]), tags[:B] + more

    def _ranged(
        self, U: np.ndarray, X: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, tuple[str, ...]]:
        """The points of :func:`_optima` to ask: with interpolation the backward and
        forward passes' with their ends ahead, and not the ends of the stage rows' ``s̈``
        range (the plan reports that of the points' own rows, :meth:`u_range`)."""
        if self._d2 is None:
            return U, X, OPTIMA
        return self._with_ahead(U[:3], X[:3], OPTIMA[:3])

    def _cut(self, u: np.ndarray, x: np.ndarray, tags: tuple[str, ...]) -> bool:
        """Add the rows of the exact conditions violated at the points ``(u, x)`` (B, N;
        NaN: no point; row ``b`` is a question of kind ``tags[b]``), stage by stage;
        whether any was."""
        ask = np.isfinite(u) & np.isfinite(x)
        tags = tags[: u.shape[0]]  # (an infeasible profile has no forward pass)
        for r, tag in enumerate(tags):
            if tag in self._known:
                ku, kx = self._known[tag]
                ask[r] &= ~((ku == u[r]) & (kx == x[r]))
        b, n = np.nonzero(ask)
        bad = np.zeros((0, 1), dtype=bool)
        if n.size:
            value, scale, choice = exact_conditions(
                self.shared, n, u[b, n], x[b, n], self.backend
            )
            self.rounds += 1
            bad = value > CUT_RTOL * (scale + 1.0)
        held = n[~bad.any(axis=1)] if n.size else n  # the stages of the points that hold
        kind = b[~bad.any(axis=1)] if n.size else b
        for k, tag in enumerate(tags):  # remember what holds
            good = np.zeros(u.shape[1], dtype=bool)
            good[held[kind == k]] = True
            ku, kx = self._known.get(tag, (np.full(u.shape[1], np.nan),) * 2)
            ku, kx = ku.copy(), kx.copy()
            fresh = good | ~ask[k]
            ku[good], kx[good] = u[k, good], x[k, good]
            ku[~fresh], kx[~fresh] = np.nan, np.nan
            self._known[tag] = (ku, kx)
        if not bad.any():
            return False
        i, c = np.nonzero(bad)
        return self._add(choice(i, c)) > 0

    def _add(self, choice: Choice, rows: np.ndarray | None = None) -> int:
        rows = choice_rows(self.shared, choice, self.backend) if rows is None else rows
        self.choices.append(choice)
        self._choice_rows.append(rows)
        return self._cuts.add(choice[0], rows)

    def warm(self, other: CutStages) -> int:
        """Start from the cuts ``other`` found: the same payloads per stage and
        condition, as rows of this solver's own data (a replan of the same payload set
        with tightened limits needs most of them again); and, at the stages whose data
        are the same as ``other``'s to the bit, the points it found exact (they are
        not evaluated again). Nothing where the two sets' shapes differ; returns how
        many rows were added."""
        a, b = self.shared, other.shared
        if a.lo.shape != b.lo.shape or a.nu.shape != b.nu.shape or not other.choices:
            return 0
        same = np.all(a.lo == b.lo, axis=(0, 2, 3)) & np.all(a.hi == b.hi, axis=(0, 2, 3))
        same &= np.all(a.nu == b.nu, axis=(1, 2))
        for tag, (ku, kx) in other._known.items():
            self._known[tag] = (np.where(same, ku, np.nan), np.where(same, kx, np.nan))
        parts = list(zip(*other.choices, strict=True))
        choice: Choice = tuple(np.concatenate(p) for p in parts)  # type: ignore[assignment]
        # a row depends on its stage's data only: where those are the same, it is too
        rows = np.concatenate(other._choice_rows)
        redo = ~same[choice[0]]
        redone = tuple(p[redo] for p in choice)
        rows[redo] = choice_rows(a, redone, self.backend)  # type: ignore[arg-type]
        return self._add(choice, rows)

    def _given_up(self, what: str) -> object:
        self.fallbacks += 1
        log.warning("cutting planes did not settle the %s in %d rounds", what, MAX_ROUNDS)
        if self._fallback is None:
            if self._fallback_make is None:
                raise RuntimeError(f"CutStages: the {what} did not settle in {MAX_ROUNDS} rounds")
            self._fallback = self._fallback_make()
        return self._fallback

    def interval(self, x_cap: float, lower: bool = True) -> tuple[np.ndarray, np.ndarray]:
        for _ in range(MAX_ROUNDS):
            rows = self._stage()
            xmin, xmax = x_interval(rows, x_cap, lower=lower, backend=self.backend)
            ok = xmin <= xmax
            X = np.stack([xmax, xmin] if lower else [xmax])
            U = np.stack([_mid(*b.T) for b in _u_ats(rows, list(X), self.backend)])
            tags = ("top", "bottom")[: X.shape[0]]
            if not self._cut(*self._with_ahead(np.where(ok, U, np.nan), X, tags)):
                return xmin, xmax
        return self._given_up("MVC").interval(x_cap, lower)  # type: ignore[attr-defined, no-any-return]

    def reachability(
        self,
        s: np.ndarray,
        *,
        x_start: float = 0.0,
        x_end: float = 0.0,
        x_cap: float = 1e4,
        interval: tuple[np.ndarray, np.ndarray] | None = None,
    ) -> Profile:
        if interval is None:
            interval = self.interval(x_cap)
        d2 = 2.0 * np.diff(s)
        for _ in range(MAX_ROUNDS):
            rows = self._stage()
            prof = reachability(
                rows,
                s,
                x_start=x_start,
                x_end=x_end,
                x_cap=x_cap,
                interval=interval,
                backend=self.backend,
            )
            U, X = _optima(rows, prof, d2, self.backend)
            # (the ends of the s̈ range are of the points' own rows: not asked ahead)
            if not self._cut(*self._ranged(U, X)):
                return prof
        fb = self._given_up("profile")
        return fb.reachability(  # type: ignore[attr-defined, no-any-return]
            s, x_start=x_start, x_end=x_end, x_cap=x_cap, interval=interval
        )

    def u_range(self, x: np.ndarray) -> np.ndarray:
        for _ in range(MAX_ROUNDS):
            b = _u_at(self._all(), x, self.backend)
            U = np.where(b[:, 0] <= b[:, 1], b.T, np.nan)
            if not self._cut(U, np.stack([x, x]), ("s̈ min", "s̈ max")):
                return b
        return self._given_up("s̈ range").u_range(x)  # type: ignore[attr-defined, no-any-return]

    def last_u(self, x_last: float, u_prev: float) -> float:
        N = self.shared.N
        for _ in range(MAX_ROUNDS):
            r = self._all()
            x1 = np.array([x_last])
            lo, hi = sddot_bounds(r.gu[-1:], r.gx[-1:], r.g0[-1:], x1, self.backend)[0]
            if lo > hi:
                return u_prev
            u = float(np.clip(u_prev, lo, hi))
            U, X = np.full((1, N), np.nan), np.full((1, N), np.nan)
            U[0, -1], X[0, -1] = u, x_last
            if not self._cut(U, X, ("last s̈",)):
                return u
        return self._given_up("last s̈").last_u(x_last, u_prev)  # type: ignore[attr-defined, no-any-return]


#: the kinds of the points of :func:`_optima`
OPTIMA = ("K max", "K min", "forward", "s̈ min", "s̈ max")


def _optima(
    rows: Rows, prof: Profile, d2: np.ndarray, backend: native.Backend | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """The points ``(s̈, ṡ²)`` (B, N; NaN: none) whose exactness makes ``prof`` exact:
    each stage's optima of the backward pass (``ṡ² = K_lo, K_hi``, ``s̈`` in the middle
    of what reaches ``K`` ahead) and the forward pass's ``(s̈_i, ṡ²_i)``; and the ends
    of the admissible ``s̈`` at the profile's ``ṡ²`` (:meth:`CutStages.u_range`)."""
    Kl, Kh = prof.K_lo, prof.K_hi
    U, X = [], []
    xs = [np.append(K[:-1], np.nan) for K in (Kh, Kl)]
    feasible = prof.status == "ok"
    at = [np.where(np.isfinite(x), x, 0.0) for x in xs] + [prof.x] * feasible
    bs = _u_ats(rows, at, backend)
    for x, b in zip(xs, bs, strict=False):
        with np.errstate(invalid="ignore"):
            lo = np.maximum(b[:-1, 0], (Kl[1:] - x[:-1]) / d2)
            hi = np.minimum(b[:-1, 1], (Kh[1:] - x[:-1]) / d2)
        U.append(np.append(_mid(lo, hi), np.nan))
        X.append(x)
    if feasible:
        U.append(np.append(prof.u, np.nan))
        X.append(np.append(prof.x[:-1], np.nan))
        # and the ends of the s̈ range there, which the plan reports
        b = bs[2]
        ok = b[:, 0] <= b[:, 1]
        U += [np.where(ok, b[:, 0], np.nan), np.where(ok, b[:, 1], np.nan)]
        X += [prof.x, prof.x]
    return np.stack(U), np.stack(X)
