"""Stubs of the compiled kernels (src/colift/_passes.c); see colift.native."""

import numpy as np

def backward(
    N: int,
    m: int,
    gu: np.ndarray,
    gx: np.ndarray,
    g0: np.ndarray,
    ztol: float,
    h2: np.ndarray,
    xmin: np.ndarray,
    xmax: np.ndarray,
    x_end: float,
    K_lo: np.ndarray,
    K_hi: np.ndarray,
    /,
) -> int: ...
def forward(
    N: int,
    m: int,
    gu: np.ndarray,
    gx: np.ndarray,
    g0: np.ndarray,
    ztol: float,
    h2: np.ndarray,
    delta: np.ndarray,
    K_lo: np.ndarray,
    K_hi: np.ndarray,
    x0: float,
    x: np.ndarray,
    u: np.ndarray,
    /,
) -> None: ...
def interval(
    N: int,
    m: int,
    gu: np.ndarray,
    gx: np.ndarray,
    g0: np.ndarray,
    ztol: float,
    x_cap: float,
    lower: bool,
    max_iter: int,
    xmin: np.ndarray,
    xmax: np.ndarray,
    /,
) -> bool: ...
def bounds_at(
    N: int,
    m: int,
    gu: np.ndarray,
    gx: np.ndarray,
    g0: np.ndarray,
    x: np.ndarray,
    out: np.ndarray,
    /,
) -> None: ...
def envelope(
    P: int,
    g: int,
    N: int,
    t: int,
    coef: np.ndarray,
    n: np.ndarray,
    u: np.ndarray,
    x: np.ndarray,
    largest: bool,
    out: np.ndarray,
    which: np.ndarray,
    /,
) -> None: ...
