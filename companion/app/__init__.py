"""Applications that put the companion and the SITL stand-in together: the
demo (over UDP or in lockstep) and the lockstep runner tests and sweeps use.
The only part of `companion` (with the shells above it) that may import `sim`.
"""
