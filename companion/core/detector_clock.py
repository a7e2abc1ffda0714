"""Detector clocks mapped onto ours, for ANIMAL_TRACK times."""

from __future__ import annotations

from collections import deque

CLOCK_WINDOW_S = 10.0       # sliding minimum for detector clock offsets
CLOCK_TRUST_S = 5.0         # a sender this close to our clock is synchronised (NTP/GPS)


class DetectorClocks:
    """One offset window per detector component."""

    def __init__(self) -> None:
        self._offsets: dict[int, deque[tuple[float, float]]] = {}

    def to_ours(self, component: int, sender_time_s: float, now: float) -> float:
        """A track's time on our clock. ANIMAL_TRACK carries UNIX time, and a
        detector whose clock agrees with ours (within CLOCK_TRUST_S) is taken
        at its word, latency and all. Any other clock (a boot clock, a sped-up
        SITL) is mapped by the smallest `now - sender_time` of the last few
        seconds: the report with the least latency anchors the offset."""
        if abs(now - sender_time_s) <= CLOCK_TRUST_S:
            return sender_time_s
        # Monotonic deque: offsets increase from the left, so the left end is
        # the window's minimum.
        window = self._offsets.setdefault(component, deque())
        offset = now - sender_time_s
        while window and window[-1][1] >= offset:
            window.pop()
        window.append((now, offset))
        while now - window[0][0] > CLOCK_WINDOW_S:
            window.popleft()
        return sender_time_s + window[0][1]
