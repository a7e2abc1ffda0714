"""Safe hand-overs: when the companion stops commanding, the vehicle is left
in a mode that holds position and altitude with no pilot, and flies on alone
for minutes without coming down on the animals; a companion restarted on a
flying vehicle never arms, takes off or fights its mode, and resumes only as
`mission.resume` says. Lockstep (companion.app.handover), by ground truth."""

import dataclasses

import pytest

from companion.app.handover import restart_companion, stop_and_fly_on
from companion.app.lockstep import companion_config
from companion.configfiles.reader import load_species
from sim.scenario import load_scenario

# A drone hovering at 30 m inside an elephant's caution ring (200 m), outside its keep-out (100 m).
HOVER_IN_RING = """
name: hover_in_ring
flavor: px4
seed: 1
time_limit_s: 600
origin: {lat_deg: -19.2850, lon_deg: 23.4370, alt_m: 945}
vehicle: {north_m: 0, east_m: 0, down_m: 0, yaw_deg: 0}
detector: {range_m: 400, rate_hz: 5, position_sigma_m: 1, latency_s: 0.1, dropout_probability: 0.0}
animals:
  - {id: elephant-1, species: african_elephant, north_m: 150, east_m: 0, motion: {model: static}}
mission:
  takeoff_alt_m: 30
  cruise_speed_m_s: 4
  acceptance_radius_m: 2
  arm_and_takeoff: true
  final_action: hold
  waypoints:
    - {north_m: 0, east_m: -20}
"""


@pytest.fixture(scope="module")
def hover_in_ring(tmp_path_factory):
    path = tmp_path_factory.mktemp("scenarios") / "hover_in_ring.yaml"
    path.write_text(HOVER_IN_RING)
    return load_scenario(path)


@pytest.mark.parametrize("flavor, hold_mode", [("px4", "hold"), ("ardupilot", "brake")])
def test_a_clean_stop_leaves_the_vehicle_holding_position_and_altitude_for_minutes(
        hover_in_ring, flavor, hold_mode):
    # Given the companion keeping station inside a caution ring
    # When it stops cleanly (SIGTERM, or the end of a `hold` mission) and the vehicle flies on alone for two minutes
    outcome = stop_and_fly_on(hover_in_ring, flavor, stop_at_s=40.0, how="term", fly_on_s=120.0)

    # Then the autopilot holds (PX4 Hold, ArduPilot BRAKE: not LOITER, which follows an absent
    # throttle stick down), still airborne, with no descent inside the ring and nobody disturbed
    assert outcome.phase_at_stop == "holding"
    assert (outcome.mode, outcome.armed, outcome.airborne) == (hold_mode, True, True)
    assert outcome.descents_in_ring == 0.0
    assert outcome.disturbances == 0
    assert abs(outcome.altitude_change_m) < 1.0


def test_a_silent_ardupilot_companion_leaves_guided_hovering(hover_in_ring):
    # When the companion is killed (no shutdown at all) on ArduPilot
    outcome = stop_and_fly_on(hover_in_ring, "ardupilot", stop_at_s=40.0, how="kill", fly_on_s=120.0)

    # Then GUIDED keeps its last position target (no GUID_TIMEOUT for position targets)
    assert (outcome.mode, outcome.airborne) == ("guided", True)
    assert outcome.safe and abs(outcome.altitude_change_m) < 1.0


def resume_config(scenario, resume):
    config = companion_config(scenario)
    return dataclasses.replace(config, mission=dataclasses.replace(config.mission, resume=resume))


def test_a_companion_restarted_in_guided_resumes_holding_without_arming_or_taking_off(hover_in_ring):
    # Given an ArduPilot whose companion was killed mid-flight (GUIDED keeps its last target)
    world = stop_and_fly_on(hover_in_ring, "ardupilot", stop_at_s=60.0, how="kill", fly_on_s=20.0).world

    # When a new companion starts with resume: hold
    restarted = restart_companion(world, resume_config(hover_in_ring, "hold"), load_species(), run_s=60.0)

    # Then it says what it found, takes over in GUIDED and keeps station: never a take-off or another mode
    assert "Armed in GUIDED: companion resumes (hold)" in restarted.said
    assert restarted.phase in ("mission", "holding")
    assert restarted.modes == ("guided",)
    assert restarted.airborne and restarted.disturbances == 0
    assert not any("taking off" in text for text in restarted.said)


@pytest.mark.parametrize("resume", ["hold", "never"])
def test_a_companion_restarted_after_a_px4_failsafe_never_fights_the_return(hover_in_ring, resume):
    # Given a PX4 whose companion was killed: it is returning (RTL)
    world = stop_and_fly_on(hover_in_ring, "px4", stop_at_s=60.0, how="kill", fly_on_s=2.0).world
    assert world.autopilot.logic.mode.value == "rtl"

    # When a new companion starts
    restarted = restart_companion(world, resume_config(hover_in_ring, resume), load_species(), run_s=30.0)

    # Then it reports the state and leaves the mode alone: the pilot's to change
    expected = ("Armed in AUTO.RTL: select OFFBOARD to resume" if resume == "hold"
                else "Armed in AUTO.RTL: companion stays out")
    assert expected in restarted.said
    assert restarted.modes[0] == "rtl" and "offboard" not in restarted.modes and "hold" not in restarted.modes
    assert restarted.phase == ("wait_pilot" if resume == "hold" else "stopped")
