"""Species profiles: how far and how high a drone must stay from each animal.

One `Species` row per species or group, loaded from `configs/species.yaml`
(seeded from research/wildlife-approach.md §6(a); every row carries its
citation and a confidence). Two questions are answered here, deliberately
kept apart:

* `Species.disturbs(horizontal_m, height_above_m)` is the ground truth the
  simulated judge uses: is a drone at this offset inside the keep-out volume?
  The volume is a cylinder of `alert_radius_m` whose lid is `min_altitude_m`
  above the animal (no lid when `min_altitude_m` is None), or, for legal
  floors written "in any direction", a sphere of `alert_radius_m`.
* `Species.blocks_at(height_above_m)` is the planner's policy: does the
  horizontal keep-out apply to a drone flying at this height? Overflight
  above the lid is allowed only where the species row says so (default: never).

This module is pure: it takes an already parsed mapping and never touches
files (reading the table, and where the default one lives, is
companion.configfiles.reader's job).
"""

from __future__ import annotations

import functools
import logging
import math
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from companion.core.errors import ConfigError, InvalidInput

log = logging.getLogger(__name__)

CONFIDENCES = ("high", "medium", "low")
UNKNOWN = "unknown"
DEFAULT_MIN_CONFIDENCE = 0.5
# The precautionary fallback (research §6(a), Hodgson & Koh 2016) when the
# file has no "unknown" row of its own.
UNKNOWN_ALERT_RADIUS_M = 150.0
UNKNOWN_MIN_ALTITUDE_M = 120.0
DEFAULT_APPROACH_SPEED_M_S = 2.0   # Hartmann et al. 2021, the only tested "good" value
CAUTION_RING_FACTOR = 2.0          # DESIGN.md: the caution ring is 2x the keep-out radius


def default_caution_radius_m(alert_radius_m: float, alert_distance_m: float = 0.0) -> float:
    """The caution ring when a row gives none (research §6(a)): 2 x the alert
    radius, or the species' alert distance when that is larger."""
    return max(CAUTION_RING_FACTOR * alert_radius_m, float(alert_distance_m))


def normalize_name(name: str) -> str:
    """'Eastern Curlew', 'eastern-curlew' and ' eastern_curlew ' are one name."""
    return _normalized(str(name))


@functools.lru_cache(maxsize=1024)
def _normalized(name: str) -> str:
    # Memoised: every track's class is looked up every tick (prediction, guard).
    return re.sub(r"[\s\-]+", "_", name.strip().lower())


def _check_length(name: str, value: float) -> None:
    if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
        raise InvalidInput(name, value, "must be a finite distance >= 0 m")


@dataclass(frozen=True)
class Species:
    name: str
    alert_radius_m: float
    min_altitude_m: float | None
    max_approach_speed_m_s: float = DEFAULT_APPROACH_SPEED_M_S
    forbid_descent: bool = True
    overflight_allowed: bool = False
    caution_radius_m: float | None = None     # None -> default_caution_radius_m
    sphere: bool = False
    provenance: str = ""
    confidence: str = "low"
    group: str | None = None
    legal: str | None = None
    aliases: tuple[str, ...] = field(default=())

    def __post_init__(self) -> None:
        _check_length("alert_radius_m", self.alert_radius_m)
        if self.min_altitude_m is not None:
            _check_length("min_altitude_m", self.min_altitude_m)
        if not (math.isfinite(self.max_approach_speed_m_s) and self.max_approach_speed_m_s > 0):
            raise InvalidInput("max_approach_speed_m_s", self.max_approach_speed_m_s, "must be > 0")
        if self.confidence not in CONFIDENCES:
            raise InvalidInput("confidence", self.confidence, f"must be one of {CONFIDENCES}")
        caution_m = self.caution_radius_m
        if caution_m is None:
            caution_m = default_caution_radius_m(self.alert_radius_m)
            object.__setattr__(self, "caution_radius_m", caution_m)
        _check_length("caution_radius_m", caution_m)
        if caution_m < self.alert_radius_m:
            raise InvalidInput("caution_radius_m", caution_m,
                               f"must be >= alert_radius_m ({self.alert_radius_m})")

    def disturbs(self, horizontal_m: float, height_above_m: float) -> bool:
        """Ground truth: is a drone at this offset from the animal inside its keep-out?

        `horizontal_m` is the horizontal distance, `height_above_m` the drone's
        height above the animal (negative below it). The boundary itself is
        outside: a drone exactly at the radius does not disturb."""
        if not (math.isfinite(horizontal_m) and math.isfinite(height_above_m)):
            raise InvalidInput("offset", (horizontal_m, height_above_m), "must be finite")
        if self.sphere:
            return math.hypot(horizontal_m, height_above_m) < self.alert_radius_m
        if abs(horizontal_m) >= self.alert_radius_m:
            return False
        return self.min_altitude_m is None or height_above_m < self.min_altitude_m

    def blocks_at(self, height_above_m: float) -> bool:
        """Planner policy: does the horizontal keep-out apply at this flight height?

        True unless the species allows overflight and the drone is at or above
        its minimum altitude. A sphere blocks while the height is below its radius
        (above that the whole sphere lies under the drone)."""
        if not math.isfinite(height_above_m):
            raise InvalidInput("height_above_m", height_above_m, "must be finite")
        if self.sphere:
            return height_above_m < self.alert_radius_m
        if self.min_altitude_m is None or not self.overflight_allowed:
            return True
        return height_above_m < self.min_altitude_m


UNKNOWN_SPECIES = Species(
    name=UNKNOWN, alert_radius_m=UNKNOWN_ALERT_RADIUS_M, min_altitude_m=UNKNOWN_MIN_ALTITUDE_M,
    provenance="precautionary default (Hodgson & Koh 2016; research/wildlife-approach.md §6(a))",
    confidence="low")

# Keys a species row may carry, with the type each must have. `alert_distance_m`
# only widens the default caution ring (research §6(a): the ring reaches 2 × the
# radius or the alert distance, whichever is larger); `notes` is free text.
_NUMBER = (int, float)
_ROW_KEYS: dict[str, tuple[type, ...]] = {
    "alert_radius_m": _NUMBER,
    "min_altitude_m": _NUMBER + (type(None),),
    "max_approach_speed_m_s": _NUMBER,
    "forbid_descent": (bool,),
    "overflight_allowed": (bool,),
    "caution_radius_m": _NUMBER,
    "alert_distance_m": _NUMBER,
    "sphere": (bool,),
    "provenance": (str,),
    "confidence": (str,),
    "group": (str,),
    "legal": (str,),
    "notes": (str,),
    "aliases": (list,),
}
_REQUIRED = ("alert_radius_m", "min_altitude_m", "provenance", "confidence")
_TOP_KEYS = {"species", "min_confidence", "version"}


@dataclass(frozen=True)
class SpeciesTable:
    """Lookup by name (case-insensitive, with aliases) with a precautionary fallback."""
    rows: Mapping[str, Species]
    min_confidence: float = DEFAULT_MIN_CONFIDENCE
    _index: Mapping[str, str] = field(init=False, repr=False, compare=False)   # set by __post_init__

    def __post_init__(self) -> None:
        rows = dict(self.rows)
        if UNKNOWN not in rows:
            rows[UNKNOWN] = UNKNOWN_SPECIES
        index: dict[str, str] = {}
        for name, row in rows.items():
            for key in (name, *row.aliases):
                key = normalize_name(key)
                if key in index and index[key] != name:
                    raise InvalidInput("alias", key, f"names both {index[key]!r} and {name!r}")
                index[key] = name
        object.__setattr__(self, "rows", rows)
        object.__setattr__(self, "_index", index)

    @classmethod
    def from_mapping(cls, data: Any, file: str = "<species>") -> SpeciesTable:
        """Validate a parsed species file; every problem is a ConfigError naming
        `file` and the key (`species.<name>.<key>`)."""
        if not isinstance(data, Mapping):
            raise ConfigError(file, "", f"top level must be a mapping, got {type(data).__name__}")
        for key in data:
            if key not in _TOP_KEYS:
                raise ConfigError(file, str(key), f"unknown key (expected one of {sorted(_TOP_KEYS)})")
        min_conf = data.get("min_confidence", DEFAULT_MIN_CONFIDENCE)
        if isinstance(min_conf, bool) or not isinstance(min_conf, _NUMBER) or not 0 <= min_conf <= 1:
            raise ConfigError(file, "min_confidence", f"must be a number in [0, 1], got {min_conf!r}")
        table = data.get("species")
        if not isinstance(table, Mapping) or not table:
            raise ConfigError(file, "species", "must be a non-empty mapping of name -> row")
        rows: dict[str, Species] = {}
        for raw_name, row in table.items():
            name = normalize_name(raw_name)
            if name in rows:
                raise ConfigError(file, f"species.{raw_name}", "duplicate species name")
            rows[name] = _parse_row(name, row, file)
        try:
            return cls(rows, float(min_conf))
        except InvalidInput as exc:
            raise ConfigError(file, "species", str(exc)) from None

    def get(self, name: str | None, confidence: float = 1.0) -> Species:
        """The profile for a detected class. An unknown name, or a detection less
        confident than `min_confidence` (NaN counts as not confident), gets the
        precautionary "unknown" row."""
        if confidence is None or (isinstance(confidence, float) and math.isnan(confidence)):
            return self.rows[UNKNOWN]
        if not 0.0 <= confidence <= 1.0:
            raise InvalidInput("confidence", confidence, "must be in [0, 1]")
        if confidence < self.min_confidence or name is None:
            return self.rows[UNKNOWN]
        key = self._index.get(normalize_name(name))
        if key is None:
            log.debug("species %r not in the table: using %r", name, UNKNOWN)
            return self.rows[UNKNOWN]
        return self.rows[key]

    def __contains__(self, name: object) -> bool:
        return isinstance(name, str) and normalize_name(name) in self._index

    def names(self) -> list[str]:
        """Canonical row names, sorted."""
        return sorted(self.rows)

    @property
    def unknown(self) -> Species:
        return self.rows[UNKNOWN]


def _parse_row(name: str, row: Any, file: str) -> Species:
    where = f"species.{name}"
    if not isinstance(row, Mapping):
        raise ConfigError(file, where, f"must be a mapping, got {type(row).__name__}")
    for key, value in row.items():
        if key not in _ROW_KEYS:
            raise ConfigError(file, f"{where}.{key}", f"unknown key (expected one of {sorted(_ROW_KEYS)})")
        types = _ROW_KEYS[key]
        if (isinstance(value, bool) and bool not in types) or not isinstance(value, types):
            want = " or ".join("null" if t is type(None) else t.__name__ for t in types)
            raise ConfigError(file, f"{where}.{key}", f"must be {want}, got {value!r}")
        if isinstance(value, _NUMBER) and not isinstance(value, bool):
            if not math.isfinite(value) or value < 0:
                raise ConfigError(file, f"{where}.{key}", f"must be a finite number >= 0, got {value!r}")
    for key in _REQUIRED:
        if key not in row:
            raise ConfigError(file, f"{where}.{key}", "missing (required)")
    aliases = row.get("aliases", [])
    if not all(isinstance(a, str) and a.strip() for a in aliases):
        raise ConfigError(file, f"{where}.aliases", "must be a list of non-empty names")
    if row["confidence"] not in CONFIDENCES:
        raise ConfigError(file, f"{where}.confidence", f"must be one of {CONFIDENCES}, got {row['confidence']!r}")
    radius = float(row["alert_radius_m"])
    caution = row.get("caution_radius_m")
    if caution is None:
        caution = default_caution_radius_m(radius, row.get("alert_distance_m", 0.0))
    min_alt = row["min_altitude_m"]
    try:
        return Species(
            name=name,
            alert_radius_m=radius,
            min_altitude_m=None if min_alt is None else float(min_alt),
            max_approach_speed_m_s=float(row.get("max_approach_speed_m_s", DEFAULT_APPROACH_SPEED_M_S)),
            forbid_descent=row.get("forbid_descent", True),
            overflight_allowed=row.get("overflight_allowed", False),
            caution_radius_m=float(caution),
            sphere=row.get("sphere", False),
            provenance=row["provenance"],
            confidence=row["confidence"],
            group=row.get("group"),
            legal=row.get("legal"),
            aliases=tuple(normalize_name(a) for a in aliases),
        )
    except InvalidInput as exc:
        raise ConfigError(file, f"{where}.{exc.name}", exc.why) from None
