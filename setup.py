"""Build colift's two compiled modules: colift._passes (the TOPP-RA passes) and
colift._chain (serial-chain kinematics of the spatial IK).

Everything else is in pyproject.toml. Both are optional: where they cannot be built
(no C compiler), colift runs the same computations in pure Python.
"""

import sys

from setuptools import Extension, setup

# no fused multiply-add: the compiled passes give bitwise the Python loops' results; the
# chain kinematics agree with numpy to round-off only, and gain a third from -O3
unix = sys.platform != "win32"
flags = {
    "_passes": ["-O2", "-ffp-contract=off"] if unix else [],
    "_chain": ["-O3", "-ffp-contract=off"] if unix else [],
}
header = ["src/colift/_buffers.h"]

setup(
    ext_modules=[
        Extension(
            f"colift.{name}",
            [f"src/colift/{name}.c"],
            depends=header,
            extra_compile_args=flags[name],
            optional=True,
        )
        for name in flags
    ]
)
