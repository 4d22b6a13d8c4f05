"""The compiled kernels (:mod:`colift._passes`, :mod:`colift._chain`), where ``pip
install`` could build them.

- The TOPP-RA passes (:func:`colift.topp.reachability`) and the exact admissible-speed
  interval (:func:`colift.topp.interval.x_interval`), ``_passes``: compiled and in pure
  Python, with the same arithmetic in the same order, so both give bitwise the same
  results.
- The serial-chain kinematics that test many IK seeds at once and give ``J``, ``q′``,
  ``q″`` there, and the Cholesky test of ``JᵀJ`` for singular poses
  (:mod:`colift.robots` with a numeric IK), ``_chain``: compiled and in numpy, equal to round-off.

The compiled code is the default; the Python code is the fallback where there was no C
compiler at install, and the reference of ``tests/test_native.py``.
"""

from __future__ import annotations

from types import ModuleType
from typing import Literal

import numpy as np

# each module on its own: both are optional at install, and one may build without the other
_passes: ModuleType | None
_chain: ModuleType | None
try:
    from . import _passes
except ImportError:  # pragma: no cover - built at install wherever a C compiler is
    _passes = None
try:
    from . import _chain
except ImportError:  # pragma: no cover
    _chain = None

__all__ = ["CHAIN", "COMPILED", "PASSES", "Backend", "backend", "chain_kernels", "f64", "kernels"]

Backend = Literal["c", "python"]
Module = Literal["passes", "chain"]

#: whether colift._passes (the TOPP-RA passes, the MVC interval) was built
PASSES = _passes is not None
#: whether colift._chain (the serial-chain kinematics) was built
CHAIN = _chain is not None
#: whether both were built (a normal install with a C compiler)
COMPILED = PASSES and CHAIN


def backend(name: Backend | None, where: str, module: Module = "passes") -> Backend:
    """``name``, or the default: compiled where ``module`` was built; ``where`` names
    the caller."""
    built = PASSES if module == "passes" else CHAIN
    if name is None:
        return "c" if built else "python"
    if name not in ("c", "python"):
        raise ValueError(f"{where}: backend must be 'c' or 'python'; got {name!r}")
    if name == "c" and not built:
        raise ValueError(
            f"{where}: backend 'c' (colift._{module}) was not built at install (no C compiler)"
        )
    return name


def kernels() -> ModuleType:
    """The compiled TOPP-RA passes (call only after :func:`backend` chose ``"c"``)."""
    if _passes is None:  # pragma: no cover - backend() refuses "c" then
        raise RuntimeError("colift._passes was not built")
    return _passes


def chain_kernels() -> ModuleType:
    """The compiled chain kinematics (call only after :func:`backend` chose ``"c"``)."""
    if _chain is None:  # pragma: no cover - backend() refuses "c" then
        raise RuntimeError("colift._chain was not built")
    return _chain


def f64(a: np.ndarray) -> np.ndarray:
    """``a`` as a C-contiguous float64 array (no copy if it is one)."""
    return np.ascontiguousarray(a, dtype=np.float64)
