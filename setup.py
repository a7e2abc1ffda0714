# Only here for the compiled search kernel; all metadata lives in pyproject.toml.
from setuptools import Extension, setup

setup(
    ext_modules=[
        Extension(
            "companion.core._astar",
            sources=["companion/core/_astar.c"],
            depends=["companion/core/_guide.h"],
            # -ffp-contract=off: no fused multiply-add (aarch64 contracts by
            # default), so costs match the pure-Python reference bit for bit.
            extra_compile_args=["-O3", "-ffp-contract=off"],
        ),
        Extension(
            "companion.core._discs",
            sources=["companion/core/_discs.c"],
            extra_compile_args=["-O3"],
        ),
    ],
)
