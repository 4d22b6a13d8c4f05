"""Build the one compiled module, colift._passes (the TOPP-RA passes).

Everything else is in pyproject.toml. The module is optional: where it cannot be
built (no C compiler), colift runs the same passes in pure Python.
"""

import sys

from setuptools import Extension, setup

# no fused multiply-add: the compiled passes give bitwise the Python loops' results
flags = [] if sys.platform == "win32" else ["-O2", "-ffp-contract=off"]

setup(
    ext_modules=[
        Extension(
            "colift._passes", ["src/colift/_passes.c"], extra_compile_args=flags, optional=True
        )
    ]
)
