"""The autopilot's own failsafes, set while the companion flies (companion.core.guard), in
lockstep against both SITL flavors and judged by ground truth: what a silent companion leaves
behind, what a return does afterwards, and that a clean stop puts everything back.

The scene is the default one's kind (Okavango, 40 m survey): an L-shaped survey flown round an
elephant and a gull colony (laughing gulls: lid 91 m, overflight allowed) that both lie on the
straight line from the far leg back home."""

import dataclasses
import math

import pytest

from companion.app.handover import stop_and_fly_on
from companion.app.lockstep import companion_config, fly
from companion.core.guard_config import AutopilotGuardConfig
from companion.mavlink import dialect as d
from sim.autopilot.params import params_for
from sim.scenario import load_scenario

ZONES_ON_THE_WAY_HOME = """
name: zones_on_the_way_home
flavor: px4
seed: 7
time_limit_s: 600
origin: {lat_deg: -19.2850, lon_deg: 23.4370, alt_m: 945}
vehicle: {north_m: 0, east_m: 0, down_m: 0, yaw_deg: 0}
detector: {range_m: 400, rate_hz: 5, position_sigma_m: 2, latency_s: 0.2, dropout_probability: 0.05}
animals:
  - {id: gulls-1, species: gull_colony, north_m: 220, east_m: 220, motion: {model: static}}
  - {id: elephant-1, species: african_elephant, north_m: 285, east_m: 285, motion: {model: static}}
mission:
  takeoff_alt_m: 40
  cruise_speed_m_s: 10
  acceptance_radius_m: 3
  arm_and_takeoff: true
  final_action: hold
  waypoints:
    - {north_m: 500, east_m: 0}
    - {north_m: 500, east_m: 500}
"""
WRITTEN = {"px4": {"COM_OBL_RC_ACT": 5, "NAV_RCL_ACT": 1, "GF_ACTION": 2, "RTL_TYPE": 0, "RTL_RETURN_ALT": 96,
                   "RTL_CONE_ANG": 0},
           "ardupilot": {"FENCE_ENABLE": 1, "FENCE_TYPE": 4, "FENCE_ACTION": 4, "RALLY_LIMIT_KM": 0,
                         "RALLY_INCL_HOME": 1, "RTL_ALT": 9600}}


@pytest.fixture(scope="module")
def scene(tmp_path_factory):
    path = tmp_path_factory.mktemp("scenarios") / "zones_on_the_way_home.yaml"
    path.write_text(ZONES_ON_THE_WAY_HOME)
    return load_scenario(path)


def guarded(scenario, **guard):
    return dataclasses.replace(companion_config(scenario),
                               autopilot_guard=AutopilotGuardConfig(**{"enabled": True, **guard}))


def said(node):
    return [e.text for e in node.events if not e.autopilot]


@pytest.mark.parametrize("flavor", ["px4", "ardupilot"])
def test_the_failsafes_are_set_before_arming_and_the_keep_outs_mirrored_in_flight(scene, flavor):
    # Given the guard on, and a watch on the autopilot's parameters the moment it arms
    at_arming = {}

    def watch(world, node):
        if world.autopilot.logic.armed and not at_arming:
            at_arming.update({name: world.params[name] for name in WRITTEN[flavor]})

    # When the companion flies the first minute
    result = fly(scene, flavor, guarded(scene), time_limit_s=60.0, world_hook=watch)
    ap, node = result.world.autopilot, result.node

    # Then every failsafe of the table was in place before the vehicle armed (the return above the gulls' 91 m lid),
    # but ArduPilot's fence switch: the elephant, 403 m out, came into view only in flight, and an enabled fence
    # with nothing in it fails the pre-arm check -- it went on once the fence held the elephant
    before = {k: v for k, v in WRITTEN[flavor].items() if k != "FENCE_ENABLE"}
    assert {k: v for k, v in at_arming.items() if k in before} == pytest.approx(before)
    assert {name: result.world.params[name] for name in WRITTEN[flavor]} == pytest.approx(WRITTEN[flavor])
    # ... the elephant is an exclusion circle (the gulls are left to the return altitude), rally points at the waypoints
    (circle,) = ap.logic.fence.circles                      # where the detector saw it (2 m noise, 5 m hysteresis)
    assert math.hypot(circle.north_m - 285.0, circle.east_m - 285.0) < 8.0 and circle.radius_m == pytest.approx(105.0)
    assert sorted((round(n), round(e)) for n, e in ap.logic.rally_ned) == [(500, 0), (500, 500)]
    assert "Guard: return altitude 96 m" in said(node) and node.phase.value == "mission"
    assert node.guard.counters["guard_param_refused"] == 0


@pytest.mark.parametrize("flavor, guard, mode, disturbed", [
    ("px4", False, "rtl", True),           # before: Return at once, straight home at 60 m under the gulls' lid
    ("px4", True, "hold", False),          # now: COM_OBL_RC_ACT Hold
    ("ardupilot", True, "guided", False),  # GUIDED holds its last position target
])
def test_a_killed_companion_leaves_the_vehicle_holding_not_returning_over_the_animals(scene, flavor, guard, mode,
                                                                                      disturbed):
    # Given the companion flying the far leg, killed mid-leg (no shutdown at all)
    config = guarded(scene) if guard else companion_config(scene)
    outcome = stop_and_fly_on(scene, flavor, config, stop_at_s=130.0, how="kill", fly_on_s=120.0)

    # Then the vehicle holds where it was, airborne, nobody disturbed, no descent in a ring
    assert outcome.mode == mode
    assert (outcome.disturbances > 0) is disturbed
    if not disturbed:
        assert outcome.safe and outcome.airborne and abs(outcome.altitude_change_m) < 1.0


@pytest.mark.parametrize("flavor, oa_type, ends", [("px4", 0, "hold"), ("ardupilot", 2, "rtl")])
def test_a_return_after_the_companion_died_keeps_out_of_the_keep_outs(scene, flavor, oa_type, ends):
    # Given a killed companion (no rally points: the return goes home across both zones) and an operator who,
    # 30 s later, sends the vehicle home
    def operator(world):
        if abs(world.now - 160.0) < world.dt / 2:
            assert world.autopilot.logic.rtl(world.now, world.state).accepted

    outcome = stop_and_fly_on(scene, flavor, guarded(scene, rally=False), stop_at_s=130.0, how="kill",
                              fly_on_s=200.0, after_stop=operator,
                              param_overrides={"OA_TYPE": oa_type} if flavor == "ardupilot" else None)

    # Then the return passes over the gulls above their lid and never into the elephant's keep-out:
    # PX4 flies straight and its geofence Hold stops it at the circle's edge; ArduPilot's Dijkstra flies round
    logic = outcome.world.autopilot.logic
    assert outcome.disturbances == 0 and outcome.descents_in_ring == 0
    assert outcome.mode == ends
    if flavor == "px4":
        assert [what for _, what, _ in logic.failsafes][-1] == "geofence breached: hold"
    else:
        assert logic.failsafes == [] and logic._rtl_path[-1] == logic.home_ned[:2]


@pytest.mark.parametrize("flavor", ["px4", "ardupilot"])
def test_a_clean_stop_puts_back_every_parameter_fence_and_rally_point_it_changed(scene, flavor):
    # Given a fence of the operator's own on the vehicle before the flight
    users_fence = []

    def operators_fence(world, node):
        if not users_fence:
            lat, lon, _ = world.origin.to_geodetic(-300.0, -300.0, 0.0)
            users_fence.append(d.MAVLink_mission_item_int_message(
                1, 1, 0, d.MAV_FRAME_GLOBAL_INT, d.MAV_CMD_NAV_FENCE_CIRCLE_EXCLUSION, 0, 1, 50.0, 0, 0, 0,
                round(float(lat) * 1e7), round(float(lon) * 1e7), 0.0, d.MAV_MISSION_TYPE_FENCE))
            missions = world.autopilot.missions
            missions.count(_from_gcs(d.MAVLink_mission_count_message(1, 1, 1, d.MAV_MISSION_TYPE_FENCE)), 0.0, "gcs")
            missions.item(_from_gcs(users_fence[0]), 0.0, "gcs")

    # When the companion stops cleanly mid-flight (SIGTERM) after the guard changed its things
    outcome = stop_and_fly_on(scene, flavor, guarded(scene), stop_at_s=60.0, how="term", fly_on_s=5.0,
                              world_hook=operators_fence)
    ap = outcome.world.autopilot

    # Then every parameter is back at its original, the operator's fence is the fence again, no rally points remain
    defaults = params_for(flavor)
    changed = {n: (defaults[n], ap.params[n]) for n in ap.params.names()
               if not math.isclose(defaults[n], ap.params[n], rel_tol=1e-6)}
    assert changed == {}
    assert [(i.command, i.param1) for i in ap.missions.stored[d.MAV_MISSION_TYPE_FENCE]] == \
        [(d.MAV_CMD_NAV_FENCE_CIRCLE_EXCLUSION, 50.0)]
    assert ap.missions.stored[d.MAV_MISSION_TYPE_RALLY] == []
    assert outcome.mode == ("hold" if flavor == "px4" else "brake") and outcome.safe


def test_a_refused_parameter_and_a_refused_fence_are_told_and_the_mission_flies_on(scene):
    # Given a PX4 that will not take COM_OBL_RC_ACT and refuses every fence upload
    def stubborn(world, node):
        store, missions = world.autopilot.params, world.autopilot.missions
        if not getattr(store, "stubborn", False):
            store.stubborn = True
            original_set = store.set
            store.set = lambda name, value: False if name == "COM_OBL_RC_ACT" else original_set(name, value)
            original_refusal = missions._refusal
            missions._refusal = lambda kind, item: d.MAV_MISSION_DENIED if kind == d.MAV_MISSION_TYPE_FENCE \
                else original_refusal(kind, item)

    result = fly(scene, "px4", guarded(scene), time_limit_s=60.0, world_hook=stubborn)
    node = result.node

    # Then the operator is told both, they are counted, and the survey goes on all the same
    assert "Guard: COM_OBL_RC_ACT refused, holds 0" in said(node)
    assert any(t.startswith("Guard: fence upload failed: refused") for t in said(node))
    assert node.guard.counters["guard_param_refused"] == 1 and node.guard.counters["guard_fence_failed"] >= 1
    assert result.world.params["NAV_RCL_ACT"] == 1          # the rest was set
    assert node.phase.value == "mission" and result.report["disturbances"] == 0


def test_packets_lost_during_the_setup_cost_retries_not_the_failsafes(scene):
    # Given a link that loses everything the companion sends for the first second of the setup
    result = fly(scene, "ardupilot", guarded(scene), time_limit_s=40.0, drop_commands=lambda t: 5.0 <= t <= 6.0)
    params = result.world.params

    # Then the guard's reads, writes and uploads got through on their retries
    assert (params["FENCE_TYPE"], params["FENCE_ACTION"], params["RTL_ALT"]) == (4, 4, 9600)
    assert result.world.autopilot.logic.fence.circles and result.node.phase.value == "mission"


def _from_gcs(msg):
    """A message as if it came from a ground station (system 255, component 190)."""
    from companion.mavlink.codec import Codec
    (decoded,) = Codec(1, 1).decode(Codec(255, 190).encode(msg))
    return decoded
