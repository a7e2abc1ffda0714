"""Replay: the core re-run over recorded flights, and how close a flown
trajectory came to an overlay of animals (`exposure`).
May import: `companion.core`, `companion.animals`, `companion.mavlink`,
`companion.logs`, `companion.configfiles`; never `sim` or the shells.
"""
