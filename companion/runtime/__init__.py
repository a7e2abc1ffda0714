"""The runtime: the daemon that runs the driver loop (companion.mavlink.driver)
against real links and the wall clock. May import: `companion.core`,
`companion.mavlink`, `companion.configfiles`; never `sim`, the reports or
the shells.
"""
