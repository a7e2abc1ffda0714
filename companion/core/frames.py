"""Frame conversions: the paper's ENU (x east, y north, z up) to MAVLink's
LOCAL_NED (x north, y east, z down), and geodetic <-> local NED about an
origin.

The geodetic projection is the azimuthal equidistant one PX4 uses for its
local frame (PX4 src/lib/geo: map_projection_project / _reproject), so a
lat/lon we convert lands where PX4 would put it in LOCAL_POSITION_NED.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TypeAlias, overload

import numpy as np
from numpy.typing import ArrayLike, NDArray

EARTH_RADIUS_M = 6371000.0  # PX4 CONSTANTS_RADIUS_OF_EARTH

# GeoOrigin's conversions take scalars or arrays: a scalar in gives a float out.
Coordinate: TypeAlias = "float | NDArray[np.float64]"
Coordinates: TypeAlias = "tuple[Coordinate, Coordinate, Coordinate]"


def enu_to_ned(east: float, north: float, up: float) -> tuple[float, float, float]:
    return north, east, -up


def ned_to_enu(north: float, east: float, down: float) -> tuple[float, float, float]:
    return east, north, -down


@dataclass(frozen=True)
class GeoOrigin:
    """The local frame's origin: degrees and metres above mean sea level."""
    lat_deg: float
    lon_deg: float
    alt_m: float = 0.0

    @overload
    def to_ned(self, lat_deg: float, lon_deg: float,
               alt_m: float | None = None) -> tuple[float, float, float]: ...
    @overload
    def to_ned(self, lat_deg: ArrayLike, lon_deg: ArrayLike,
               alt_m: ArrayLike | None = None) -> Coordinates: ...

    def to_ned(self, lat_deg: ArrayLike, lon_deg: ArrayLike, alt_m: ArrayLike | None = None) -> Coordinates:
        """Geodetic -> (north, east, down) metres. Works on scalars and arrays."""
        lat0, lon0 = math.radians(self.lat_deg), math.radians(self.lon_deg)
        lat, lon = np.radians(lat_deg), np.radians(lon_deg)
        sin_lat0, cos_lat0 = math.sin(lat0), math.cos(lat0)
        sin_lat, cos_lat = np.sin(lat), np.cos(lat)
        cos_dlon = np.cos(lon - lon0)
        cos_c = np.clip(sin_lat0 * sin_lat + cos_lat0 * cos_lat * cos_dlon, -1.0, 1.0)
        c = np.arccos(cos_c)
        sin_c = np.sin(c)
        k = np.where(np.abs(sin_c) > 1e-12, c / np.where(sin_c == 0, 1, sin_c), 1.0)
        north = k * (cos_lat0 * sin_lat - sin_lat0 * cos_lat * cos_dlon) * EARTH_RADIUS_M
        east = k * cos_lat * np.sin(lon - lon0) * EARTH_RADIUS_M
        down = 0.0 if alt_m is None else self.alt_m - np.asarray(alt_m, dtype=float)
        return _scalar(north), _scalar(east), _scalar(down)

    @overload
    def to_geodetic(self, north_m: float, east_m: float,
                    down_m: float = 0.0) -> tuple[float, float, float]: ...
    @overload
    def to_geodetic(self, north_m: ArrayLike, east_m: ArrayLike, down_m: ArrayLike = 0.0) -> Coordinates: ...

    def to_geodetic(self, north_m: ArrayLike, east_m: ArrayLike, down_m: ArrayLike = 0.0) -> Coordinates:
        """(north, east, down) metres -> (lat_deg, lon_deg, alt_m)."""
        lat0, lon0 = math.radians(self.lat_deg), math.radians(self.lon_deg)
        x = np.asarray(north_m, dtype=float) / EARTH_RADIUS_M
        y = np.asarray(east_m, dtype=float) / EARTH_RADIUS_M
        c = np.hypot(x, y)
        sin_c, cos_c = np.sin(c), np.cos(c)
        safe_c = np.where(c == 0, 1.0, c)
        lat = np.where(c == 0, lat0,
                       np.arcsin(cos_c * math.sin(lat0) + x * sin_c * math.cos(lat0) / safe_c))
        lon = np.where(c == 0, lon0,
                       lon0 + np.arctan2(y * sin_c,
                                         c * math.cos(lat0) * cos_c - x * math.sin(lat0) * sin_c))
        alt = self.alt_m - np.asarray(down_m, dtype=float)
        return _scalar(np.degrees(lat)), _scalar(np.degrees(lon)), _scalar(alt)


def _scalar(value: ArrayLike) -> Coordinate:
    array = np.asarray(value)
    return float(array) if array.ndim == 0 else array
