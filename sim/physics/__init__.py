"""The quadrotor: rigid-body dynamics (the paper's eqs. 1-12 in NED), a
PX4-shaped cascaded controller, vehicle parameters and wind. Pure.
May import: `companion.core` (errors, frames), numpy.
"""
