"""Replay: the core re-run over recorded flights (`rerun`), and how close a
flown trajectory came to an overlay of animals (`overlay`, `exposure`);
`log_replay` does both for `companion replay`, `report` and `summary` say
what it found (JSON, text).
May import: `companion.core`, `companion.animals`, `companion.mavlink`,
`companion.logs`, `companion.configfiles`; never `sim` or the shells.
"""
