"""The runtime: the daemon that drives the core against real links and the
wall clock. May import: `companion.core`, `companion.mavlink`,
`companion.configfiles`; never `sim`, the reports or the shells.
"""
