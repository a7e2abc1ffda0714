"""The setpoint stream's cadence: one setpoint per period, whatever else happens.

    cadence = Cadence(20.0)
    if cadence.take(now):        # a setpoint is due: it goes out now
        send(setpoint)

A tick that comes late by less than a period keeps the cadence (the next one
is due a period after the last due time, not after `now`); later than that,
the cadence restarts from `now`. `since_s` is when the stream started (PX4's
proof of life: OFFBOARD is accepted only after it has flowed for a while).
"""

from __future__ import annotations

import math


class Cadence:
    def __init__(self, rate_hz: float) -> None:
        self.period_s = 1.0 / rate_hz
        self.next_s = -math.inf
        self.since_s: float | None = None

    def due(self, now: float) -> bool:
        return now >= self.next_s

    def take(self, now: float) -> bool:
        """True (and the next one scheduled) if a setpoint is due at `now`."""
        if now < self.next_s:
            return False
        late = now - self.next_s > self.period_s
        self.next_s = now + self.period_s if late else self.next_s + self.period_s
        if self.since_s is None:
            self.since_s = now
        return True
