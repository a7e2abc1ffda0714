"""The runtime: the one driver loop (driver.py) over injected transports
(transport.py), and the daemon that runs it against real links and the
wall clock (daemon.py). May import: `companion.core`, `companion.mavlink`,
`companion.configfiles`; never `sim`, the reports or the shells.
"""
