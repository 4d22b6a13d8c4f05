"""Stubs of the compiled chain kinematics (src/colift/_chain.c); see colift.native."""

import numpy as np

def seeded(
    M: int,
    n: int,
    joints: np.ndarray,
    frame: np.ndarray,
    q: np.ndarray,
    Rd: np.ndarray,
    pd: np.ndarray,
    dX: np.ndarray,
    ddX: np.ndarray,
    tol2: float,
    trace_min: float,
    shift: float,
    status: np.ndarray,
    J: np.ndarray,
    dq: np.ndarray,
    ddq: np.ndarray,
    /,
) -> tuple[int, bool]: ...
def gram(M: int, J: np.ndarray, shift: float, /) -> int: ...
