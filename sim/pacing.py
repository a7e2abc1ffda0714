"""When a paced SITL waits for its companion (sim.server, `sim --pace-companion`).

The rule, pure so it is tested on numbers: while the companion is in
command (armed in PX4 OFFBOARD or ArduPilot GUIDED) and its last setpoint
is more than `wait_after_s` of sim time old, sim time stands still for it,
(`for_stream`: one stream period, plus ROUNDING_S). A companion that
sends whenever its deadline has come, on drift-free deadlines as
companion.core.node keeps them, always has its next deadline within one
period of its last setpoint, so sim time reaches it and nothing deadlocks;
and a companion that is always behind still sends once per period plus at
most one physics step (19.2 Hz of a 20 Hz stream at 250 Hz physics), where
a wider wait would let the stream fall to one setpoint per wait. Time stands still
but only for `give_up_wall_s` of wall time per silence: a companion silent
that long is gone, not slow, and the autopilot's own offboard-loss
failsafe must then see it as a vehicle would.
"""

from __future__ import annotations

GIVE_UP_WALL_S = 1.0     # wall s
ROUNDING_S = 1e-5        # sim s: past the clock file's µs and float rounding, well inside a physics step


class CompanionPacer:
    @classmethod
    def for_stream(cls, rate_hz: float) -> CompanionPacer:
        """Pacing for a companion streaming setpoints at `rate_hz`."""
        if not rate_hz > 0:
            raise ValueError(f"the companion's setpoint rate must be > 0 Hz, got {rate_hz!r}")
        return cls(1.0 / rate_hz + ROUNDING_S)

    def __init__(self, wait_after_s: float, give_up_wall_s: float = GIVE_UP_WALL_S) -> None:
        self.wait_after_s = wait_after_s
        self.give_up_wall_s = give_up_wall_s
        self.waits = 0                  # silences waited for
        self.waited_wall_s = 0.0        # wall time spent waiting, in all
        self.given_up = 0               # silences let go after give_up_wall_s
        self._began: float | None = None
        self._given_up_on: float | None = None

    def must_wait(self, sim_now: float, last_setpoint_s: float | None, in_command: bool, wall: float) -> bool:
        late = (in_command and last_setpoint_s is not None and last_setpoint_s != self._given_up_on
                and sim_now - last_setpoint_s > self.wait_after_s)
        if not late:
            self._end(wall)
            return False
        if self._began is None:
            self._began = wall
            self.waits += 1
            return True
        if wall - self._began > self.give_up_wall_s:
            self._end(wall)
            self._given_up_on = last_setpoint_s
            self.given_up += 1
            return False
        return True

    def _end(self, wall: float) -> None:
        if self._began is not None:
            self.waited_wall_s += wall - self._began
            self._began = None
