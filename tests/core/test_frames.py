import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from companion.core.frames import GeoOrigin, enu_to_ned, ned_to_enu

ORIGIN = GeoOrigin(-19.5, 23.2, 950.0)  # Okavango delta


def test_climb_makes_down_negative():
    assert enu_to_ned(1.0, 2.0, 10.0) == (2.0, 1.0, -10.0)
    assert ned_to_enu(*enu_to_ned(1.0, 2.0, 10.0)) == (1.0, 2.0, 10.0)


def test_one_degree_north_is_about_111_km():
    north, east, down = ORIGIN.to_ned(-18.5, 23.2, 950.0)
    assert abs(north - 111195) < 5 and abs(east) < 1e-6 and down == 0.0


def test_altitude_above_origin_is_negative_down():
    assert ORIGIN.to_ned(-19.5, 23.2, 1000.0)[2] == -50.0


@given(st.floats(-3000, 3000), st.floats(-3000, 3000), st.floats(-200, 200))
def test_geodetic_round_trip_within_a_millimetre(north, east, down):
    lat, lon, alt = ORIGIN.to_geodetic(north, east, down)
    n2, e2, d2 = ORIGIN.to_ned(lat, lon, alt)
    assert abs(n2 - north) < 1e-3 and abs(e2 - east) < 1e-3 and abs(d2 - down) < 1e-6


def test_arrays_convert_elementwise():
    north, east, _ = ORIGIN.to_ned(np.array([-19.5, -19.4]), np.array([23.2, 23.3]))
    assert north.shape == (2,) and north[0] == 0.0 and north[1] > 11000
