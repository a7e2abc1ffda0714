"""The quadrotor model: the paper's eqs. 1-12 in NED, motors, drag, ground."""

import dataclasses
import math
import random
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from companion.core.errors import InvalidInput
from sim.physics.control_target import ControlTarget
from sim.physics.controller import Controller
from sim.physics.dynamics import QuadState, rotor_torques, step
from sim.vehicle_file import default_vehicle

DT = 1.0 / 250.0
X500 = default_vehicle()
NO_DRAG = dataclasses.replace(X500, drag_horizontal_n_s_m=0.0, drag_vertical_n_s_m=0.0)
G = X500.gravity_m_s2


def run(state, commands, params, seconds, dt=DT, wind=(0.0, 0.0, 0.0), ground_down_m=0.0):
    for _ in range(round(seconds / dt)):
        state = step(state, commands, params, dt, wind, ground_down_m)
    return state


def hover_commands(params=X500):
    f = params.hover_thrust_per_motor_n
    return (f, f, f, f)


def rotation_ned_from_euler(roll, pitch, yaw):
    """Body FRD -> NED, ZYX Euler (independent of sim.physics.dynamics' code)."""
    cr, sr, cp, sp, cy, sy = (math.cos(roll), math.sin(roll), math.cos(pitch),
                              math.sin(pitch), math.cos(yaw), math.sin(yaw))
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    return rz @ ry @ rx


# --- translation and the one ENU -> NED conversion -----------------------------------

def test_hover_thrust_holds_a_level_vehicle_still():
    # When a level vehicle hovers on hover thrust for 2 s
    state = run(QuadState.hovering(X500, down_m=-10.0), hover_commands(), X500, 2.0)

    # Then it stays where it is, still, carrying its weight
    assert abs(state.down_m + 10.0) < 1e-9
    assert state.speed_m_s < 1e-9
    assert state.total_thrust_n == pytest.approx(X500.mass_kg * G)


def test_free_fall_accelerates_at_g_with_down_growing():
    # Given a drag-free vehicle 100 m up with its motors stopped
    start = QuadState.hovering(NO_DRAG, down_m=-100.0).replace(motor_thrusts_n=(0.0,) * 4)

    # When it falls for 2 s
    state = run(start, (0.0, 0.0, 0.0, 0.0), NO_DRAG, 2.0)

    # Then it falls at g, down grows, and it is still in the air
    assert state.v_down_m_s == pytest.approx(2.0 * G, rel=1e-6)
    assert state.down_m - start.down_m == pytest.approx(0.5 * G * 2.0 ** 2, rel=0.01)
    assert state.altitude_m < start.altitude_m and not state.on_ground


def test_free_fall_with_drag_tends_to_terminal_velocity():
    # Given a vehicle 5 km up with its motors stopped
    start = QuadState.hovering(X500, down_m=-5000.0).replace(motor_thrusts_n=(0.0,) * 4)

    # When it falls for a minute
    state = run(start, (0.0, 0.0, 0.0, 0.0), X500, 60.0, dt=1.0 / 100.0)

    # Then it falls at the speed where drag carries its weight
    assert state.v_down_m_s == pytest.approx(X500.mass_kg * G / X500.drag_vertical_n_s_m, rel=0.01)


def test_climbing_makes_down_negative():
    # Given a hovering vehicle on 20 % more than hover thrust
    f = 1.2 * X500.hover_thrust_per_motor_n

    # When a second passes
    state = run(QuadState.hovering(X500, down_m=-10.0), (f, f, f, f), X500, 1.0)

    # Then down has become more negative, climbing is positive and altitude is minus down
    assert state.down_m < -10.0
    assert state.climb_rate_m_s > 0 and state.v_down_m_s < 0
    assert state.altitude_m == -state.down_m


@pytest.mark.parametrize("roll, pitch, yaw, moves", [
    (0.0, -0.2, 0.0, "north"),          # nose down facing north
    (0.2, 0.0, 0.0, "east"),            # right wing down facing north
    (0.0, -0.2, math.pi / 2, "east"),   # nose down facing east
    (0.0, -0.2, math.pi, "south"),
    (-0.2, 0.0, math.pi / 2, "north"),  # left wing down facing east
])
def test_tilting_accelerates_toward_the_lowered_side(roll, pitch, yaw, moves):
    # Given a drag-free vehicle tilted on hover thrust
    start = QuadState.hovering(NO_DRAG, down_m=-50.0).replace(
        roll_rad=roll, pitch_rad=pitch, yaw_rad=yaw)

    # When one step passes
    state = step(start, hover_commands(NO_DRAG), NO_DRAG, DT)

    # Then it moves toward the lowered side and not sideways to it
    direction = {"north": (1, 0), "east": (0, 1), "south": (-1, 0)}[moves]
    assert state.v_north_m_s * direction[0] + state.v_east_m_s * direction[1] > 0
    assert abs(state.v_north_m_s * direction[1] - state.v_east_m_s * direction[0]) < 1e-9


def test_paper_equations_4_to_6_in_enu_agree_with_the_ned_rotation_matrix():
    # Given 50 random attitudes on hover thrust
    rng = random.Random(4)
    thrust = 4 * NO_DRAG.hover_thrust_per_motor_n
    for _ in range(50):
        roll, pitch = rng.uniform(-0.8, 0.8), rng.uniform(-0.8, 0.8)
        yaw = rng.uniform(-math.pi, math.pi)
        start = QuadState.hovering(NO_DRAG, down_m=-50.0).replace(
        roll_rad=roll, pitch_rad=pitch, yaw_rad=yaw)

        # When each steps once
        state = step(start, hover_commands(NO_DRAG), NO_DRAG, DT)
        accel = np.array(state.velocity_ned) / DT

        # Then the acceleration is the paper's thrust along -z body plus gravity, to 1e-9
        # Thrust acts along -z body: a = g e_down - (F/m) R e_z.
        expected = np.array([0, 0, G]) - thrust / NO_DRAG.mass_kg * rotation_ned_from_euler(
            roll, pitch, yaw)[:, 2]
        assert accel == pytest.approx(expected, abs=1e-9)


# --- rotation ----------------------------------------------------------------------

def test_rotor_torques_follow_the_documented_numbering_and_spin():
    # When one pair of rotors pushes harder than the other
    more = 1.0
    roll_p, _, _ = rotor_torques(more, more, 0, 0, X500)     # right rotors (1 FR, 2 RR) harder
    _, pitch_q, _ = rotor_torques(more, 0, 0, more, X500)    # front rotors (1 FR, 4 FL) harder
    _, _, yaw_r = rotor_torques(more, 0, more, 0, X500)      # CCW rotors (1, 3) harder

    # Then the right side up rolls left, the front up pitches nose up, the CCW pair yaws by drag torque
    arm = X500.arm_length_m / math.sqrt(2)
    assert roll_p == pytest.approx(-2 * arm)    # right side up -> roll left (negative)
    assert pitch_q == pytest.approx(2 * arm)    # front up -> nose up (positive pitch)
    assert yaw_r == pytest.approx(2 * X500.yaw_torque_per_thrust_m)  # drag torque, not lift x arm

    # And equal rotors give no torque at all
    assert rotor_torques(1, 1, 1, 1, X500) == (0.0, 0.0, 0.0)


def test_body_rates_carry_the_inertia_coupling_terms_of_eqs_10_to_12():
    # Given a vehicle rolling and yawing at once
    p, r = 1.0, 2.0
    start = QuadState.hovering(X500, down_m=-50.0).replace(p_rad_s=p, r_rad_s=r)

    # When one step passes
    state = step(start, hover_commands(), X500, DT)

    # Then pitch rate picks up the inertia coupling term and the other rates stay
    expected_q_dot = (X500.izz_kg_m2 - X500.ixx_kg_m2) * p * r / X500.iyy_kg_m2
    assert state.q_rad_s == pytest.approx(expected_q_dot * DT)
    assert state.p_rad_s == pytest.approx(p)    # q = 0 so no coupling into p
    assert state.r_rad_s == pytest.approx(r)    # Ix = Iy: no coupling into r


def test_euler_kinematics_turn_a_body_yaw_rate_into_yaw():
    # Given a vehicle yawing at 0.5 rad/s
    start = QuadState.hovering(X500, down_m=-50.0).replace(r_rad_s=0.5)

    # When one step passes
    state = step(start, hover_commands(), X500, DT)

    # Then yaw grows by the rate times the step
    assert state.yaw_rad == pytest.approx(0.5 * DT)

    # And rolled, the same yaw rate also pitches the nose down
    rolled = start.replace(roll_rad=0.3)    # eq. 2: r sin(roll) lowers pitch
    assert step(rolled, hover_commands(), X500, DT).pitch_rad < 0


def test_yaw_stays_wrapped_to_plus_minus_pi():
    # Given a vehicle heading just short of +pi and yawing on
    start = QuadState.hovering(X500, down_m=-50.0).replace(yaw_rad=math.pi - 0.001, r_rad_s=1.0)

    # When a tenth of a second passes
    state = run(start, hover_commands(), X500, 0.1)

    # Then its yaw comes back round just above -pi
    assert -math.pi < state.yaw_rad < -math.pi + 0.2


def test_pitch_near_ninety_degrees_stays_finite():
    # Given a vehicle pitched 90 degrees and turning
    start = QuadState.hovering(X500, down_m=-500.0).replace(
        pitch_rad=math.pi / 2, r_rad_s=0.3, q_rad_s=0.1)

    # When it flies on for 0.2 s
    state = run(start, hover_commands(), X500, 0.2)

    # Then its attitude stays finite
    assert all(math.isfinite(v) for v in state.attitude_rad)


# --- motors, drag, wind ------------------------------------------------------------

def test_motors_follow_commands_with_first_order_lags():
    # Given a hovering vehicle asked for full thrust
    fmax = X500.motor_max_thrust_n
    # When one spin-up time constant passes
    spinning_up = run(QuadState.hovering(X500, down_m=-100.0), (fmax,) * 4, X500,
                      X500.motor_time_constant_up_s, dt=1.0 / 2000.0)

    # Then the motors are 1/e from full thrust
    assert spinning_up.motor_thrusts_n[0] == pytest.approx(
        fmax - (fmax - X500.hover_thrust_per_motor_n) * math.exp(-1), rel=1e-6)

    # And asked for zero, after one spin-down time constant they are 1/e of hover thrust
    slowing = run(QuadState.hovering(X500, down_m=-100.0), (0.0,) * 4, X500,
                  X500.motor_time_constant_down_s, dt=1.0 / 2000.0)
    assert slowing.motor_thrusts_n[0] == pytest.approx(X500.hover_thrust_per_motor_n * math.exp(-1),
                                                       rel=1e-6)


def test_motor_commands_saturate_at_zero_and_max_thrust():
    # When a vehicle is commanded far past full thrust and below zero
    state = run(QuadState.hovering(X500, down_m=-1000.0), (100.0, -5.0, 100.0, -5.0), X500, 0.5)
    fmax = X500.motor_max_thrust_n

    # Then each motor stops at its full thrust or at zero
    assert state.motor_thrusts_n[0] == pytest.approx(fmax, rel=1e-6)
    assert state.motor_thrusts_n[1] == pytest.approx(0.0, abs=1e-6)
    assert all(0.0 <= f <= fmax for f in state.motor_thrusts_n)


def test_drag_acts_on_air_relative_velocity():
    # Given a 5 m/s wind from the west
    wind = (0.0, 5.0, 0.0)

    # When a still vehicle steps once
    still = step(QuadState.hovering(X500, down_m=-50.0), hover_commands(), X500, DT, wind)

    # Then drag pushes it east
    assert still.v_east_m_s == pytest.approx(X500.drag_horizontal_n_s_m / X500.mass_kg * 5.0 * DT)

    # And a vehicle drifting with the wind feels no drag
    drifting = QuadState.hovering(X500, down_m=-50.0).replace(v_east_m_s=5.0)
    with_the_wind = step(drifting, hover_commands(), X500, DT, wind)
    assert with_the_wind.v_east_m_s == pytest.approx(5.0)


# --- ground ------------------------------------------------------------------------

def test_landed_vehicle_with_motors_off_rests_on_the_ground():
    # When a landed vehicle with its motors off waits 2 s
    state = run(QuadState.landed(north_m=3.0, yaw_rad=1.0), (0.0,) * 4, X500, 2.0)

    # Then it rests where it stood, still, with its heading
    assert state.on_ground
    assert (state.north_m, state.down_m) == (3.0, 0.0)
    assert state.velocity_ned == (0.0, 0.0, 0.0)
    assert state.yaw_rad == 1.0


def test_thrust_above_weight_lifts_off_and_below_weight_stays_down():
    # When a landed vehicle gets less thrust than its weight it stays down
    f_low = 0.9 * X500.hover_thrust_per_motor_n
    assert run(QuadState.landed(), (f_low,) * 4, X500, 1.0).on_ground

    # And with more thrust than its weight it lifts off
    f_high = 1.2 * X500.hover_thrust_per_motor_n
    flying = run(QuadState.landed(), (f_high,) * 4, X500, 1.0)
    assert not flying.on_ground and flying.down_m < 0


def test_falling_vehicle_stops_at_the_ground_plane_without_sinking():
    # Given a vehicle falling from 20 m with a speed north, over ground at 2 m up
    start = QuadState.hovering(X500, down_m=-20.0).replace(
        motor_thrusts_n=(0.0,) * 4, v_north_m_s=2.0)

    # When it falls for 5 s
    state = run(start, (0.0,) * 4, X500, 5.0, ground_down_m=-2.0)

    # Then it stops on the ground, level and still, without sinking into it
    assert state.on_ground and state.down_m == -2.0
    assert state.velocity_ned == (0.0, 0.0, 0.0)
    assert (state.roll_rad, state.pitch_rad) == (0.0, 0.0)


# --- integration and input checks --------------------------------------------------

@pytest.mark.parametrize("dt", [1.0 / 250.0, 1.0 / 500.0])
def test_closed_loop_flight_is_stable_and_agrees_at_250_and_500_hz(dt):
    # Given the controller flying a hovering vehicle to a point 12 m away with a new heading
    controller = Controller(X500)
    state = QuadState.hovering(X500, down_m=-10.0)
    target = ControlTarget.position(10.0, -5.0, -15.0, yaw_rad=1.0)

    # When it flies for 8 s at this step rate
    for _ in range(round(8.0 / dt)):
        state = step(state, controller.update(state, target, dt), X500, dt)

    # Then it arrives, faces the heading and stops, whatever the rate
    assert state.position_ned == pytest.approx((10.0, -5.0, -15.0), abs=0.1)
    assert state.yaw_rad == pytest.approx(1.0, abs=0.01)
    assert state.speed_m_s < 0.1


def test_random_finite_commands_keep_the_state_finite():
    # Given a hovering vehicle
    rng = random.Random(7)
    state = QuadState.hovering(X500, down_m=-200.0)

    # When it gets 1000 random motor commands, some out of range, in random wind
    for _ in range(1000):
        cmds = tuple(rng.uniform(-1.0, 2.0 * X500.motor_max_thrust_n) for _ in range(4))
        state = step(state, cmds, X500, DT, (rng.gauss(0, 3), rng.gauss(0, 3), 0.0))

    # Then every part of its state stays finite
    values = (*state.position_ned, *state.velocity_ned, *state.attitude_rad,
              *state.body_rates_rad_s, *state.motor_thrusts_n)
    assert all(math.isfinite(v) for v in values)


@pytest.mark.parametrize("commands, dt, wind", [
    ((float("nan"), 0, 0, 0), DT, (0, 0, 0)),
    ((1, 1, 1, float("inf")), DT, (0, 0, 0)),
    ((1, 1, 1, 1), DT, (0, float("nan"), 0)),
    ((1, 1, 1, 1), 0.0, (0, 0, 0)),
    ((1, 1, 1, 1), float("nan"), (0, 0, 0)),
])
def test_non_finite_inputs_are_rejected_with_a_typed_error(commands, dt, wind):
    with pytest.raises(InvalidInput):
        step(QuadState.hovering(X500), commands, X500, dt, wind)


def test_state_helpers_report_units_in_their_names():
    state = QuadState(north_m=1, east_m=2, down_m=-3, v_north_m_s=3, v_east_m_s=4, v_down_m_s=-12)
    assert state.altitude_m == 3
    assert state.ground_speed_m_s == 5
    assert state.speed_m_s == 13
    assert state.climb_rate_m_s == 12
    assert state.position_ned == (1, 2, -3)


def test_the_physics_core_loads_no_file_reader_socket_or_mavlink():
    # dynamics, controller and wind stay pure: not even their imports pull in I/O
    # (numpy itself brings `time` and `threading`, which is why those are not listed).
    code = ("import sys, sim.physics.dynamics, sim.physics.controller, sim.physics.wind; "
            "print(sorted(m for m in ('yaml', 'socket', 'pymavlink', 'asyncio', 'select') "
            "if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, cwd=Path(__file__).resolve().parents[2])
    assert out.stdout.strip() == "[]"
