"""The cascaded controller flying the dynamics model, closed loop."""

import itertools
import math

import pytest

from companion.core.errors import InvalidInput
from sim.physics.control_target import ControlTarget
from sim.physics.controller import Controller
from sim.physics.controller_params import ControllerParams
from sim.physics.dynamics import QuadState, rotor_torques, step
from sim.physics.mixer import MOTORS_OFF, mix
from sim.physics.wind import Wind
from sim.vehicle_file import default_vehicle

DT = 1.0 / 250.0
X500 = default_vehicle()
G = X500.gravity_m_s2


def fly(target, seconds, state=None, params=None, wind=None, controller=None, t0=0.0):
    """Closed loop for `seconds`; returns (controller, final state, every state)."""
    controller = controller or Controller(X500, params)
    state = state or QuadState.hovering(X500, down_m=-20.0)
    trace = []
    for k in range(round(seconds / DT)):
        wind_ned = wind.sample(t0 + k * DT) if wind else (0.0, 0.0, 0.0)
        state = step(state, controller.update(state, target, DT), X500, DT, wind_ned)
        trace.append(state)
    return controller, state, trace


def settling_time(values, goal, band):
    for k in range(len(values) - 1, -1, -1):
        if abs(values[k] - goal) > band:
            return (k + 1) * DT
    return 0.0


# --- hover and steps ---------------------------------------------------------------

def test_holding_position_converges_to_hover_thrust_within_one_percent():
    # Given a vehicle 1 m off its hold point, a metre low, its motors below hover thrust
    start = QuadState.hovering(X500, down_m=-9.0).replace(north_m=1.0,
                                                          motor_thrusts_n=(3.0,) * 4)

    # When it holds position for 8 s
    _, state, _ = fly(ControlTarget.position(0.0, 0.0, -10.0, yaw_rad=0.0), 8.0, start)

    # Then it hovers on the point, on the weight of the vehicle
    assert state.total_thrust_n == pytest.approx(X500.mass_kg * G, rel=0.01)
    assert state.position_ned == pytest.approx((0.0, 0.0, -10.0), abs=0.05)


def test_ten_metre_step_north_settles_without_overshoot():
    # When a hovering vehicle is asked 10 m north
    _, state, trace = fly(ControlTarget.position(10.0, 0.0, -20.0, yaw_rad=0.0), 10.0)

    # Then it gets there within 5 s, overshoots by less than 10 % and keeps east and height
    north = [s.north_m for s in trace]
    assert max(north) < 10.0 * 1.10
    assert settling_time(north, 10.0, 0.2) < 5.0
    assert abs(state.east_m) < 0.05 and abs(state.down_m + 20.0) < 0.1


def test_ten_metre_step_up_settles_without_overshoot():
    # When a hovering vehicle is asked 10 m up
    _, state, trace = fly(ControlTarget.position(0.0, 0.0, -30.0, yaw_rad=0.0), 10.0)

    # Then it gets there within 7 s, overshoots by less than 10 % and stops
    altitude = [s.altitude_m for s in trace]
    assert max(altitude) < 20.0 + 10.0 * 1.10
    assert settling_time(altitude, 30.0, 0.2) < 7.0
    assert state.ground_speed_m_s < 0.05


def test_ten_metre_step_down_settles_without_undershoot():
    # When a hovering vehicle is asked 10 m down
    _, _, trace = fly(ControlTarget.position(0.0, 0.0, -10.0, yaw_rad=0.0), 12.0)

    # Then it gets there within 10 s and sinks less than 10 % below
    altitude = [s.altitude_m for s in trace]
    assert min(altitude) > 20.0 - 10.0 * 1.10
    assert settling_time(altitude, 10.0, 0.2) < 10.0


def test_tilt_limit_holds_during_an_aggressive_step():
    # Given a 25 degree tilt limit and a large acceleration allowance
    params = ControllerParams(tilt_max_rad=math.radians(25.0), acc_max_xy_m_s2=20.0)

    # When the vehicle is asked to a point 90 m away
    controller, _, trace = fly(ControlTarget.position(80.0, 40.0, -20.0), 6.0, params=params)

    # Then it leans hard but never past the limit
    assert max(s.tilt_rad for s in trace) < math.radians(25.0 + 1.0)
    assert max(s.tilt_rad for s in trace) > math.radians(20.0)   # it did lean hard


def test_velocity_limits_hold_on_long_steps():
    # Given speed limits of 6 m/s across, 2 m/s up and 1 m/s down
    params = ControllerParams(vel_max_xy_m_s=6.0, vel_max_up_m_s=2.0, vel_max_down_m_s=1.0)

    # When the vehicle flies to a far point above it
    _, _, far = fly(ControlTarget.position(300.0, -300.0, -60.0), 20.0, params=params)

    # Then it keeps under the horizontal and climb limits
    assert max(s.ground_speed_m_s for s in far) < 6.0 * 1.03
    assert max(s.climb_rate_m_s for s in far) < 2.0 * 1.03

    # And when it descends 18 m it keeps under the descent limit
    _, _, down = fly(ControlTarget.position(0.0, 0.0, -2.0), 10.0, params=params)
    assert max(s.v_down_m_s for s in down) < 1.0 * 1.03


def test_velocity_target_is_limited_too():
    # When a hovering vehicle is asked for more speed than its limits
    _, state, _ = fly(ControlTarget.velocity(40.0, 0.0, -10.0), 10.0)

    # Then it flies at its horizontal and climb limits
    assert state.ground_speed_m_s == pytest.approx(ControllerParams().vel_max_xy_m_s, rel=0.03)
    assert state.climb_rate_m_s == pytest.approx(ControllerParams().vel_max_up_m_s, rel=0.03)


# --- yaw ---------------------------------------------------------------------------

def test_yaw_setpoint_is_tracked_while_holding_position():
    # When a hovering vehicle is asked to face east
    _, state, trace = fly(ControlTarget.position(0.0, 0.0, -20.0, yaw_rad=math.radians(90)), 4.0)

    # Then it turns to east without drifting off its point
    assert state.yaw_rad == pytest.approx(math.radians(90), abs=math.radians(1))
    assert max(math.hypot(s.north_m, s.east_m) for s in trace) < 0.3


def test_yaw_turns_the_short_way_across_plus_minus_pi():
    # Given a vehicle facing 170 degrees
    start = QuadState.hovering(X500, down_m=-20.0).replace(yaw_rad=math.radians(170))

    # When it is asked to face -170 degrees
    _, state, trace = fly(ControlTarget.position(0.0, 0.0, -20.0, yaw_rad=math.radians(-170)),
                          3.0, start)

    # Then it turns the 20 degrees through south, never the 340 degrees the long way
    assert state.yaw_rad == pytest.approx(math.radians(-170), abs=math.radians(1))
    assert all(abs(s.yaw_rad) > math.radians(150) for s in trace)


def test_no_yaw_setpoint_holds_the_current_heading():
    # Given a vehicle heading 0.7 rad
    start = QuadState.hovering(X500, down_m=-20.0).replace(yaw_rad=0.7)

    # When it flies to a point with no yaw asked
    _, state, _ = fly(ControlTarget(north_m=15.0, east_m=-5.0, down_m=-20.0), 8.0, start)

    # Then it keeps its heading
    assert state.yaw_rad == pytest.approx(0.7, abs=0.01)


def test_yaw_rate_alone_turns_at_that_rate():
    # Given a vehicle turning at 0.3 rad/s on a yaw rate alone
    _, state, _ = fly(ControlTarget(north_m=0.0, east_m=0.0, down_m=-20.0, yaw_rate_rad_s=0.3), 4.0)

    # When it keeps turning for another second
    controller, later, _ = fly(ControlTarget(north_m=0.0, east_m=0.0, down_m=-20.0,
                                             yaw_rate_rad_s=0.3), 1.0, state)

    # Then its yaw rate is the one asked
    assert later.r_rad_s == pytest.approx(0.3, rel=0.05)


# --- velocity-only and acceleration-only targets -------------------------------------

def test_velocity_only_target_flies_that_velocity():
    # When a hovering vehicle is asked for a velocity alone
    _, state, _ = fly(ControlTarget.velocity(3.0, -2.0, 0.0, yaw_rad=0.0), 6.0)

    # Then it flies that velocity
    assert state.velocity_ned == pytest.approx((3.0, -2.0, 0.0), abs=0.05)


def test_mixed_target_holds_altitude_while_flying_a_horizontal_velocity():
    # Given a target of a velocity east at a set height
    target = ControlTarget(v_north_m_s=0.0, v_east_m_s=4.0, down_m=-25.0, yaw_rad=0.0)

    # When the vehicle flies it
    _, state, _ = fly(target, 8.0)

    # Then it flies that velocity and keeps that height
    assert state.v_east_m_s == pytest.approx(4.0, abs=0.05)
    assert state.down_m == pytest.approx(-25.0, abs=0.1)


def test_acceleration_only_horizontal_target_accelerates_the_vehicle():
    # Given a target of an acceleration north alone at a set height
    target = ControlTarget(a_north_m_s2=1.0, a_east_m_s2=0.0, down_m=-20.0, yaw_rad=0.0)

    # When the vehicle flies it for 3 s
    _, state, _ = fly(target, 3.0)

    # Then its speed grows as an open-loop push against drag would, and east and height hold
    # Open loop against linear drag: v(t) = a/k (1 - exp(-k t)), k = drag / mass.
    k = X500.drag_horizontal_n_s_m / X500.mass_kg
    assert state.v_north_m_s == pytest.approx(1.0 / k * (1.0 - math.exp(-k * 3.0)), rel=0.05)
    assert abs(state.v_east_m_s) < 0.05 and abs(state.down_m + 20.0) < 0.1


def test_acceleration_only_vertical_target_climbs():
    # Given a target of a climbing acceleration alone over a fixed point
    target = ControlTarget(north_m=0.0, east_m=0.0, a_down_m_s2=-1.0, yaw_rad=0.0)

    # When the vehicle flies it for 2 s
    _, state, _ = fly(target, 2.0)

    # Then its climb rate grows as an open-loop push against drag would
    k = X500.drag_vertical_n_s_m / X500.mass_kg
    assert state.climb_rate_m_s == pytest.approx(1.0 / k * (1.0 - math.exp(-k * 2.0)), rel=0.05)


def test_velocity_feed_forward_reduces_lag_behind_a_moving_target():
    # Given a target that moves north at 2 m/s, flown with and without its velocity
    def lag(with_feed_forward):
        controller = Controller(X500)
        state = QuadState.hovering(X500, down_m=-20.0)
        for k in range(round(10.0 / DT)):
            t = k * DT
            target = ControlTarget(north_m=2.0 * t, east_m=0.0, down_m=-20.0, yaw_rad=0.0,
                                   v_north_m_s=2.0 if with_feed_forward else None)
            state = step(state, controller.update(state, target, DT), X500, DT)
        return 2.0 * 10.0 - state.north_m

    # Then the vehicle lags less than 0.1 m with the velocity and more without it
    assert abs(lag(True)) < 0.1 < abs(lag(False))


def test_an_axis_without_any_setpoint_brakes_to_zero_velocity():
    # Given a vehicle flying 5 m/s north
    start = QuadState.hovering(X500, down_m=-20.0).replace(v_north_m_s=5.0)

    # When a target sets no horizontal position, velocity or acceleration
    _, state, _ = fly(ControlTarget(down_m=-20.0, yaw_rad=0.0), 8.0, start)

    # Then it brakes to a stop
    assert state.speed_m_s < 0.05


def test_every_set_or_none_pattern_gives_finite_motor_commands():
    # All 2^11 PX4-style set/NaN patterns of a setpoint (here None = not set).
    # Given every pattern of set and unset setpoint fields
    values = dict(north_m=5.0, east_m=-3.0, down_m=-15.0, v_north_m_s=1.0, v_east_m_s=-1.0,
                  v_down_m_s=0.5, a_north_m_s2=0.5, a_east_m_s2=-0.5, a_down_m_s2=0.2,
                  yaw_rad=1.0, yaw_rate_rad_s=0.2)
    start = QuadState.hovering(X500, down_m=-20.0)
    for pattern in itertools.product([False, True], repeat=len(values)):
        target = ControlTarget(**{k: (v if on else None)
                                  for (k, v), on in zip(values.items(), pattern)})

        # When each drives a fresh controller for three steps
        controller = Controller(X500)
        state = start
        for _ in range(3):
            commands = controller.update(state, target, DT)
            state = step(state, commands, X500, DT)

        # Then its motor commands are finite and within the motors' range
        assert all(math.isfinite(f) and 0.0 <= f <= X500.motor_max_thrust_n
                   for f in commands), pattern


# --- wind ----------------------------------------------------------------------------

def test_position_hold_rejects_steady_wind_and_gusts():
    # Given a 6 m/s crosswind with gusts
    wind = Wind(steady_ned_m_s=(0.0, 6.0, 0.0), gust_sigma_m_s=1.5, gust_tau_s=2.0, seed=11)

    # When the vehicle holds position for 30 s
    _, _, trace = fly(ControlTarget.position(0.0, 0.0, -20.0, yaw_rad=0.0), 30.0, wind=wind)

    # Then once settled it stays within half a metre across and 0.3 m in height
    settled = trace[round(10.0 / DT):]
    assert max(math.hypot(s.north_m, s.east_m) for s in settled) < 0.5
    assert max(abs(s.down_m + 20.0) for s in settled) < 0.3
    # And without the integrators the same hold drifts downwind
    # Without the integrators' help the same hold would drift downwind.
    weak = ControllerParams(vel_i_xy=0.0)
    _, drifted, _ = fly(ControlTarget.position(0.0, 0.0, -20.0, yaw_rad=0.0), 30.0,
                        params=weak, wind=Wind(steady_ned_m_s=(0.0, 6.0, 0.0)))
    assert drifted.east_m > 0.2


# --- ground, arming, mixer, bad input ------------------------------------------------

def test_takeoff_from_the_ground_and_land_back():
    # When a landed vehicle is asked 10 m up
    controller, airborne, _ = fly(ControlTarget.position(0.0, 0.0, -10.0, yaw_rad=0.0), 8.0,
                                  QuadState.landed())

    # Then it lifts off and hovers there
    assert not airborne.on_ground and airborne.down_m == pytest.approx(-10.0, abs=0.1)

    # And when it is then asked down at 0.7 m/s it lands and rests on the ground
    _, landed, _ = fly(ControlTarget(north_m=0.0, east_m=0.0, v_down_m_s=0.7, yaw_rad=0.0), 20.0,
                       airborne, controller=controller)
    assert landed.on_ground and landed.down_m == 0.0


def test_idle_keeps_an_armed_vehicle_on_the_ground():
    # Given an armed vehicle on the ground
    controller = Controller(X500)
    state = QuadState.landed()

    # When the controller idles its motors for 2 s
    for _ in range(round(2.0 / DT)):
        state = step(state, controller.idle(), X500, DT)

    # Then the motors spin but below hover thrust, and the vehicle stays down, with the motors off too
    assert state.on_ground and state.total_thrust_n > 0.0
    assert sum(controller.idle()) < X500.hover_thrust_n
    assert step(state, MOTORS_OFF, X500, DT).on_ground


def test_a_reset_controller_commands_as_a_fresh_one():
    # Given a controller whose integrators were wound up by 10 s in a headwind
    wind = Wind(steady_ned_m_s=(5.0, 0.0, 0.0))
    target = ControlTarget.position(0.0, 0.0, -20.0, yaw_rad=0.0)
    used, state, _ = fly(target, 10.0, wind=wind)

    # When it is reset
    used.reset()

    # Then it commands what a fresh controller commands
    fresh = Controller(X500)
    assert used.update(state, target, DT) == fresh.update(state, target, DT)


def test_mixer_inverts_the_rotor_torque_model():
    # Given a collective thrust and body torques
    thrust, torques = 20.0, (0.3, -0.2, 0.05)

    # When mixed into motor commands
    commands = mix(X500, thrust, *torques)

    # Then the motors sum to the thrust and give back the torques
    assert sum(commands) == pytest.approx(thrust)
    assert rotor_torques(*commands, X500) == pytest.approx(torques)


def test_mixer_gives_up_yaw_before_roll_pitch_and_stays_in_range():
    # Given hover thrust with a roll torque and far more yaw torque than the motors can give
    thrust, roll, pitch = 4 * X500.hover_thrust_per_motor_n, 0.4, 0.0

    # When mixed
    commands = mix(X500, thrust, roll, pitch, 50.0)

    # Then the motors stay in range, the roll and pitch torques come out whole and the yaw torque only in part
    assert all(0.0 <= f <= X500.motor_max_thrust_n for f in commands)
    got = rotor_torques(*commands, X500)
    assert got[0] == pytest.approx(roll) and got[1] == pytest.approx(pitch)
    assert 0.0 < got[2] < 50.0
    assert sum(commands) == pytest.approx(thrust)     # collective kept over yaw


def test_non_finite_target_fields_are_rejected_with_a_typed_error():
    for name in ("north_m", "v_east_m_s", "a_down_m_s2", "yaw_rad", "yaw_rate_rad_s"):
        with pytest.raises(InvalidInput) as err:
            ControlTarget(**{name: float("nan")})
        assert err.value.name == name
    with pytest.raises(InvalidInput):
        ControlTarget(north_m=float("inf"))


def test_non_finite_state_or_dt_is_rejected_not_propagated():
    # Given a controller with a position target
    controller = Controller(X500)
    target = ControlTarget.position(0.0, 0.0, -10.0)

    # When the state carries a NaN or dt is zero
    bad = QuadState.hovering(X500).replace(v_east_m_s=float("nan"))
    # Then the controller refuses them with a typed error
    with pytest.raises(InvalidInput):
        controller.update(bad, target, DT)
    with pytest.raises(InvalidInput):
        controller.update(QuadState.hovering(X500), target, 0.0)

    # And a sound state still gives finite commands
    commands = controller.update(QuadState.hovering(X500), target, DT)
    assert all(math.isfinite(f) for f in commands)


def test_take_off_towards_a_distant_point_leaves_the_ground_nearly_level():
    # Given a landed vehicle asked to a point 50 m away
    controller = Controller(X500)
    state = QuadState.landed()
    target = ControlTarget.position(50.0, 0.0, -10.0, yaw_rad=0.0)

    # When it takes off, its pitch setpoint never leans past the landing tilt limit on the ground
    while state.on_ground:
        commands = controller.update(state, target, DT)
        assert controller.attitude_setpoint_rad[1] > -ControllerParams().tilt_max_land_rad - 1e-9
        state = step(state, commands, X500, DT)

    # Then it leaves the ground nearly level, leaning only once airborne
    assert state.tilt_rad < math.radians(2.0)     # it lifts off level, then leans


def test_numpy_and_integer_setpoints_are_accepted():
    import numpy as np
    target = ControlTarget(north_m=np.float32(1.5), east_m=2, down_m=np.float64(-3.0))
    assert Controller(X500).update(QuadState.hovering(X500), target, DT)
