"""What the node said and heard, for reports: every STATUSTEXT the companion
sent (with the safety table's reason when a safety decision said it) and
every one the autopilot sent, each with where the vehicle was."""

from __future__ import annotations

from dataclasses import dataclass

from companion.core.safety import Reason
from companion.core.state import NedState


@dataclass(frozen=True)
class NodeEvent:
    time_s: float                     # the node's clock
    text: str
    reason: Reason | None = None      # the safety decision that said it (None: any other message)
    position: NedState | None = None  # the last position received then (None: none yet)
    position_age_s: float = 0.0       # how long before time_s it arrived (node's clock)
    autopilot: bool = False           # the autopilot's STATUSTEXT, not the companion's

    @property
    def autopilot_time_s(self) -> float | None:
        """The autopilot's clock at the event: its last position's time_boot
        plus the time since it arrived (the SITL's sim time; exact in lockstep)."""
        return None if self.position is None else self.position.time_s + self.position_age_s
