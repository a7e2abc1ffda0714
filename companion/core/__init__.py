"""The pure core: everything that decides, and nothing that touches the world.

Grid, inflation, search, tracks and their prediction, the planner, guidance,
the safety table, mission progress, the navigator and the node (the whole
companion as a state machine: `handle(value, now)`, `tick(now)`), the
autopilot guard (its per-flavor table, fence plan, and the parameter and
mission-protocol clients it drives), plus the plain values they exchange
(config, species, messages, telemetry, protocol values, frames).
Time is an argument; there are no sockets, files, clocks or pymavlink here.
May import: the standard library, numpy, and `companion.core` itself.
"""
