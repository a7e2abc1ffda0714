"""What each flavor does with uploaded fences and rally points (sim.autopilot.geofence,
sim.autopilot.px4, sim.autopilot.ardupilot_fence): breach actions, rally-point RTL,
ArduPilot's OA Dijkstra round the exclusion circles, and the pre-arm checks.
Given a vehicle and a fence / When it flies or is asked to arm / Then ..."""

import math

import pytest

from sim.autopilot.ardupilot import ArduCopterLogic
from sim.autopilot.geofence import Circle, Geofence, Polygon
from sim.autopilot.modes import Mode
from sim.autopilot.params import params_for
from sim.autopilot.px4 import Px4Logic
from sim.physics.control_target import ControlTarget
from sim.physics.dynamics import QuadState

GROUND = QuadState.landed()
ELEPHANT = Circle(0.0, 300.0, 105.0)          # an exclusion circle on the way home from (0, 600)


def fly(logic, state, t0, t1, dt=0.02):
    """Move the vehicle to each target it is given (a perfect controller); returns the track."""
    track, t = [], t0
    while t < t1 - 1e-9:
        t += dt
        target = logic.update(t, state, dt)
        if target is not None and target.north_m is not None:
            state = QuadState(north_m=target.north_m, east_m=target.east_m, down_m=target.down_m,
                              yaw_rad=state.yaw_rad)
        track.append((t, logic.mode, state))
    return track


def airborne(logic, north=0.0, east=600.0, down=-40.0):
    fly(logic, GROUND, 0.0, 6.0)
    assert logic.arm(6.0, GROUND).accepted
    logic.has_taken_off = True
    return QuadState(north_m=north, east_m=east, down_m=down)


def px4(**overrides):
    return Px4Logic(params_for("px4", overrides))


def ardu(**overrides):
    return ArduCopterLogic(params_for("ardupilot", overrides))


def min_distance(track, circle):
    return min(math.hypot(s.north_m - circle.north_m, s.east_m - circle.east_m) for _, _, s in track)


# ---------------------------------------------------------------- geometry and Dijkstra

def test_breach_is_inside_an_exclusion_and_outside_an_inclusion():
    fence = Geofence(circles=[ELEPHANT], polygons=[Polygon(((-50, -50), (-50, 50), (50, 50), (50, -50)))])
    assert fence.breach_m(0.0, 300.0) == pytest.approx(105.0)
    assert fence.breach_m(0.0, 0.0) == pytest.approx(50.0)
    assert fence.breach_m(0.0, 150.0) == 0.0
    inclusion = Geofence(circles=[Circle(0.0, 0.0, 500.0, exclusion=False)])
    assert inclusion.breach_m(0.0, 600.0) == pytest.approx(100.0) and inclusion.breach_m(0, 0) == 0.0


def test_dijkstra_goes_round_an_exclusion_circle_by_its_hexagon_and_keeps_the_margin():
    fence = Geofence(circles=[ELEPHANT])
    path = fence.path_around((0.0, 600.0), (0.0, 0.0), margin_m=5.0)
    assert path[-1] == (0.0, 0.0) and len(path) >= 2
    legs = list(zip([(0.0, 600.0)] + path[:-1], path))
    from sim.autopilot.geofence import _segment_point_distance
    assert all(_segment_point_distance(a, b, (0.0, 300.0)) > 105.0 for a, b in legs)
    assert fence.path_around((200.0, 600.0), (200.0, 0.0), 5.0) == [(200.0, 0.0)]   # nothing in the way


def test_dijkstra_goes_round_an_exclusion_box():
    box = Polygon(((-100.0, 250.0), (-100.0, 350.0), (100.0, 350.0), (100.0, 250.0)))
    path = Geofence(polygons=[box]).path_around((0.0, 600.0), (0.0, 0.0), 5.0)
    assert len(path) >= 2 and path[-1] == (0.0, 0.0)
    assert all(abs(n) > 100.0 for n, _ in path[:-1])


# ---------------------------------------------------------------- PX4

def test_px4_a_return_the_user_chose_is_stopped_in_hold_at_the_exclusion_edge():
    # Given PX4 at (0, 600) with an exclusion circle between it and home, GF_ACTION Hold
    logic = px4(SIM_EKF_READY_T=1.0)
    state = airborne(logic)
    logic.fence = Geofence(circles=[ELEPHANT])

    # When the user selects Return (straight home: PX4 does not route round fences)
    assert logic.set_mode(6.0, state, Mode.RTL).accepted
    track = fly(logic, state, 6.0, 200.0)

    # Then the breach holds it just inside the circle's edge, a few metres in at most
    assert track[-1][1] is Mode.HOLD
    assert 95.0 < min_distance(track, ELEPHANT) < 105.0
    assert "geofence breached: hold" in [what for _, what, _ in logic.failsafes]


def test_px4_a_failsafe_return_is_not_stopped_by_a_geofence_hold():
    # Given an offboard-loss Return (a failsafe: more severe than the geofence's Hold)
    logic = px4(SIM_EKF_READY_T=1.0, COM_OBL_RC_ACT=3)
    state = airborne(logic)
    logic.fence = Geofence(circles=[ELEPHANT])
    logic.external_setpoint(6.0, ControlTarget(0.0, 600.0, -40.0))
    logic.stream_since_s = 4.0
    assert logic.set_mode(6.0, state, Mode.OFFBOARD).accepted
    track = fly(logic, state, 6.0, 150.0)

    # Then it flies straight through the zone, saying so
    assert track[-1][1] is Mode.RTL and min_distance(track, ELEPHANT) < 10.0
    assert "Geofence violated" in [text for _, text in logic.messages]


@pytest.mark.parametrize("action, mode", [(3, Mode.RTL), (5, Mode.LAND), (1, Mode.OFFBOARD)])
def test_px4_gf_action_picks_the_breach_mode(action, mode):
    logic = px4(SIM_EKF_READY_T=1.0, GF_ACTION=action)
    state = airborne(logic, east=300.0)           # already inside
    logic.external_setpoint(6.0, ControlTarget(0.0, 300.0, -40.0))
    logic.stream_since_s = 4.0
    assert logic.set_mode(6.0, state, Mode.OFFBOARD).accepted
    logic.fence = Geofence(circles=[ELEPHANT])
    logic.external_setpoint(6.1, ControlTarget(0.0, 300.0, -40.0))
    logic.update(6.3, state, 0.02)
    assert logic.mode is mode


def test_px4_return_goes_to_the_closest_of_home_and_the_rally_points():
    logic = px4(SIM_EKF_READY_T=1.0)
    state = airborne(logic, north=300.0, east=600.0)
    logic.rally_ned = [(350.0, 650.0), (-900.0, 0.0)]
    assert logic.set_mode(6.0, state, Mode.RTL).accepted
    track = fly(logic, state, 6.0, 200.0)
    end = track[-1][2]
    assert (round(end.north_m), round(end.east_m)) == (350, 650)


@pytest.mark.parametrize("cone_deg, climbs_to", [(45, 50.0), (0, 96.0)])
def test_px4_return_climbs_only_as_high_as_its_cone_allows_near_home(cone_deg, climbs_to):
    # Given PX4 50 m from home at 30 m, a 96 m return altitude
    logic = px4(SIM_EKF_READY_T=1.0, RTL_RETURN_ALT=96.0, RTL_CONE_ANG=cone_deg)
    state = airborne(logic, east=50.0, down=-30.0)
    assert logic.set_mode(6.0, state, Mode.RTL).accepted
    track = fly(logic, state, 6.0, 60.0)
    # Then with the default 45 deg cone it climbs to 50 m only (the distance), without one to 96 m
    assert -min(s.down_m for _, _, s in track) == pytest.approx(climbs_to, abs=0.6)


# ---------------------------------------------------------------- ArduPilot

def test_ardupilot_fence_brake_or_land_brakes_at_a_breach():
    logic = ardu(SIM_EKF_READY_T=1.0, FENCE_ENABLE=1, FENCE_TYPE=4, FENCE_ACTION=4)
    logic.fence = Geofence(circles=[ELEPHANT])
    state = airborne(logic, east=500.0)
    logic.set_mode(6.0, state, Mode.GUIDED)
    logic.external_setpoint(6.0, ControlTarget(0.0, 390.0, -40.0))      # just outside the circle
    fly(logic, state, 6.0, 30.0)
    logic.guided_target = ControlTarget(0.0, 300.0, -40.0)            # pushed in anyway
    track = fly(logic, QuadState(north_m=0.0, east_m=390.0, down_m=-40.0), 30.0, 60.0)
    assert track[-1][1] is Mode.BRAKE
    assert "Polygon fence breached" in [text for _, text in logic.messages]


def test_ardupilot_guided_refuses_a_target_inside_an_exclusion_zone():
    logic = ardu(SIM_EKF_READY_T=1.0, FENCE_ENABLE=1, FENCE_TYPE=4)
    logic.fence = Geofence(circles=[ELEPHANT])
    state = airborne(logic, east=500.0)
    logic.set_mode(6.0, state, Mode.GUIDED)
    logic.external_setpoint(6.0, ControlTarget(0.0, 450.0, -40.0))
    logic.external_setpoint(6.1, ControlTarget(0.0, 300.0, -40.0))
    assert logic.guided_target.east_m == 450.0 and logic.fence_refused_targets == 1


def test_ardupilot_rtl_with_dijkstra_flies_round_the_exclusion_circle_home():
    # Given OA_TYPE Dijkstra at boot, the zones fence on, an exclusion circle between vehicle and home
    logic = ardu(SIM_EKF_READY_T=1.0, FENCE_ENABLE=1, FENCE_TYPE=4, OA_TYPE=2)
    logic.fence = Geofence(circles=[ELEPHANT])
    state = airborne(logic)

    # When it returns
    assert logic.set_mode(6.0, state, Mode.RTL).accepted
    track = fly(logic, state, 6.0, 400.0)

    # Then it came home round the circle, keeping OA_MARGIN_MAX, and landed there
    assert min_distance(track, ELEPHANT) >= 105.0 + 5.0 - 0.5
    end = track[-1][2]
    assert math.hypot(end.north_m, end.east_m) < 1.5 and end.down_m > -1.0


def test_ardupilot_rtl_without_oa_flies_straight_and_the_fence_brakes_it():
    logic = ardu(SIM_EKF_READY_T=1.0, FENCE_ENABLE=1, FENCE_TYPE=4, FENCE_ACTION=4)
    logic.fence = Geofence(circles=[ELEPHANT])
    state = airborne(logic)
    assert logic.set_mode(6.0, state, Mode.RTL).accepted
    track = fly(logic, state, 6.0, 200.0)
    assert track[-1][1] is Mode.BRAKE and 95.0 < min_distance(track, ELEPHANT) < 105.0


def test_ardupilot_rtl_goes_to_a_rally_point_only_within_rally_limit_km():
    for limit_km, expected in ((0.3, (0, 0)), (0.0, (0, 1100))):
        logic = ardu(SIM_EKF_READY_T=1.0, RALLY_LIMIT_KM=limit_km)
        state = airborne(logic, east=700.0)
        logic.rally_ned = [(0.0, 1100.0)]          # 400 m away, home 700 m
        assert logic.set_mode(6.0, state, Mode.RTL).accepted
        end = fly(logic, state, 6.0, 300.0)[-1][2]
        assert (round(end.north_m), round(end.east_m)) == expected


@pytest.mark.parametrize("params, fence, reason", [
    ({"OA_TYPE": 2}, None, "PreArm: Dijkstra OA requires reboot"),
    ({"FENCE_ENABLE": 1, "FENCE_TYPE": 4}, None, "PreArm: Fences enabled, but none selected"),
    ({"FENCE_ENABLE": 1, "FENCE_TYPE": 4}, Geofence(circles=[Circle(0.0, 0.0, 10.0)]),
     "PreArm: Vehicle breaching Polygon fence"),
])
def test_ardupilot_pre_arm_fence_and_oa_checks(params, fence, reason):
    logic = ardu(SIM_EKF_READY_T=1.0)
    fly(logic, GROUND, 0.0, 6.0)
    for name, value in params.items():
        logic.params.set(name, value)            # set after boot: OA needs a reboot for a new OA_TYPE
    if fence is not None:
        logic.fence = fence
    decision = logic.arm(6.0, GROUND)
    assert not decision.accepted and decision.reason == reason
