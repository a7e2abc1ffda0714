"""Bad input is counted by kind and logged once per kind per period, never per packet.

    note_rejected(counters, timers, "ANIMAL_TRACK", "non-finite x", now)
"""

from __future__ import annotations

import logging
import math
from collections import Counter

log = logging.getLogger("companion.core.node")     # where these lines have always come from

LOG_EVERY_S = 10.0


def note_rejected(counters: Counter[str], timers: dict[str, float], kind: str, reason: str, now: float) -> None:
    """Count a message the codec rejected (`rejected_<kind>`); log it at most every LOG_EVERY_S per kind."""
    counters[f"rejected_{kind}"] += 1
    if now >= timers.get(f"log_rejected_{kind}", -math.inf):
        log.warning("rejected %s: %s (%d so far)", kind, reason, counters[f"rejected_{kind}"])
        timers[f"log_rejected_{kind}"] = now + LOG_EVERY_S
