"""Guidance: a carrot along the plan at cruise speed, the approach protocol
inside caution rings (slow, never descend, no altitude change near animals),
yaw modes, and a geofence/max-speed clamp no setpoint escapes."""

import math
from dataclasses import replace

import numpy as np
import pytest

from companion.core.config import GeofenceConfig, GuidanceConfig
from companion.core.grid import GridSpec
from companion.core.guidance import POSITION_GAIN_PER_S, Guidance, VehicleState
from companion.core.planner import Plan
from companion.core.prediction import animal_zones
from companion.core.species import Species, SpeciesTable
from companion.core.tracks import PredictedAnimal

ELK = Species("elk", alert_radius_m=20.0, min_altitude_m=60.0, max_approach_speed_m_s=2.0,
              provenance="test", confidence="high")               # caution ring 40 m
SPECIES = SpeciesTable({"elk": ELK})
FENCE = GeofenceConfig(north_min_m=-500, north_max_m=500, east_min_m=-500, east_max_m=500,
                       altitude_min_m=0, altitude_max_m=100)
CFG = GuidanceConfig(cruise_speed_m_s=5.0, max_speed_m_s=8.0, lookahead_m=10.0, lead_time_s=0.1,
                     acceptance_radius_m=2.0, approach_speed_fraction=0.8, max_accel_m_s2=1.5,
                     max_climb_m_s=2.0, max_descent_m_s=1.0, geofence=FENCE)
STANDOFF_M = 100.0
ALT = -40.0


def guidance(cfg: GuidanceConfig = CFG) -> Guidance:
    return Guidance(cfg, standoff_m=STANDOFF_M)


def elk(north, east, key=1):
    return PredictedAnimal(0.0, north, east, 0.0, key=(0, key), species="elk", confidence=1.0,
                           sigma_m=0.0, sigma_growth_m_s=0.0, age_s=0.0)


def plan(points, animals=(), *, substituted=False) -> Plan:
    """A hand-made plan through `points` (north, east, down)."""
    pts = np.array(points, dtype=float)
    zones = animal_zones(list(animals), SPECIES, flight_down_m=float(pts[-1, 2]), group_link_m=0.0)
    grid = GridSpec(-500, -500, 1.0, 1000, 1000)
    end = tuple(float(v) for v in pts[-1])
    return Plan(0.0, pts, np.zeros((0, 2), dtype=np.int64), grid, grid.empty(), False, substituted, False,
                end, end, float(np.hypot(*np.diff(pts[:, :2], axis=0).T).sum()), 0, zones, ())


def at(north, east, down=ALT, vn=0.0, ve=0.0, yaw=None) -> VehicleState:
    return VehicleState(0.0, north, east, down, vn, ve, 0.0, yaw)


def speed3(sp) -> float:
    return math.sqrt(sp.v_north_m_s ** 2 + sp.v_east_m_s ** 2 + sp.v_down_m_s ** 2)


def test_on_an_open_path_the_setpoint_moves_along_it_at_cruise_speed():
    # When the vehicle follows an open straight path
    out = guidance().follow(plan([(0, 0, ALT), (0, 200, ALT)]), at(0, 20), 0.0)

    # Then the setpoint moves along it at cruise speed, a lead time ahead of the vehicle
    sp = out.setpoint
    assert (sp.v_north_m_s, sp.v_east_m_s) == pytest.approx((0.0, 5.0))
    assert (sp.north_m, sp.east_m) == pytest.approx((0.0, 20.5))      # speed × lead_time ahead
    assert out.limited_by == "cruise" and not out.at_end


def test_feed_forward_points_at_the_carrot_so_the_vehicle_rejoins_the_path():
    # When the vehicle is 3 m off a straight path
    sp = guidance().follow(plan([(0, 0, ALT), (0, 200, ALT)]), at(3.0, 20), 0.0).setpoint

    # Then its velocity points back toward the line and onward, at cruise speed
    assert sp.v_north_m_s < 0 < sp.v_east_m_s                    # back toward the line, onward
    assert math.hypot(sp.v_north_m_s, sp.v_east_m_s) == pytest.approx(5.0)


def test_vehicle_brakes_to_a_stop_at_the_end_and_reports_arrival():
    # Given a 100 m path
    g = guidance()
    path = plan([(0, 0, ALT), (0, 100, ALT)])

    # When the vehicle is 3 m from its end
    near = g.follow(path, at(0, 97), 0.0)

    # Then it brakes as hard as its acceleration limit allows to stop there
    assert near.limited_by == "path_end" and near.speed_limit_m_s == pytest.approx(math.sqrt(2 * 1.5 * 3))

    # And when it is at the end, it has arrived, and stops on the end point
    done = g.follow(path, at(0, 99.5), 0.0)
    assert done.arrived and not done.waiting
    assert (done.setpoint.north_m, done.setpoint.east_m) == (0.0, 100.0)
    assert speed3(done.setpoint) == 0.0


def test_when_the_goal_is_in_a_zone_guidance_waits_at_the_safe_point():
    # Given a plan whose goal was in a zone, ending at the nearest safe point instead
    path = plan([(0, 0, ALT), (0, 60, ALT)], substituted=True)

    # When the vehicle reaches that point
    out = guidance().follow(path, at(0, 59.0), 0.0)

    # Then it waits there, still, and has not arrived
    assert out.waiting and not out.arrived
    assert speed3(out.setpoint) == 0.0 and out.setpoint.east_m == 60.0


class TestCautionRing:
    def test_inside_a_ring_the_safe_point_is_approached_no_faster_than_the_rings_cap(self):
        # Given a drone hovering in an elk's caution ring 1.9 m short of the safe point it waits at
        # (within the acceptance radius: the plan is at its end, nothing more to fly)
        path = plan([(0, 0, ALT), (0, 61.9, ALT)], [elk(30, 60)], substituted=True)

        # When guidance holds it there
        out = guidance().follow(path, at(0, 60.0), 0.0)

        # Then the position setpoint lies no farther off than the autopilot's position gain
        # turns into the ring's speed cap (the autopilot flies gain x error on top of the feed-forward)
        cap = ELK.max_approach_speed_m_s * CFG.approach_speed_fraction
        assert out.waiting and speed3(out.setpoint) == 0.0
        offset = math.hypot(out.setpoint.north_m - 0.0, out.setpoint.east_m - 60.0)
        assert 0.0 < offset <= cap / POSITION_GAIN_PER_S + 1e-9
        # And outside every ring the same wait points at the safe point itself
        far = guidance().follow(plan([(0, 0, ALT), (0, 61.9, ALT)], substituted=True), at(0, 60.0), 0.0)
        assert far.setpoint.east_m == pytest.approx(61.9)

    def test_speed_inside_a_caution_ring_is_capped_below_the_species_max_approach_speed(self):
        # Given a path that passes 30 m from an elk, whose caution ring is 40 m
        path = plan([(0, 0, ALT), (0, 200, ALT)], [elk(30, 100)])

        # When the vehicle is inside the ring
        out = guidance().follow(path, at(0, 100), 0.0)               # 30 m from the elk, ring 40 m

        # Then the caution ring caps its speed below the elk's approach speed
        assert out.limited_by == "caution_ring"
        assert speed3(out.setpoint) <= 0.8 * ELK.max_approach_speed_m_s + 1e-9

    def test_vehicle_is_already_slow_where_it_enters_the_ring(self):
        # Given a path straight through an elk's caution ring
        path = plan([(0, 0, ALT), (0, 200, ALT)], [elk(0, 100)])

        # When the vehicle is on the ring's edge (40 m away)
        edge = guidance().follow(path, at(0, 60), 0.0)

        # Then the braking curve has already reached the cap
        assert speed3(edge.setpoint) <= 1.6 + 1e-9

        # And farther out it is slowed enough to brake to the cap by the edge
        far = guidance().follow(path, at(0, 20), 0.0)
        assert speed3(far.setpoint) <= math.sqrt(1.6 ** 2 + 2 * 1.5 * 40.0) + 1e-9

    def test_a_path_round_the_ring_just_outside_it_is_flown_at_cruise(self):
        # Given a path passing a standing elk 5 m outside its 40 m caution ring
        path = plan([(0, 0, ALT), (0, 200, ALT)], [elk(45, 100)])

        # When the vehicle flies past it, nearest to the ring and on the way there
        passing = [guidance().follow(path, at(0, east), 0.0) for east in (80, 90, 100, 110)]

        # Then nothing slows it: the path never enters the ring (a radial braking curve
        # would cut it to sqrt(1.6^2 + 2 x 1.5 x 5) = 4.2 m/s beside the ring)
        assert all(out.limited_by == "cruise" and speed3(out.setpoint) == pytest.approx(5.0) for out in passing)

    def test_an_animal_walking_at_the_vehicle_slows_it_before_its_ring_can_close_on_it(self):
        # Given the same pass 3 m outside the ring of an elk that stands, and of one walking at the path
        standing = plan([(0, 0, ALT), (0, 200, ALT)], [elk(43, 100)])
        walker = PredictedAnimal(0.0, 43.0, 100.0, 0.0, -2.0, 0.0, 0.0, key=(0, 1), species="elk",
                                 confidence=1.0, sigma_m=0.0, sigma_growth_m_s=0.0, age_s=0.0)
        walking = plan([(0, 0, ALT), (0, 200, ALT)], [walker])

        # When the vehicle is abeam of each
        calm, wary = guidance().follow(standing, at(0, 100), 0.0), guidance().follow(walking, at(0, 100), 0.0)

        # Then beside the standing one it cruises; beside the walker it is no faster than the ring's
        # speed plus what it can shed before a ring closing at 2 m/s covers the 3 m: 1.6 + 1.5 x 3 / 2
        assert speed3(calm.setpoint) == pytest.approx(5.0)
        assert wary.limited_by == "caution_ring" and speed3(wary.setpoint) <= 1.6 + 1.5 * 3.0 / 2.0 + 1e-9

    def test_never_descends_inside_a_caution_ring(self):
        # Given a plan that wants 10 m lower, and the vehicle inside the ring, far from the standoff rule's reach
        # (standoff 0 here), so only the ring can stop the descent
        g = Guidance(CFG, standoff_m=0.0)
        path = plan([(0, 0, ALT), (0, 200, ALT + 10.0)], [elk(30, 100)])

        # When the vehicle follows it
        out = g.follow(path, at(0, 100), 0.0)

        # Then it does not descend, and says it held its altitude
        assert out.setpoint.v_down_m_s <= 0.0 and out.setpoint.down_m <= ALT
        assert out.altitude_held

    def test_climbing_inside_the_ring_counts_against_the_speed_cap(self):
        # Given a plan that climbs 20 m, and the vehicle inside an elk's caution ring
        g = Guidance(CFG, standoff_m=0.0)
        path = plan([(0, 0, ALT), (0, 200, ALT - 20.0)], [elk(30, 100)])

        # When the vehicle follows it
        sp = g.follow(path, at(0, 100), 0.0).setpoint

        # Then it climbs, but within the speed cap
        assert sp.v_down_m_s < 0                                      # climbing is allowed ...
        assert speed3(sp) <= 1.6 + 1e-9                               # ... within the cap

    def test_every_state_near_animals_respects_cap_and_no_descent(self):
        # Given a path past two elk
        rng = np.random.default_rng(3)
        animals = [elk(30, 100, key=1), elk(-50, 150, key=2)]
        path = plan([(0, 0, ALT), (0, 120, ALT + 5), (0, 220, ALT + 10)], animals)

        # When the vehicle is at 300 random places and heights near them
        for _ in range(300):
            n, e = rng.uniform(-60, 60), rng.uniform(0, 220)
            d = ALT + rng.uniform(-10, 10)
            # Then it never flies over the top speed, and inside a ring never over the approach speed nor down
            sp = guidance().follow(path, at(n, e, d), 0.0).setpoint     # arriving there: no altitude held yet
            near = min(math.hypot(n - a.north_m, e - a.east_m) for a in animals)
            assert speed3(sp) <= CFG.max_speed_m_s + 1e-9
            if near < ELK.caution_radius_m:
                assert speed3(sp) <= ELK.max_approach_speed_m_s
                assert sp.v_down_m_s <= 0.0 and sp.down_m <= d + 1e-9


class TestHeldAltitude:
    """Near animals the altitude held is the one the vehicle had when it came near,
    never the one it is measured at: a setpoint at the measured altitude would keep
    every upward wobble."""

    def test_upward_wobbles_inside_a_ring_are_not_kept(self):
        # Given a vehicle holding its plan's altitude inside an elk's caution ring
        g = guidance()
        path = plan([(0, 0, ALT), (0, 0, ALT)], [elk(30, 0)])
        g.follow(path, at(0, 0, ALT), 0.0)

        # When gusts lift it 0.3 m at a time, 20 times (each within altitude_tolerance_m)
        downs = [g.follow(path, at(0, 0, ALT - 0.3 * k), 0.1 * k).setpoint.down_m for k in range(1, 21)]

        # Then every setpoint holds the altitude it came in at, 6 m below where it was lifted to
        assert downs == [ALT] * 20

    def test_a_climb_allowed_inside_a_ring_raises_the_held_altitude_and_a_sag_never_lowers_it(self):
        # Given a vehicle inside an elk's ring but beyond the climb standoff (0 here), below its plan
        g = Guidance(CFG, standoff_m=0.0)
        path = plan([(0, 0, ALT + 5.0), (0, 0, ALT)], [elk(30, 0)])

        # When it climbs to the plan's altitude, then a downdraft makes it sag 2 m
        climbing = g.follow(path, at(0, 0, ALT + 5.0), 0.0).setpoint
        g.follow(path, at(0, 0, ALT), 1.0)
        sagged = g.follow(path, at(0, 0, ALT + 2.0), 2.0).setpoint

        # Then it climbed, and after the sag it is sent back up to the plan's altitude, not held low
        assert climbing.v_down_m_s < 0
        assert sagged.down_m <= ALT + 1e-9

    def test_away_from_animals_the_held_altitude_is_forgotten(self):
        # Given a vehicle that held 40 m beside an elk
        g = guidance()
        g.follow(plan([(0, 0, ALT), (0, 0, ALT + 10.0)], [elk(30, 0)]), at(0, 0, ALT), 0.0)

        # When the elk is gone and the plan descends 10 m
        out = g.follow(plan([(0, 0, ALT), (0, 0, ALT + 10.0)]), at(0, 0, ALT), 5.0)

        # Then it descends
        assert out.setpoint.v_down_m_s > 0 and not out.altitude_held


class TestAltitudeStandoff:
    def test_altitude_changes_wait_until_every_animal_is_beyond_the_standoff(self):
        # Given a plan that climbs 30 m, and an elk 80 m away, within the 100 m standoff
        path = plan([(0, 0, -10.0), (0, 500, ALT)], [elk(0, 80)])

        # When the vehicle follows it
        near = guidance().follow(path, at(0, 0, -10.0), 0.0)           # elk 80 m away < 100 m

        # Then it holds its altitude
        assert near.altitude_held
        assert near.setpoint.down_m == -10.0 and near.setpoint.v_down_m_s == 0.0

    def test_away_from_animals_the_vehicle_climbs_at_a_limited_rate(self):
        # Given a plan that climbs 30 m, and the only elk 300 m away
        path = plan([(0, 0, -10.0), (0, 500, ALT)], [elk(0, 300)])

        # When the vehicle follows it
        out = guidance().follow(path, at(0, 0, -10.0), 0.0)

        # Then it climbs at its climb-rate limit toward the plan's altitude
        assert not out.altitude_held
        assert out.setpoint.v_down_m_s == pytest.approx(-CFG.max_climb_m_s)
        assert -10.0 > out.setpoint.down_m >= ALT

    def test_descent_away_from_animals_is_limited_by_max_descent(self):
        # When the vehicle follows a plan down 30 m, away from animals
        out = guidance().follow(plan([(0, 0, ALT), (0, 500, -10.0)]), at(0, 0, ALT), 0.0)

        # Then it descends at its descent-rate limit
        assert out.setpoint.v_down_m_s == pytest.approx(CFG.max_descent_m_s)


class TestYaw:
    def test_along_track_yaw_is_the_heading_of_motion(self):
        # When the vehicle follows a path north-east
        sp = guidance().follow(plan([(0, 0, ALT), (100, 100, ALT)]), at(0, 0), 0.0).setpoint

        # Then it faces north-east
        assert sp.yaw_rad == pytest.approx(math.pi / 4)

    def test_toward_animal_yaw_points_at_the_nearest_animal(self):
        # Given yaw toward animals, and two elk, the nearest due south
        g = guidance(replace(CFG, yaw_mode="toward_animal"))
        path = plan([(0, 0, ALT), (0, 300, ALT)], [elk(-100, 50, key=1), elk(300, 300, key=2)])

        # When the vehicle follows the path
        sp = g.follow(path, at(0, 50), 0.0).setpoint

        # Then it faces the nearest elk
        assert sp.yaw_rad == pytest.approx(math.pi)                   # due south

    def test_toward_animal_without_animals_falls_back_to_along_track(self):
        # Given yaw toward animals, and no animal
        g = guidance(replace(CFG, yaw_mode="toward_animal"))

        # When the vehicle follows a path east
        sp = g.follow(plan([(0, 0, ALT), (0, 300, ALT)]), at(0, 50), 0.0).setpoint

        # Then it faces along the path
        assert sp.yaw_rad == pytest.approx(math.pi / 2)

    def test_standing_still_keeps_the_current_yaw(self):
        # When the vehicle stands at the end of its path
        out = guidance().follow(plan([(0, 0, ALT), (0, 100, ALT)]), at(0, 100, yaw=1.0), 0.0)

        # Then it keeps its heading
        assert out.setpoint.yaw_rad == 1.0


class TestClamp:
    def test_setpoints_never_leave_the_geofence_box(self):
        # Given a small geofence, 30 m high at most
        g = guidance(replace(CFG, geofence=GeofenceConfig(north_min_m=-10, north_max_m=10, east_min_m=0,
                                                          east_max_m=50, altitude_min_m=5, altitude_max_m=30)))

        # When the vehicle at the fence wall follows a path that leads out, 40 m up
        out = g.follow(plan([(0, 0, ALT), (0, 200, ALT)]), at(0, 50, -30.0), 0.0).setpoint

        # Then the setpoint stays on the wall with no push outward, and at the fence's ceiling
        assert out.east_m == 50.0 and out.v_east_m_s == 0.0          # at the wall, no push outward
        assert out.down_m == -30.0                                    # 40 m wanted, 30 m allowed

    def test_clamp_limits_speed_and_vertical_rates(self):
        # Given a setpoint far over every speed limit
        g = guidance()
        from companion.core.messages import Setpoint

        # When guidance clamps it
        sp = g.clamp(Setpoint(0.0, 0.0, 0.0, ALT, 30.0, 40.0, -9.0))

        # Then its speed and its climb are within the limits
        assert math.hypot(sp.v_north_m_s, sp.v_east_m_s) <= CFG.max_speed_m_s
        assert speed3(sp) <= CFG.max_speed_m_s + 1e-9
        assert sp.v_down_m_s >= -CFG.max_climb_m_s

    def test_cruise_above_max_speed_is_limited(self):
        # Given a cruise speed asked above the top speed
        g = Guidance(replace(CFG, cruise_speed_m_s=8.0, max_speed_m_s=8.0), cruise_speed_m_s=12.0)

        # When the vehicle follows a path
        sp = g.follow(plan([(0, 0, ALT), (0, 500, ALT)]), at(0, 10), 0.0).setpoint

        # Then it flies at the top speed
        assert speed3(sp) == pytest.approx(8.0)

    def test_a_10_m_s_survey_is_commanded_at_10_m_s_on_an_open_straight_leg(self):
        # Given the default guidance limits (max_speed_m_s 12, PX4's MPC_XY_VEL_MAX) and a 10 m/s cruise
        g = Guidance(replace(GuidanceConfig(), geofence=FENCE), standoff_m=STANDOFF_M, cruise_speed_m_s=10.0)

        # When the vehicle follows an open straight 500 m leg, far from its end
        out = g.follow(plan([(0, 0, ALT), (0, 500, ALT)]), at(0, 20), 0.0)

        # Then it is commanded along the leg at 10 m/s, limited by nothing but the cruise speed
        assert (out.setpoint.v_north_m_s, out.setpoint.v_east_m_s) == pytest.approx((0.0, 10.0))
        assert out.limited_by == "cruise"

    def test_hold_is_zero_velocity_at_the_vehicle_or_a_given_point_inside_the_fence(self):
        # When the vehicle holds
        g = guidance()
        # Then it holds still where it is, at its heading
        sp = g.hold(at(5, 6, yaw=0.3), 2.0)
        assert (sp.north_m, sp.east_m, sp.down_m, sp.yaw_rad) == (5, 6, ALT, 0.3)
        assert speed3(sp) == 0.0 and sp.time_s == 2.0

        # And a hold point outside the fence is moved inside it
        outside = g.hold(at(5, 6), 2.0, point_ned=(900, 0, ALT))
        assert outside.north_m == 500.0


def test_closing_on_a_keep_out_slows_so_the_vehicle_could_stop_before_its_edge():
    # Given a path that heads straight at the elk (a stale plan), and the vehicle 5 m from its keep-out's edge
    g = Guidance(replace(CFG, approach_speed_fraction=1.0), standoff_m=STANDOFF_M)
    big = Species("elk", alert_radius_m=20.0, min_altitude_m=60.0, max_approach_speed_m_s=8.0,
                  caution_radius_m=20.0, provenance="test", confidence="high")
    zones = animal_zones([elk(0, 100)], SpeciesTable({"elk": big}), flight_down_m=ALT, group_link_m=0.0)

    # When the vehicle follows it
    out = g.follow(plan([(0, 0, ALT), (0, 200, ALT)]), at(0, 75), 0.0, zones=zones)

    # Then it slows so it could stop before the edge
    assert out.limited_by == "keep_out"
    assert out.speed_limit_m_s == pytest.approx(math.sqrt(2 * 1.5 * 5.0))

    # And far from the elk it flies at speed
    assert speed3(g.follow(plan([(0, 0, ALT), (0, 200, ALT)]), at(0, 120), 0.0, zones=zones).setpoint) > 4.9


def test_non_finite_vehicle_state_is_a_typed_error():
    with pytest.raises(ValueError, match="vehicle"):
        guidance().follow(plan([(0, 0, ALT), (0, 10, ALT)]), at(math.nan, 0), 0.0)


class TestCommandSmoothing:
    def test_a_replan_that_flips_the_direction_turns_the_command_at_max_accel(self):
        # Given a vehicle flying east
        g = guidance()
        east = plan([(0, 0, ALT), (0, 200, ALT)])
        north = plan([(0, 20, ALT), (200, 20, ALT)])

        # When the next plan turns it north
        first = g.follow(east, at(0, 20), 0.0).setpoint
        second = g.follow(north, at(0, 20), 0.05).setpoint

        # Then the command turns at the acceleration limit, not at once
        change = math.hypot(second.v_north_m_s - first.v_north_m_s, second.v_east_m_s - first.v_east_m_s)
        assert change == pytest.approx(CFG.max_accel_m_s2 * 0.05)

    def test_the_speed_limit_holds_at_once_even_while_the_command_turns(self):
        # Given a vehicle flying 5 m/s east
        g = guidance()
        g.follow(plan([(0, 0, ALT), (0, 200, ALT)]), at(0, 20), 0.0)          # 5 m/s east

        # When the next plan puts it inside a caution ring
        inside = plan([(0, 0, ALT), (0, 200, ALT)], [elk(30, 40)])           # now inside a ring

        # Then the ring's speed cap holds at once, while the command turns
        sp = g.follow(inside, at(0, 20), 0.05).setpoint
        assert speed3(sp) <= 1.6 + 1e-9

    def test_a_stale_last_command_is_forgotten(self):
        # Given a vehicle that flew east 5 s ago
        g = guidance()
        g.follow(plan([(0, 0, ALT), (0, 200, ALT)]), at(0, 20), 0.0)

        # When the next plan says north
        sp = g.follow(plan([(0, 20, ALT), (200, 20, ALT)]), at(0, 20), 5.0).setpoint

        # Then it flies north at cruise speed at once: the old command is forgotten
        assert (sp.v_north_m_s, sp.v_east_m_s) == pytest.approx((5.0, 0.0))

    def test_after_a_hold_the_command_starts_from_rest(self):
        # Given a vehicle that held still
        g = guidance()
        g.hold(at(0, 20), 0.0)

        # When it follows a path
        sp = g.follow(plan([(0, 0, ALT), (0, 200, ALT)]), at(0, 20), 0.1).setpoint

        # Then its command grows from rest at the acceleration limit
        assert math.hypot(sp.v_north_m_s, sp.v_east_m_s) == pytest.approx(CFG.max_accel_m_s2 * 0.1)


def test_rings_are_widened_by_the_buffer_and_the_tracks_uncertainty():
    # Given a 5 m ring buffer, and an elk tracked with 4 m of uncertainty:
    # its 40 m ring + 5 m buffer + 2 x 4 m sigma = 53 m
    g = Guidance(CFG, standoff_m=STANDOFF_M, ring_buffer_m=5.0, sigma_scale=2.0)
    noisy = PredictedAnimal(0.0, 0.0, 100.0, 0.0, key=(0, 1), species="elk", confidence=1.0,
                            sigma_m=4.0, sigma_growth_m_s=0.0, age_s=0.0)
    path = plan([(0, 0, ALT), (0, 200, ALT)], [noisy])

    # When the vehicle is 50 m from the elk
    out = g.follow(path, at(0, 50), 0.0)

    # Then the approach speed already applies
    assert out.limited_by == "caution_ring" and speed3(out.setpoint) <= 1.6 + 1e-9


def test_the_yaw_command_turns_no_faster_than_the_yaw_rate_limit():
    # Given yaw toward animals, and a vehicle facing an elk due north
    g = guidance(replace(CFG, yaw_mode="toward_animal"))
    path = [(0, 0, ALT), (0, 300, ALT)]
    assert g.follow(plan(path, [elk(100, 50)]), at(0, 50), 0.0).setpoint.yaw_rad == pytest.approx(0.0)

    # When the animal to watch is now due south
    # Then the command turns at the yaw-rate limit, it does not flip
    step = math.radians(CFG.max_yaw_rate_deg_s) * 0.05
    yaws = [g.follow(plan(path, [elk(-100, 50)]), at(0, 50), 0.05 * k).setpoint.yaw_rad for k in range(1, 6)]
    assert [abs(y) for y in yaws] == pytest.approx([step * k for k in range(1, 6)])

    # And after a pause longer than the memory, the new heading is taken at once
    assert g.follow(plan(path, [elk(-100, 50)]), at(0, 50), 5.0).setpoint.yaw_rad == pytest.approx(math.pi)


def test_a_caution_ring_stays_in_force_for_a_while_after_its_track_drops_out():
    # Given a caution ring remembered for 3 s, and a vehicle inside it
    g = guidance(replace(CFG, ring_memory_s=3.0))
    path = [(0, 0, ALT), (0, 300, ALT)]
    assert speed3(g.follow(plan(path, [elk(30, 100)]), at(0, 100), 0.0).setpoint) <= 1.6 + 1e-9

    # When the detector loses the elk for a moment: no zone at all in the next plans
    for t in (0.5, 1.0, 2.9):
        out = g.follow(plan(path), at(0, 100), t)
        # Then the ring still caps the speed for 3 s
        assert out.limited_by == "caution_ring" and speed3(out.setpoint) <= 1.6 + 1e-9

    # And after that the vehicle cruises again
    assert g.follow(plan(path), at(0, 100), 3.5).limited_by == "cruise"
