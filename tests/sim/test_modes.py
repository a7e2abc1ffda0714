"""Flight modes, arming and failsafes of both flavors, as pure state machines
(sim.autopilot.modes). Given a vehicle state and a clock, When a request or time passes,
Then the decision and the mode are what the real firmware does."""

import math

import pytest

from sim.autopilot.ardupilot import ArduCopterLogic
from sim.autopilot.modes import ACCEPTED, FAILED, TEMPORARILY_REJECTED, Mode
from sim.autopilot.params import params_for
from sim.autopilot.px4 import Px4Logic
from sim.physics.control_target import ControlTarget
from sim.physics.dynamics import QuadState

GROUND = QuadState.landed()
AIR = QuadState(north_m=5.0, east_m=3.0, down_m=-20.0)   # hovering 20 m up, not on ground
SP = ControlTarget(north_m=5.0, east_m=3.0, down_m=-20.0)


def px4(**overrides):
    return Px4Logic(params_for("px4", overrides))


def ardu(**overrides):
    return ArduCopterLogic(params_for("ardupilot", overrides))


def run(logic, state, t0, t1, dt=0.02):
    """Tick the logic from t0 to t1 with a fixed state; returns the last target."""
    target, t = None, t0
    while t < t1 - 1e-9:
        t += dt
        target = logic.update(t, state, dt)
    return target


def stream(logic, t0, t1, rate_hz=20.0, state=AIR):
    """Setpoints at rate_hz from t0 to t1; returns the time of the last one."""
    t = last = t0
    while t < t1 - 1e-9:
        logic.external_setpoint(t, SP)
        logic.update(t, state, 1.0 / rate_hz)
        last = t
        t += 1.0 / rate_hz
    return last


def airborne_px4_in_offboard(**overrides):
    logic = px4(**overrides)
    run(logic, GROUND, 0.0, 6.0)
    assert logic.arm(6.0, GROUND).accepted
    logic.has_taken_off = True
    t = stream(logic, 6.0, 8.0)
    assert logic.set_mode(t, AIR, Mode.OFFBOARD).accepted
    return logic, t


# ---------------------------------------------------------------- PX4 custom modes

@pytest.mark.parametrize("mode, value", [
    (Mode.OFFBOARD, 393216), (Mode.HOLD, 50593792), (Mode.LAND, 100925440),
    (Mode.TAKEOFF, 33816576), (Mode.RTL, 84148224), (Mode.POSCTL, 196608)])
def test_px4_custom_mode_packs_main_mode_in_bits_16_to_23_and_sub_mode_above(mode, value):
    logic = px4()
    logic.mode = mode
    assert logic.custom_mode() == value
    main, sub = Px4Logic.MODE_NUMBERS[mode]
    assert logic.mode_from_numbers(main, sub) == mode


def test_px4_boots_in_hold_disarmed_with_custom_mode_flag_set():
    logic = px4()
    assert logic.mode == Mode.HOLD and not logic.armed
    assert logic.base_mode() & 1 and not logic.base_mode() & 128


# ---------------------------------------------------------------- PX4 arming

def test_px4_refuses_arming_until_the_estimator_is_ready_with_a_reason():
    # Given PX4 whose estimator is ready at 5 s
    logic = px4(SIM_EKF_READY_T=5.0)

    # When it is asked to arm at 2 s
    run(logic, GROUND, 0.0, 2.0)
    decision = logic.arm(2.0, GROUND)

    # Then it refuses for now, naming the estimator
    assert decision.result == TEMPORARILY_REJECTED and "estimator" in decision.reason

    # And once the estimator is ready it arms
    run(logic, GROUND, 2.0, 5.1)
    assert logic.arm(5.1, GROUND).result == ACCEPTED and logic.armed


def test_px4_force_arm_bypasses_the_estimator_check():
    # Given PX4 just booted, its estimator not yet ready
    logic = px4()

    # Then a forced arm is accepted
    assert logic.arm(0.5, GROUND, force=True).accepted


def test_px4_auto_disarms_after_com_disarm_prflt_when_it_never_took_off():
    # Given PX4 that auto-disarms 10 s after arming if it never takes off
    logic = px4(COM_DISARM_PRFLT=10.0)

    # When it arms on the ground and stays there
    run(logic, GROUND, 0.0, 6.0)
    logic.arm(6.0, GROUND)
    run(logic, GROUND, 6.0, 15.9)

    # Then it is still armed just before the 10 s and disarmed just after, saying why
    assert logic.armed
    run(logic, GROUND, 15.9, 16.1)
    assert not logic.armed
    assert any("preflight" in text for _, text in logic.messages)


def test_px4_disarm_in_the_air_is_denied_unless_forced():
    # Given PX4 airborne in OFFBOARD
    logic, t = airborne_px4_in_offboard()

    # Then a disarm is denied, and a forced one accepted
    assert not logic.disarm(t, AIR).accepted
    assert logic.disarm(t, AIR, force=True).accepted


# ---------------------------------------------------------------- PX4 offboard entry

def test_px4_refuses_offboard_without_a_setpoint_stream():
    # Given PX4 on the ground with no setpoints streamed
    logic = px4()
    run(logic, GROUND, 0.0, 6.0)

    # When OFFBOARD is asked
    decision = logic.set_mode(6.0, AIR, Mode.OFFBOARD)

    # Then it is refused for now, naming the setpoints
    assert decision.result == TEMPORARILY_REJECTED and "setpoint" in decision.reason


def test_px4_refuses_offboard_until_setpoints_streamed_for_sim_ofb_warm_t():
    # Given PX4 that wants a second of setpoints before OFFBOARD
    logic = px4(SIM_OFB_WARM_T=1.0)
    run(logic, GROUND, 0.0, 6.0)

    # When half a second has streamed
    t = stream(logic, 6.0, 6.5)

    # Then OFFBOARD is refused for now
    assert logic.set_mode(t, AIR, Mode.OFFBOARD).result == TEMPORARILY_REJECTED

    # And after more than a second it is accepted
    t = stream(logic, t, 7.2)
    assert logic.set_mode(t, AIR, Mode.OFFBOARD).accepted
    assert logic.mode == Mode.OFFBOARD


def test_px4_a_gap_longer_than_half_a_second_restarts_the_warm_up():
    # Given PX4 that wants a second of setpoints before OFFBOARD
    logic = px4(SIM_OFB_WARM_T=1.0)
    run(logic, GROUND, 0.0, 6.0)

    # When 1.5 s stream, 0.7 s of silence, then 0.3 s more
    stream(logic, 6.0, 7.5)
    t = stream(logic, 8.2, 8.5)            # 0.7 s silence, then 0.3 s of stream

    # Then OFFBOARD is refused: the gap started the warm-up over
    assert not logic.set_mode(t, AIR, Mode.OFFBOARD).accepted


def test_px4_offboard_flies_the_latest_setpoint():
    # Given PX4 airborne in OFFBOARD
    logic, t = airborne_px4_in_offboard()

    # When a new setpoint arrives
    new = ControlTarget(v_north_m_s=1.0, v_east_m_s=0.0, v_down_m_s=0.0)
    logic.external_setpoint(t, new)

    # Then the next update flies it
    assert logic.update(t + 0.02, AIR, 0.02) is new


# ---------------------------------------------------------------- PX4 offboard loss

@pytest.mark.parametrize("fail_act_t", [5.0, 0.0])
def test_px4_offboard_loss_without_rc_returns_at_once_whatever_the_failsafe_delay(fail_act_t):
    """Offboard loss is a mode fallback in PX4's failsafe framework: the
    COM_FAIL_ACT_T hold-first delay never applies to it (real v1.17 without RC:
    RTL about 1 s after the last setpoint)."""
    # Given PX4 airborne in OFFBOARD, no RC, COM_FAIL_ACT_T 5 s (the default) or 0
    logic, t = airborne_px4_in_offboard(COM_FAIL_ACT_T=fail_act_t)

    # When the setpoints stop
    loss_t = logic.params["COM_OF_LOSS_T"]

    # Then it stays in OFFBOARD until the loss timeout
    run(logic, AIR, t, t + loss_t - 0.05)
    assert logic.mode == Mode.OFFBOARD

    # And then returns straight away, with no Hold first, recording an offboard failsafe
    run(logic, AIR, t + loss_t - 0.05, t + loss_t + 0.1)
    assert logic.mode == Mode.RTL
    assert logic.failsafes and "offboard" in logic.failsafes[0][1]


@pytest.mark.parametrize("obl, rcl, expected", [
    (0, 2, Mode.RTL),      # Position needs RC -> RC-loss action Return (PX4 v1.17 default)
    (0, 1, Mode.HOLD),     # ... and NAV_RCL_ACT=1 makes it Hold: "a parameter away"
    (5, 2, Mode.HOLD),     # COM_OBL_RC_ACT=5 Hold directly
    (4, 2, Mode.LAND),
    (3, 1, Mode.RTL),
])
def test_px4_offboard_loss_action_follows_com_obl_rc_act_then_nav_rcl_act(obl, rcl, expected):
    # Given PX4 airborne in OFFBOARD with these loss actions
    logic, t = airborne_px4_in_offboard(COM_FAIL_ACT_T=0.0, COM_OBL_RC_ACT=obl, NAV_RCL_ACT=rcl)

    # When the setpoints stop past the loss timeout
    run(logic, AIR, t, t + logic.params["COM_OF_LOSS_T"] + 0.2)

    # Then it switches to the mode the parameters name
    assert logic.mode == expected


# ---------------------------------------------------------------- PX4 takeoff

def test_px4_takeoff_climbs_to_mis_takeoff_alt_then_holds():
    # Given PX4 armed on the ground with a 2.5 m take-off altitude
    logic = px4(MIS_TAKEOFF_ALT=2.5)
    run(logic, GROUND, 0.0, 6.0)
    logic.arm(6.0, GROUND)

    # When it is told to take off
    assert logic.takeoff(6.0, GROUND, math.nan, 0.0).accepted

    # Then it is in TAKEOFF and climbs
    assert logic.mode == Mode.TAKEOFF
    target = run(logic, GROUND, 6.0, 6.5)
    assert target.down_m < 0.0 and target.v_down_m_s < 0.0      # climbing

    # And at the take-off altitude it holds
    at_altitude = QuadState(down_m=-2.45)
    logic.update(7.0, at_altitude, 0.02)
    assert logic.mode == Mode.HOLD


# ---------------------------------------------------------------- ArduPilot

@pytest.mark.parametrize("mode, number", [(Mode.STABILIZE, 0), (Mode.GUIDED, 4), (Mode.HOLD, 5),
                                          (Mode.RTL, 6), (Mode.LAND, 9), (Mode.BRAKE, 17)])
def test_ardupilot_custom_mode_is_the_copter_mode_number(mode, number):
    logic = ardu()
    logic.mode = mode
    assert logic.custom_mode() == number and logic.mode_from_number(number) == mode


def test_ardupilot_boots_in_stabilize_and_refuses_arming_before_a_position_estimate():
    # Given ArduPilot whose position estimate is ready at 5 s
    logic = ardu(SIM_EKF_READY_T=5.0)

    # Then it boots in STABILIZE
    assert logic.mode == Mode.STABILIZE

    # When it is asked to arm at 1 s
    run(logic, GROUND, 0.0, 1.0)
    decision = logic.arm(1.0, GROUND)

    # Then it fails with ArduPilot's pre-arm message, and GUIDED is refused too
    assert decision.result == FAILED and decision.reason == "PreArm: Need Position Estimate"
    assert not logic.set_mode(1.0, GROUND, Mode.GUIDED).accepted

    # And once the origin is set, GUIDED and arming are accepted
    run(logic, GROUND, 1.0, 5.1)
    assert logic.origin_set
    assert logic.set_mode(5.1, GROUND, Mode.GUIDED).accepted
    assert logic.arm(5.1, GROUND).accepted


@pytest.mark.parametrize("armed, mode, ok", [(True, Mode.GUIDED, True), (False, Mode.GUIDED, False),
                                             (True, Mode.HOLD, False), (True, Mode.STABILIZE, False)])
def test_ardupilot_takeoff_only_when_armed_and_landed_in_guided(armed, mode, ok):
    # Given ArduPilot ready, in this mode, armed or not
    logic = ardu()
    run(logic, GROUND, 0.0, 6.0)
    logic.set_mode(6.0, GROUND, mode)
    if armed:
        assert logic.arm(6.0, GROUND).accepted

    # Then take-off is accepted only armed in GUIDED
    assert logic.takeoff(6.0, GROUND, 10.0).accepted is ok


def test_ardupilot_auto_disarms_after_disarm_delay_without_takeoff():
    # Given ArduPilot that auto-disarms 10 s after arming if it never takes off
    logic = ardu(DISARM_DELAY=10.0)

    # When it arms in GUIDED and stays on the ground
    run(logic, GROUND, 0.0, 6.0)
    logic.set_mode(6.0, GROUND, Mode.GUIDED)
    logic.arm(6.0, GROUND)

    # Then it is still armed just before the 10 s and disarmed just after
    run(logic, GROUND, 6.0, 15.9)
    assert logic.armed
    run(logic, GROUND, 15.9, 16.1)
    assert not logic.armed


def test_ardupilot_guided_holds_the_last_position_target_indefinitely():
    # Given ArduPilot airborne in GUIDED
    logic = ardu()
    run(logic, GROUND, 0.0, 6.0)
    logic.set_mode(6.0, AIR, Mode.GUIDED)
    logic.arm(6.0, GROUND)
    logic.has_taken_off = True

    # When one position target arrives and nothing after it
    logic.external_setpoint(6.0, SP)

    # Then it flies that target for as long as it runs
    assert run(logic, AIR, 6.0, 60.0) is SP


def test_ardupilot_guided_velocity_target_stops_after_guid_timeout():
    # Given ArduPilot airborne in GUIDED with a 3 s guided timeout
    logic = ardu(GUID_TIMEOUT=3.0)
    run(logic, GROUND, 0.0, 6.0)
    logic.set_mode(6.0, AIR, Mode.GUIDED)
    logic.arm(6.0, GROUND)
    logic.has_taken_off = True

    # When one velocity target arrives and nothing after it
    velocity = ControlTarget(v_north_m_s=2.0, v_east_m_s=0.0, v_down_m_s=0.0)
    logic.external_setpoint(6.0, velocity)

    # Then it flies the velocity until the timeout, then stops where it is
    assert run(logic, AIR, 6.0, 8.9) is velocity
    hold = run(logic, AIR, 8.9, 9.2)
    assert hold.north_m == AIR.north_m and hold.v_north_m_s == 0.0


def test_ardupilot_ignores_position_targets_outside_guided():
    # Given ArduPilot in its own hold mode
    logic = ardu()
    run(logic, GROUND, 0.0, 6.0)
    logic.set_mode(6.0, AIR, Mode.HOLD)

    # When a position target arrives
    logic.external_setpoint(6.0, SP)

    # Then it is not taken as a guided target
    assert logic.guided_target is None


def test_ardupilot_land_disarms_at_touchdown():
    # Given ArduPilot airborne in GUIDED
    logic = ardu()
    run(logic, GROUND, 0.0, 6.0)
    logic.set_mode(6.0, AIR, Mode.GUIDED)
    logic.arm(6.0, GROUND)
    logic.has_taken_off = True

    # When it is told to land
    logic.set_mode(6.0, AIR, Mode.LAND)

    # Then it stays armed while in the air and disarms at touchdown
    run(logic, AIR, 6.0, 8.0)
    assert logic.armed
    run(logic, GROUND, 8.0, 9.5)
    assert not logic.armed


def test_px4_reposition_is_refused_on_the_ground_and_flies_in_hold_when_airborne():
    # Given PX4 armed on the ground
    logic = px4()
    run(logic, GROUND, 0.0, 6.0)
    logic.arm(6.0, GROUND)

    # Then a reposition is refused for now
    assert logic.reposition(6.0, GROUND, 50.0, 0.0, -20.0).result == TEMPORARILY_REJECTED

    # And once airborne it is accepted, in HOLD, and flies toward the new point
    logic.has_taken_off = True
    assert logic.reposition(6.0, AIR, 50.0, 0.0, -20.0).accepted and logic.mode == Mode.HOLD
    target = run(logic, AIR, 6.0, 7.0)
    assert AIR.north_m < target.north_m < 50.0 and target.v_north_m_s > 0     # on its way north
