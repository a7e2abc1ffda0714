"""The pure core: everything that decides, and nothing that touches the world.

Grid, inflation, search, tracks and their prediction, the planner, guidance,
the safety table, mission progress, the navigator and the node (the whole
companion as a state machine: `handle(value, now)`, `tick(now)`), plus the
plain values they exchange (config, species, messages, telemetry, frames).
Time is an argument; there are no sockets, files, clocks or pymavlink here.
May import: the standard library, numpy, and `companion.core` itself.
"""
