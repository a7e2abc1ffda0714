"""The compiled kernels (sim/physics/_cascade.c) are their pure-Python references
bit for bit: Controller = ReferenceController, dynamics.step = step_reference,
_cascade.allocate = mixer.allocate. Same outputs, same controller state after
every cycle, same errors. Floats compare by their bytes, never approximately."""

from __future__ import annotations

import dataclasses
import math
import struct

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from companion.core.errors import InvalidInput
from sim.physics import _cascade
from sim.physics.control_target import ControlTarget
from sim.physics.controller import Controller
from sim.physics.controller_params import ControllerParams
from sim.physics.controller_reference import ReferenceController
from sim.physics.dynamics import QuadState, step, step_reference
from sim.physics.mixer import allocate, mixer_constants
from sim.vehicle_file import default_vehicle

X500 = default_vehicle()
MANY = settings(max_examples=300, deadline=None)
# Gains that reach every branch: the defaults, derivative feed-forward, tight
# limits (acceleration, tilt, thrust: saturating the mixer), no braking cap,
# a thrust floor a steep descent reaches.
PARAMS = [ControllerParams(),
          ControllerParams(position_derivative_ff=True),
          ControllerParams(acc_max_xy_m_s2=1.0, acc_max_up_m_s2=0.5, acc_max_down_m_s2=0.5,
                           tilt_max_rad=0.2, thrust_max=0.5, vel_max_xy_m_s=2.0),
          ControllerParams(brake_fraction=0.0, rate_i_rp=200.0, rate_int_max_rad_s2=100.0,
                           rate_p_rp=400.0, rate_p_yaw=300.0, thrust_min=0.0),
          ControllerParams(vel_d_z=0.3, vel_i_z=0.0, att_p_yaw=0.0, rate_max_yaw_rad_s=0.1),
          ControllerParams(acc_max_down_m_s2=15.0, thrust_min=0.4)]
# ... and gains drawn at random: defaults like 2.0 multiply exactly, which would
# hide an operation done in the wrong order.
GAIN_RANGES = {"pos_p_xy": (0.1, 3), "pos_p_z": (0.1, 3), "vel_p_xy": (0.1, 6), "vel_i_xy": (0, 3),
               "vel_d_xy": (0, 1), "vel_p_z": (0.1, 8), "vel_i_z": (0, 5), "vel_d_z": (0, 1),
               "vel_max_xy_m_s": (0.5, 20), "acc_max_xy_m_s2": (0.3, 12), "acc_max_up_m_s2": (0.3, 8),
               "acc_max_down_m_s2": (0.3, 12), "brake_fraction": (0, 1), "tilt_max_rad": (0.05, 1.4),
               "tilt_max_land_rad": (0.05, 1.4), "att_p_roll": (0, 12), "att_p_pitch": (0, 12),
               "att_p_yaw": (0, 6), "rate_p_rp": (0, 60), "rate_i_rp": (0, 60), "rate_d_rp": (0, 0.2),
               "rate_p_yaw": (0, 30), "rate_i_yaw": (0, 20), "rate_int_max_rad_s2": (0, 30)}
gains = st.sampled_from(PARAMS) | st.builds(
    ControllerParams, position_derivative_ff=st.booleans(),
    **{name: st.floats(lo, hi, allow_nan=False, allow_infinity=False) for name, (lo, hi) in GAIN_RANGES.items()})
REFERENCE_STATE = ("_int_n", "_int_e", "_int_d", "_int_p", "_int_q", "_int_r", "_prev_vel", "_prev_pq",
                   "_yaw_hold", "_rp_saturated", "_yaw_saturated", "velocity_setpoint_ned",
                   "acceleration_setpoint_ned", "attitude_setpoint_rad", "thrust_setpoint_n")


def exact(value):
    """`value` with every number as its float64 bytes (bools and None kept): equal iff bit-identical."""
    if value is None or isinstance(value, bool):
        return value
    if isinstance(value, (tuple, list)):
        return tuple(exact(v) for v in value)
    return struct.pack("<d", value)


def kernel_state(c: Controller) -> dict:
    """The compiled controller's memory, in ReferenceController's attributes."""
    m = c._memory
    v, r, pv, pq, yh, sat = (_cascade.INT_VEL, _cascade.INT_RATE, _cascade.PREV_VEL, _cascade.PREV_PQ,
                             _cascade.YAW_HOLD, _cascade.SATURATED)
    return {"_int_n": m[v], "_int_e": m[v + 1], "_int_d": m[v + 2],
            "_int_p": m[r], "_int_q": m[r + 1], "_int_r": m[r + 2],
            "_prev_vel": (m[pv + 1], m[pv + 2], m[pv + 3]) if m[pv] else None,
            "_prev_pq": (m[pq + 1], m[pq + 2]) if m[pq] else None,
            "_yaw_hold": m[yh + 1] if m[yh] else None,
            "_rp_saturated": bool(m[sat]), "_yaw_saturated": bool(m[sat + 1]),
            "velocity_setpoint_ned": c.velocity_setpoint_ned,
            "acceleration_setpoint_ned": c.acceleration_setpoint_ned,
            "attitude_setpoint_rad": c.attitude_setpoint_rad, "thrust_setpoint_n": c.thrust_setpoint_n}


def assert_same_state(c: Controller, ref: ReferenceController) -> None:
    got = kernel_state(c)
    want = {name: getattr(ref, name) for name in REFERENCE_STATE}
    assert {k: exact(v) for k, v in got.items()} == {k: exact(v) for k, v in want.items()}, (got, want)


def raised(call, *args):
    """(exception type, message) of call(*args), or None."""
    try:
        call(*args)
    except (InvalidInput, ValueError) as e:
        return type(e), str(e)
    return None


def num(lo, hi):
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False)


def maybe(strategy):
    return st.none() | strategy


# A state anywhere a flight goes, and past it: angles beyond +-pi, fast rates, on the ground or not.
states = st.builds(QuadState, num(-500, 500), num(-500, 500), num(-200, 5), num(-30, 30), num(-30, 30),
                   num(-15, 15), num(-4, 4), num(-4, 4), num(-7, 7), num(-20, 20), num(-20, 20),
                   num(-20, 20), st.tuples(*[num(0, 12)] * 4), st.booleans())
# Every set/None pattern of the target's fields, values from still to wild.
targets = st.builds(ControlTarget, maybe(num(-600, 600)), maybe(num(-600, 600)), maybe(num(-250, 10)),
                    maybe(num(-20, 20)), maybe(num(-20, 20)), maybe(num(-8, 8)), maybe(num(-12, 12)),
                    maybe(num(-12, 12)), maybe(num(-15, 15)), maybe(num(-10, 10)), maybe(num(-6, 6)))
dts = st.sampled_from([1 / 250, 1 / 500, 1 / 50]) | num(1e-5, 0.2)
# Cycles of one controller: (state, index of the target, dt); targets repeat, so the unpack cache is used.
cycles = st.lists(st.tuples(states, st.integers(0, 2), dts), min_size=1, max_size=8)


@MANY
@given(gains, st.lists(targets, min_size=3, max_size=3), cycles)
def test_controller_cycles_are_the_reference_bit_for_bit_and_so_is_its_state(params, target_list, steps):
    # Given the compiled controller and the Python reference, same gains
    c, ref = Controller(X500, params), ReferenceController(X500, params)

    # When both run the same cycles (random states, targets with None axes, dt)
    for state, i, dt in steps:
        got, want = c.update(state, target_list[i], dt), ref.update(state, target_list[i], dt)

        # Then the commands and everything the controller keeps are identical
        assert exact(got) == exact(want)
        assert_same_state(c, ref)


@settings(max_examples=60, deadline=None)
@given(gains, st.lists(targets, min_size=1, max_size=4), states,
       st.sampled_from([1 / 250, 1 / 500]), st.tuples(num(-8, 8), num(-8, 8), num(-2, 2)))
def test_closed_loop_flights_are_the_reference_bit_for_bit(params, target_list, start, dt, wind):
    # Given both controllers and both dynamics flying from the same state
    c, ref = Controller(X500, params), ReferenceController(X500, params)
    a = b = start

    # When they fly 2 s through a few targets in wind (integrators wind up, mixers saturate)
    for k in range(round(2.0 / dt)):
        target = target_list[k * len(target_list) * 2 // round(2.0 / dt) % len(target_list)]
        a = step(a, c.update(a, target, dt), X500, dt, wind)
        b = step_reference(b, ref.update(b, target, dt), X500, dt, wind)

        # Then every state and the controller's memory are the same
        assert exact(a[:12]) == exact(b[:12]) and exact(a[12]) == exact(b[12]) and a[13] is b[13]
    assert_same_state(c, ref)


@MANY
@given(gains, targets, st.lists(states, min_size=1, max_size=6), dts)
def test_reset_and_idle_forget_the_same_state(params, target, cycle_states, dt):
    # Given both controllers after some cycles
    c, ref = Controller(X500, params), ReferenceController(X500, params)
    for state in cycle_states:
        c.update(state, target, dt)
        ref.update(state, target, dt)

    # When they go idle (which resets), then fly on
    assert exact(c.idle()) == exact(ref.idle())
    assert_same_state(c, ref)
    assert exact(c.update(cycle_states[0], target, dt)) == exact(ref.update(cycle_states[0], target, dt))

    # Then reset leaves them as new
    c.reset()
    ref.reset()
    assert_same_state(c, ref)
    assert_same_state(Controller(X500, params), ref)


@MANY
@given(num(-20, 80), num(-20, 20), num(-20, 20), num(-2, 2),
       st.sampled_from([X500, dataclasses.replace(X500, motor_max_thrust_n=5.5)]))
def test_mixer_allocation_is_the_reference_bit_for_bit_saturated_or_not(thrust, tau_p, tau_q, tau_r, vehicle):
    # Given thrusts and torques from hover to far beyond what the motors can do
    mixer = mixer_constants(vehicle)

    # Then the compiled allocator gives the same thrusts and the same shares
    assert exact(_cascade.allocate(mixer, thrust, tau_p, tau_q, tau_r)) == \
        exact(allocate(mixer, thrust, tau_p, tau_q, tau_r))


@MANY
@given(states, st.tuples(*[num(-5, 15)] * 4), dts, st.tuples(num(-15, 15), num(-15, 15), num(-5, 5)),
       st.sampled_from([0.0, -1.0, 0, 2]))
def test_dynamics_step_is_the_reference_bit_for_bit(state, commands, dt, wind, ground):
    # When the compiled step and the reference advance the same state (commands out of range too)
    got = step(state, commands, X500, dt, wind, ground)
    want = step_reference(state, commands, X500, dt, wind, ground)

    # Then the new states are identical, down to which objects a vehicle on the ground keeps
    assert type(got) is QuadState
    assert exact(got[:12]) == exact(want[:12]) and exact(got[12]) == exact(want[12])
    assert got.on_ground is want.on_ground
    assert [type(v) for v in got] == [type(v) for v in want]


@pytest.mark.parametrize("pitch", [math.pi / 2, -math.pi / 2, math.nextafter(math.pi / 2, 0.0)])
def test_a_vertical_pitch_keeps_cos_pitch_off_zero_as_the_reference_does(pitch):
    state = QuadState.hovering(X500).replace(pitch_rad=pitch, q_rad_s=0.3, r_rad_s=0.2)
    got, want = step(state, (4.0,) * 4, X500, 0.004), step_reference(state, (4.0,) * 4, X500, 0.004)
    assert exact(got[:12]) == exact(want[:12])


def outcome(call, *args):
    """('ok', result) or (exception type, message)."""
    try:
        return "ok", call(*args)
    except Exception as e:      # whatever the reference raises, the kernel must raise too
        return type(e), str(e)


ANY = st.floats(allow_nan=False, allow_infinity=False)


@settings(max_examples=200, deadline=None)
@given(st.lists(st.tuples(st.builds(QuadState, *[ANY] * 12, st.tuples(*[ANY] * 4), st.booleans()),
                          st.builds(ControlTarget, *[maybe(ANY)] * 11),
                          st.floats(min_value=1e-300, max_value=1e300)), min_size=1, max_size=4),
       st.tuples(*[ANY] * 4), st.tuples(*[ANY] * 3), ANY)
def test_anywhere_in_the_float_range_the_kernels_are_the_reference_overflow_and_nan_included(
        cycles, commands, wind, ground):
    # Given finite inputs of any size, whose arithmetic overflows to inf and NaN
    c, ref = Controller(X500), ReferenceController(X500)
    for state, target, dt in cycles:
        # Then the controller returns or raises the same, and keeps the same state
        got, want = outcome(c.update, state, target, dt), outcome(ref.update, state, target, dt)
        assert got[0] == want[0] and (exact(got[1]) == exact(want[1]) if got[0] == "ok" else got == want)
        assert_same_state(c, ref)

        # And so does the dynamics step
        got = outcome(step, state, commands, X500, dt, wind, ground)
        want = outcome(step_reference, state, commands, X500, dt, wind, ground)
        assert got[0] == want[0]
        if got[0] == "ok":
            assert exact(got[1][:12]) == exact(want[1][:12]) and exact(got[1][12]) == exact(want[1][12])
        else:
            assert got == want


def test_integer_inputs_are_read_as_python_arithmetic_reads_them():
    # Given a landed vehicle at integer coordinates, integer commands and ground height
    state = QuadState.landed(north_m=5, east_m=-3, down_m=0)

    # When it steps on the ground, then lifts off
    for commands in [(0, 0, 0, 0), (20, 20, 20, 20), (20, 20, 20, 20)]:
        got, want = step(state, commands, X500, 0.004, (0, 0, 0), 0), \
            step_reference(state, commands, X500, 0.004, (0, 0, 0), 0)

        # Then the compiled step keeps the same values and the same objects
        assert exact(got[:12]) == exact(want[:12]) and [type(v) for v in got] == [type(v) for v in want]
        state = got


BAD_DT = [0.0, -0.004, math.nan, math.inf, -math.inf]


@pytest.mark.parametrize("dt", BAD_DT)
def test_a_bad_dt_raises_the_same_invalid_input_before_anything_changes(dt):
    # Given both controllers after one cycle
    hover, target = QuadState.hovering(X500), ControlTarget.position(1.0, 2.0, -12.0)
    c, ref = Controller(X500), ReferenceController(X500)
    c.update(hover, target, 0.004)
    ref.update(hover, target, 0.004)
    before = bytes(c._memory)

    # Then a bad dt raises the same error in the controller and in the dynamics, changing nothing
    assert raised(c.update, hover, target, dt) == raised(ref.update, hover, target, dt) is not None
    assert bytes(c._memory) == before
    assert raised(step, hover, (1.0,) * 4, X500, dt) == raised(step_reference, hover, (1.0,) * 4, X500, dt) \
        is not None


@pytest.mark.parametrize("field", range(12))
@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_a_non_finite_state_raises_the_same_invalid_input(field, bad):
    # Given a state with one non-finite number
    state = QuadState(*[bad if i == field else 0.5 for i in range(12)], (1.0,) * 4, False)
    target = ControlTarget.velocity(1.0, 0.0, 0.0)

    # Then the controller rejects it as the reference does
    c = Controller(X500)
    assert raised(c.update, state, target, 0.004) == raised(ReferenceController(X500).update, state, target,
                                                            0.004) is not None
    assert bytes(c._memory) == bytes(Controller(X500)._memory)

    # And the dynamics (which take any state) agree: a NaN flows through, an infinite angle is a
    # math domain error
    got, want = raised(step, state, (1.0,) * 4, X500, 0.004), raised(step_reference, state, (1.0,) * 4, X500,
                                                                     0.004)
    assert got == want
    if got is None:
        a, b = step(state, (1.0,) * 4, X500, 0.004), step_reference(state, (1.0,) * 4, X500, 0.004)
        assert [math.isnan(v) for v in a[:12]] == [math.isnan(v) for v in b[:12]]
        assert [v for v in a[:12] if not math.isnan(v)] == [v for v in b[:12] if not math.isnan(v)]


@pytest.mark.parametrize("commands, wind", [((math.nan, 1.0, 1.0, 1.0), (0.0, 0.0, 0.0)),
                                            ((1.0, 1.0, 1.0, math.inf), (0.0, 0.0, 0.0)),
                                            ([1.0, 1.0, 1.0, 1.0], (0.0, -math.inf, 0.0)),
                                            ((1.0, 1.0, 1.0, 1.0), [0.0, 0.0, math.nan])])
def test_non_finite_commands_or_wind_raise_the_same_invalid_input(commands, wind):
    hover = QuadState.hovering(X500)
    got = raised(step, hover, commands, X500, 0.004, wind)
    assert got == raised(step_reference, hover, commands, X500, 0.004, wind)
    assert got is not None and got[0] is InvalidInput


def test_the_memory_layout_is_the_kernels():
    # The Controller's arrays are the sizes the kernel reads; the slots do not overlap
    c = Controller(X500)
    assert len(c._gains) == _cascade.GAINS_SIZE and len(c._memory) == _cascade.STATE_SIZE
    slots = [_cascade.INT_VEL, _cascade.INT_RATE, _cascade.PREV_VEL, _cascade.PREV_PQ, _cascade.YAW_HOLD,
             _cascade.SATURATED, _cascade.VEL_SP, _cascade.ACC_SP, _cascade.ATT_SP, _cascade.THRUST_SP]
    widths = [3, 3, 4, 3, 2, 2, 3, 3, 3, 1]
    assert [a + w for a, w in zip(slots, widths)] == slots[1:] + [_cascade.STATE_SIZE]
