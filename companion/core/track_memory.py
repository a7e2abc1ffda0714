"""Animals the detector lost, remembered standing where they were last seen.

A detector loses an animal at the edge of its range. Without a memory the
planner forgets it too: a route it blocked looks free the moment the drone
turns away from it, the drone turns back, sees the animal again (often under
a new track id), turns away again — a limit cycle. Sweeps of the
enclosed_goal family caught it shuttling on a 40 m segment for 1000 s
(seeds 4 and 15: one elephant 400 m off, lost after 2 s each time).

So a track that is lost (the detector says so) or times out is remembered
for `memory_s`: standing at its last predicted position, with the
uncertainty it had then, under its own key. It ends early when the same key
is reported again, or when a new track turns up within REACQUIRED_M of it
(the same animal under a new id). A detection the classifier doubts (below
the species table's default min_confidence: sim.detector's phantoms, say)
is not remembered: a ghost would block the sky for minutes. A memory only
adds a keep-out where an animal was; when it ends the table is as it would
have been without it.
"""

from __future__ import annotations

import dataclasses
import math
from typing import TYPE_CHECKING

from companion.core.species import DEFAULT_MIN_CONFIDENCE

if TYPE_CHECKING:
    from companion.core.tracks import PredictedAnimal

# A new track this close to a remembered animal is that animal seen again.
# Detections scatter by metres; distinct animals of a herd stand tens apart
# and are each remembered or tracked in their own right anyway.
REACQUIRED_M = 40.0


class LostTracks:
    """The remembered animals, by track key. Pure: the caller passes the time."""

    def __init__(self, memory_s: float, min_confidence: float = DEFAULT_MIN_CONFIDENCE) -> None:
        self.memory_s = memory_s
        self.min_confidence = min_confidence
        self._animals: dict[tuple[int, int], PredictedAnimal] = {}

    def remember(self, animal: PredictedAnimal) -> None:
        """Keep `animal` (predicted to the time it was lost) standing where it is."""
        if self.memory_s <= 0 or not animal.confidence >= self.min_confidence:
            return
        self._animals[animal.key] = dataclasses.replace(
            animal, v_north_m_s=0.0, v_east_m_s=0.0, sigma_growth_m_s=0.0, roam=None)

    def seen(self, key: tuple[int, int], north_m: float, east_m: float, new: bool) -> bool:
        """A report of track `key` at (north_m, east_m) came in: forget the
        memory of that key, and for a new track any memory it is the same
        animal as. True when a memory ended."""
        ended = self._animals.pop(key, None) is not None
        if new:
            near = [k for k, a in self._animals.items()
                    if math.hypot(a.north_m - north_m, a.east_m - east_m) < REACQUIRED_M]
            for k in near:
                del self._animals[k]
            ended = ended or bool(near)
        return ended

    def at(self, at_s: float) -> dict[tuple[int, int], PredictedAnimal]:
        """The memories still held at `at_s`, by key; older ones are forgotten."""
        old = [k for k, a in self._animals.items() if at_s - a.time_s > self.memory_s]
        for k in old:
            del self._animals[k]
        return {k: a.at(at_s) for k, a in self._animals.items() if at_s >= a.time_s}

    def __len__(self) -> int:
        return len(self._animals)
