"""The quadrotor: rigid-body dynamics (the paper's eqs. 1-12 in NED), a
PX4-shaped cascaded controller, vehicle parameters and wind. Pure. The
per-step controller and dynamics run compiled (_cascade.c), bit for bit
their pure-Python references beside them.
May import: `companion.core` (errors, frames), numpy.
"""
