"""companion.logs.trajectory: the flown track in local NED that replay works on."""

import math

import pytest

from companion.core.errors import InvalidInput
from companion.core.frames import EARTH_RADIUS_M, GeoOrigin
from companion.logs.trajectory import MULTICOPTER_MAV_TYPES, LogStats, Trajectory, from_geodetic, mav_type_name

STATS = LogStats(format="tlog", packets=4)


def square(**kwargs) -> Trajectory:
    """A 10 m square at 5 m height, one side every 10 s."""
    fields = dict(time_s=[0, 10, 20, 30, 40], north_m=[0, 10, 10, 0, 0], east_m=[0, 0, 10, 10, 0],
                  down_m=[-5, -5, -5, -5, -5], source="test", stats=STATS)
    fields.update(kwargs)
    return Trajectory(**fields)


def test_duration_is_first_to_last_sample():
    assert square().duration_s == 40.0


def test_extent_spans_the_samples():
    e = square().extent()
    assert (e.north_min_m, e.north_max_m, e.east_min_m, e.east_max_m) == (0, 10, 0, 10)
    assert (e.down_min_m, e.down_max_m) == (-5, -5)
    assert e.north_span_m == e.east_span_m == 10 and e.height_span_m == 0


def test_path_length_of_a_square_is_its_perimeter():
    assert square().path_length_m() == pytest.approx(40.0)


def test_at_interpolates_linearly_between_samples_and_holds_the_ends():
    t = square()
    assert t.at(5.0) == pytest.approx([5.0, 0.0, -5.0])
    assert t.at(25.0) == pytest.approx([5.0, 10.0, -5.0])
    assert t.at([-100.0, 1000.0]).tolist() == [[0, 0, -5], [0, 0, -5]]


def test_positions_are_an_n_by_3_north_east_down_array():
    p = square().positions_ned()
    assert p.shape == (5, 3) and p[1].tolist() == [10, 0, -5]


def test_arrays_are_read_only_so_a_trajectory_cannot_change_under_a_report():
    t = square()
    with pytest.raises(ValueError):
        t.north_m[0] = 99.0


def test_times_must_not_go_backwards():
    with pytest.raises(InvalidInput, match="time_s"):
        square(time_s=[0, 10, 5, 30, 40])


def test_a_nan_position_is_rejected_naming_the_axis():
    with pytest.raises(InvalidInput, match="east_m"):
        square(east_m=[0, 0, math.nan, 10, 0])


def test_axes_must_match_the_time_length():
    with pytest.raises(InvalidInput, match="down_m"):
        square(down_m=[-5, -5])


def test_an_empty_trajectory_is_rejected():
    with pytest.raises(InvalidInput, match="at least one sample"):
        Trajectory(time_s=[], north_m=[], east_m=[], down_m=[], source="t", stats=STATS)


def test_max_gap_finds_the_longest_hole():
    assert square(time_s=[0, 1, 2, 50, 51]).max_gap_s() == 48.0


def test_first_fix_becomes_the_origin_of_a_geodetic_track():
    # Given two GPS fixes, the second 0.001 deg of latitude north (R * radians(0.001)) and 10 m higher
    # When a track is made of them with no origin given
    t = from_geodetic([0, 1], [-35.0, -34.999], [149.0, 149.0], [600.0, 610.0], source="gps", stats=STATS)

    # Then the first fix is the origin, and the second lies north of it and up: down is negative
    assert t.origin == GeoOrigin(-35.0, 149.0, 600.0)
    assert t.north_m == pytest.approx([0.0, EARTH_RADIUS_M * math.radians(0.001)], abs=1e-6)
    assert t.east_m == pytest.approx([0.0, 0.0], abs=1e-6)
    assert t.down_m.tolist() == [0.0, -10.0]          # 10 m higher is 10 m up: down is negative


def test_geodetic_track_about_a_given_home_and_an_explicit_down():
    # Given a home 20 m below the fixes
    home = GeoOrigin(-35.0, 149.0, 580.0)

    # When a track is made about it
    t = from_geodetic([0], [-35.0], [149.0], [600.0], origin=home, source="gps", stats=STATS)

    # Then heights are measured from home
    assert t.down_m.tolist() == [-20.0]

    # And a down given explicitly is taken as it is
    t = from_geodetic([0], [-35.0], [149.0], [600.0], origin=home, down_m=[-3.0], source="gps", stats=STATS)
    assert t.down_m.tolist() == [-3.0]


@pytest.mark.parametrize("mav_type, multicopter", [
    (2, True), (13, True), (14, True), (15, True), (3, True),      # quad, hexa, octo, tri, coaxial
    (1, False), (4, False), (10, False), (22, False), (20, False),  # fixed wing, heli, rover, VTOLs
])
def test_only_multirotors_count_as_multicopters(mav_type, multicopter):
    assert (mav_type in MULTICOPTER_MAV_TYPES) is multicopter


def test_mav_type_names_print_known_types_by_name_and_others_by_number():
    assert mav_type_name(1) == "FIXED_WING"
    assert mav_type_name(22) == "VTOL_FIXEDROTOR"
    assert mav_type_name(200) == "MAV_TYPE 200"


def test_samples_out_of_time_order_are_sorted_with_a_warning():
    # When samples come out of time order
    t = Trajectory.from_samples([0, 2, 1, 3], [0, 2, 1, 3], [0, 0, 0, 0], [0, 0, 0, 0],
                                vn_m_s=[0, 20, 10, 30], source="test", stats=STATS)

    # Then they are sorted, with their velocities, and a warning says so
    assert t.time_s.tolist() == [0, 1, 2, 3] and t.north_m.tolist() == [0, 1, 2, 3]
    assert t.vn_m_s.tolist() == [0, 10, 20, 30]
    assert any("out of time order" in w for w in t.warnings)


def test_samples_in_order_build_without_a_warning():
    t = Trajectory.from_samples([0, 1, 1, 2], [0, 1, 2, 3], [0] * 4, [0] * 4, source="test", stats=STATS)
    assert t.north_m.tolist() == [0, 1, 2, 3] and t.warnings == ()
