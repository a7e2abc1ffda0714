"""Where a meandering animal roams: bounded uncertainty from its track's history.

A walking animal is swept along its velocity for as long as the drone could
be near it (companion.core.prediction, up to `max_horizon_s`): right for a
herd on its way somewhere, wrong for an animal grazing to and fro, whose
velocity points somewhere new every few seconds. Swept 300 s along whichever
way it happened to face, a random walker at 1.9 m/s blocked a 570 m band and
kept a waypoint 446 m away "in its zone" for half an hour.

So each track keeps a short history (a sample every SAMPLE_EVERY_S over the
last `window_s`) and says it *meanders* when over a full window it got less
than STRAIGHTNESS of the way its speed would have taken it in a straight
line, and it is not now going much faster than it did (a charge after
grazing is a new straight walk). A meandering animal is then predicted as
what its history supports, not as a line: its usual short sweep, plus the
area it roams in (centre of the window's positions, out to the farthest of
them, that extent grown as a random walk's spread grows, with the square root
of time, over as long as the drone could be near it; `Roam.reach_m`) grown by
its keep-out.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

SAMPLE_EVERY_S = 2.0
STRAIGHTNESS = 0.5        # net displacement / (mean speed x span) below this: meandering
FULL_WINDOW = 0.9         # of window_s: enough history to tell
NEW_PACE = 1.5            # now faster than this x the window's mean speed: a new walk, not meandering


@dataclass(frozen=True)
class Roam:
    """The area a meandering animal roamed in over its history window."""
    north_m: float
    east_m: float
    extent_m: float       # from the centre to the farthest sample
    span_s: float         # the history it was seen over

    def reach_m(self, horizon_s: float, speed_m_s: float) -> float:
        """How far from the centre it may get within `horizon_s`: a random
        walk's spread grows as the square root of time, so the window's
        extent scaled by sqrt(horizon / span), and never more than walking
        straight out at its speed."""
        return min(self.extent_m * math.sqrt(max(horizon_s, self.span_s) / self.span_s),
                   self.extent_m + speed_m_s * horizon_s)


@dataclass(frozen=True)
class RoamHistory:
    """(time_s, north_m, east_m, speed_m_s) samples of one track, oldest first."""
    samples: tuple[tuple[float, float, float, float], ...] = ()

    def add(self, time_s: float, north_m: float, east_m: float, speed_m_s: float,
            window_s: float) -> RoamHistory:
        """This history with a sample at `time_s` (if one is due), samples
        older than `window_s` dropped."""
        if window_s <= 0 or (self.samples and time_s - self.samples[-1][0] < SAMPLE_EVERY_S):
            return self
        kept = tuple(s for s in self.samples if time_s - s[0] <= window_s)
        return RoamHistory(kept + ((time_s, north_m, east_m, speed_m_s),))

    def meander(self, speed_now_m_s: float, window_s: float) -> Roam | None:
        """The roamed area when the history says the animal meanders (module
        docstring), else None."""
        if window_s <= 0 or len(self.samples) < 3:
            return None
        (t0, n0, e0, _), (t1, n1, e1, _) = self.samples[0], self.samples[-1]
        span = t1 - t0
        mean_speed = sum(s[3] for s in self.samples) / len(self.samples)
        if span < FULL_WINDOW * window_s or mean_speed <= 0 or speed_now_m_s > NEW_PACE * mean_speed:
            return None
        if math.hypot(n1 - n0, e1 - e0) >= STRAIGHTNESS * mean_speed * span:
            return None
        cn = sum(s[1] for s in self.samples) / len(self.samples)
        ce = sum(s[2] for s in self.samples) / len(self.samples)
        extent = max(math.hypot(s[1] - cn, s[2] - ce) for s in self.samples)
        return Roam(cn, ce, extent, span)
