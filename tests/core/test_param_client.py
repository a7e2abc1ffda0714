"""The parameter client: read first, set, verify by the echo, retry, report, restore.
Given a small working autopilot parameter table / When the client runs / Then ..."""

import math

import pytest

from companion.core.param_client import ParamClient, ParamReport, decode, encode
from companion.core.protocol import PARAM_TYPE_INT32, PARAM_TYPE_REAL32, ParamRead, ParamSet, ParamValue


class FakeAutopilot:
    """A parameter table that answers like PX4 (bytewise INT32) or ArduPilot: reads by name,
    sets echoed with the value held; `refuse` keeps the old value, `drop` loses the next n packets."""

    def __init__(self, params, *, bytewise=True, refuse=(), drop=0):
        self.params = dict(params)              # name -> (value, type)
        self.bytewise = bytewise
        self.refuse = set(refuse)
        self.drop = drop
        self.sets = []

    def answer(self, out):
        replies = []
        for msg in out:
            if self.drop:
                self.drop -= 1
                continue
            if msg.name not in self.params:
                continue                        # unknown: no PARAM_VALUE at all
            value, kind = self.params[msg.name]
            if isinstance(msg, ParamSet):
                self.sets.append((msg.name, decode(msg.raw, kind, self.bytewise)))
                if msg.name not in self.refuse:
                    value = decode(msg.raw, kind, self.bytewise)
                    self.params[msg.name] = (value, kind)
            replies.append(ParamValue(msg.name, encode(value, kind, self.bytewise), kind))
        return replies


def run(client, autopilot, t0=0.0, t1=10.0, dt=0.05):
    t = t0
    while t < t1:
        for reply in autopilot.answer(client.tick(t)):
            client.handle(reply, t)
        t = round(t + dt, 6)
    return t


PX4 = {"COM_OBL_RC_ACT": (0, PARAM_TYPE_INT32), "RTL_RETURN_ALT": (60.0, PARAM_TYPE_REAL32),
       "GF_ACTION": (1, PARAM_TYPE_INT32)}


def test_int32_parameters_round_trip_bytewise_and_as_a_cast():
    for value in (0, 1, 5, -1, 2**31 - 1):
        assert decode(encode(value, PARAM_TYPE_INT32, True), PARAM_TYPE_INT32, True) == value
        assert encode(value, PARAM_TYPE_INT32, False) == float(value)
    assert encode(5, PARAM_TYPE_INT32, True) != 5.0          # PX4's bits, not the number
    assert decode(96.5, PARAM_TYPE_REAL32, True) == 96.5


def test_each_parameter_is_read_before_it_is_set_and_the_set_is_verified_by_its_echo():
    # Given PX4's parameters and a client wanting Hold on offboard loss and a 96 m return
    autopilot = FakeAutopilot(PX4)
    client = ParamClient(bytewise=True)
    client.want("COM_OBL_RC_ACT", 5)
    client.want("RTL_RETURN_ALT", 96.0)

    # When it runs
    first = client.tick(0.0)
    run(client, autopilot)

    # Then it read both first, set both, and remembers the originals
    assert first == [ParamRead("COM_OBL_RC_ACT"), ParamRead("RTL_RETURN_ALT")]
    assert autopilot.params["COM_OBL_RC_ACT"] == (5, PARAM_TYPE_INT32)
    assert autopilot.params["RTL_RETURN_ALT"] == (96.0, PARAM_TYPE_REAL32)
    assert client.changed() == {"COM_OBL_RC_ACT": (0, 5), "RTL_RETURN_ALT": (60.0, 96.0)}
    assert [(r.name, r.outcome) for r in client.reports] == [("COM_OBL_RC_ACT", "set"), ("RTL_RETURN_ALT", "set")]
    assert not client.busy


def test_a_parameter_already_at_the_wanted_value_is_not_written_nor_restored():
    autopilot = FakeAutopilot(PX4)
    client = ParamClient(bytewise=True)
    client.want("RTL_RETURN_ALT", 60.0)
    run(client, autopilot)
    client.restore()
    run(client, autopilot, 10.0, 20.0)
    assert autopilot.sets == [] and client.changed() == {}


@pytest.mark.parametrize("dropped", [1, 2])
def test_a_dropped_read_or_set_is_sent_again_after_the_timeout(dropped):
    # Given an autopilot that loses the first packets it is sent
    autopilot = FakeAutopilot(PX4, drop=dropped)
    client = ParamClient(bytewise=True, timeout_s=1.0)
    client.want("COM_OBL_RC_ACT", 5)

    # When the client runs for a few seconds
    run(client, autopilot, 0.0, 5.0)

    # Then the value is set all the same
    assert autopilot.params["COM_OBL_RC_ACT"] == (5, PARAM_TYPE_INT32)
    assert [r.outcome for r in client.reports] == ["set"]


def test_a_refused_set_is_retried_then_reported_and_the_others_go_on():
    # Given an autopilot that keeps its GF_ACTION whatever it is sent
    autopilot = FakeAutopilot(PX4, refuse={"GF_ACTION"})
    client = ParamClient(bytewise=True, retries=3)
    client.want("GF_ACTION", 2)
    client.want("COM_OBL_RC_ACT", 5)

    run(client, autopilot)

    # Then it tried three times, says it was refused with the value kept, and set the other one
    assert [name for name, _ in autopilot.sets].count("GF_ACTION") == 3
    outcomes = {r.name: (r.outcome, r.value, r.wanted) for r in client.reports}
    assert outcomes["GF_ACTION"] == ("refused", 1, 2)
    assert outcomes["COM_OBL_RC_ACT"][0] == "set"
    assert not client.busy and "GF_ACTION" not in client.changed()


def test_an_unknown_parameter_is_reported_and_never_written():
    autopilot = FakeAutopilot(PX4)
    client = ParamClient(bytewise=True, retries=3)
    client.want("NO_SUCH_PARAM", 1)
    run(client, autopilot)
    assert [(r.name, r.outcome) for r in client.reports] == [("NO_SUCH_PARAM", "unknown")]
    assert autopilot.sets == [] and not client.busy


def test_restore_puts_back_every_original_the_client_changed():
    # Given two parameters set and one left as it was
    autopilot = FakeAutopilot(PX4)
    client = ParamClient(bytewise=True)
    client.want("COM_OBL_RC_ACT", 5)
    client.want("RTL_RETURN_ALT", 96.0)
    client.want("GF_ACTION", 1)
    t = run(client, autopilot)

    # When it hands back
    client.restore()
    assert client.busy
    run(client, autopilot, t, t + 5.0)

    # Then the autopilot holds its originals again
    assert autopilot.params == PX4
    assert sorted(r.name for r in client.reports if r.outcome == "restored") == ["COM_OBL_RC_ACT", "RTL_RETURN_ALT"]
    assert not client.busy


def test_a_want_raised_in_flight_writes_again_and_restore_still_goes_to_the_first_original():
    autopilot = FakeAutopilot(PX4)
    client = ParamClient(bytewise=True)
    client.want("RTL_RETURN_ALT", 70.0)
    t = run(client, autopilot)
    client.want("RTL_RETURN_ALT", 96.0)               # a higher lid came into view
    t = run(client, autopilot, t, t + 5)
    assert autopilot.params["RTL_RETURN_ALT"][0] == 96.0
    client.restore()
    run(client, autopilot, t, t + 5)
    assert autopilot.params["RTL_RETURN_ALT"][0] == 60.0


def test_an_ardupilot_int_is_sent_as_a_plain_float():
    autopilot = FakeAutopilot({"FENCE_ENABLE": (0, PARAM_TYPE_INT32)}, bytewise=False)
    client = ParamClient(bytewise=False)
    client.want("FENCE_ENABLE", 1)
    sent = []
    t = 0.0
    while t < 3:
        out = client.tick(t)
        sent += out
        for reply in autopilot.answer(out):
            client.handle(reply, t)
        t += 0.05
    assert ParamSet("FENCE_ENABLE", 1.0, PARAM_TYPE_INT32) in sent
    assert autopilot.params["FENCE_ENABLE"] == (1.0, PARAM_TYPE_INT32) and math.isclose(client.value("FENCE_ENABLE"), 1)


def test_a_restore_the_autopilot_refuses_is_reported_with_the_value_it_kept():
    autopilot = FakeAutopilot(PX4)
    client = ParamClient(bytewise=True, retries=2)
    client.want("COM_OBL_RC_ACT", 5)
    t = run(client, autopilot)
    autopilot.refuse.add("COM_OBL_RC_ACT")
    client.restore()
    run(client, autopilot, t, t + 5)
    assert client.reports[-1] == ParamReport("COM_OBL_RC_ACT", "restore_failed", 5, 0)
    assert not client.busy
