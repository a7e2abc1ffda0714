# Only here for the compiled kernels; all metadata lives in pyproject.toml.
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
        Extension(
            "sim.physics._cascade",
            sources=["sim/physics/_cascade.c"],
            # Bit for bit the pure-Python controller and dynamics: no fused
            # multiply-add, and sin / cos stay the libm calls math.sin / math.cos
            # make (GCC would fuse them into sincos, whose results libm need not
            # keep identical).
            extra_compile_args=["-O3", "-ffp-contract=off", "-fno-builtin-sin", "-fno-builtin-cos"],
        ),
    ],
)
