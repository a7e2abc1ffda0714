"""The one driver loop, over in-memory pipes: what it records and in which
order, which link may say what, what it contains and what it lets through,
and when its loop waits, passes and ends."""

import pytest

from companion.configfiles.reader import load_species
from companion.core.config import CompanionConfig
from companion.core.node import Node, Phase
from companion.mavlink import dialect
from companion.mavlink.bridge import CompanionBridge
from companion.mavlink.codec import Codec
from companion.mavlink.driver import Driver, PassKind, Port
from companion.mavlink.transport import MemoryPipe

T0 = 1_800_000_000.0


def heartbeat():
    return dialect.MAVLink_heartbeat_message(dialect.MAV_TYPE_QUADROTOR, dialect.MAV_AUTOPILOT_PX4,
                                             dialect.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, 4 << 16 | 3 << 24,
                                             dialect.MAV_STATE_ACTIVE, 3)


def position(t_s=0.0):
    return dialect.MAVLink_local_position_ned_message(int(t_s * 1000), 0.0, 0.0, -10.0, 0, 0, 0)


class Recording(list):
    def __call__(self, now, raw, outgoing):
        self.append((now, raw, outgoing))


def driver_with(*detectors: MemoryPipe, contain=None):
    bridge = CompanionBridge(Node(CompanionConfig(), load_species()))
    autopilot = MemoryPipe("autopilot")
    ports = [Port("autopilot", autopilot, bridge.codec.decode_packets)]
    ports += [Port("detector", pipe, Codec(1, 191).decode_packets) for pipe in detectors]
    record = Recording()
    return Driver(bridge, ports, record=record, contain=contain), autopilot, record


def test_a_pass_records_what_arrived_then_what_the_tick_sent_all_at_its_now():
    driver, autopilot, record = driver_with()
    px4 = Codec(1, 1)
    sent_by_px4 = [px4.encode(heartbeat()), px4.encode(position())]
    autopilot.put(sent_by_px4[0] + sent_by_px4[1])          # two packets in one datagram

    driver.step(T0)

    sent = autopilot.take()
    assert sent, "the companion's first tick sends its HEARTBEAT"
    assert record == [(T0, raw, False) for raw in sent_by_px4] + [(T0, raw, True) for raw in sent]
    assert driver.node.autopilot == (1, 1)


def test_a_detector_link_carries_tracks_only():
    detector = MemoryPipe("detector")
    driver, _, record = driver_with(detector)
    detector.put(Codec(1, 1).encode(heartbeat()))
    driver.step(T0)
    assert driver.node.autopilot is None                # an autopilot's HEARTBEAT on the wrong link
    assert record[0][2] is False                       # it still crossed the wire: recorded


def test_without_contain_an_exception_in_the_core_propagates():
    driver, autopilot, _ = driver_with()

    def broken(msg, now, link="autopilot"):
        raise KeyError("corrupt state")

    driver.bridge.receive_message = broken
    autopilot.put(Codec(1, 1).encode(heartbeat()))
    with pytest.raises(KeyError):
        driver.step(T0)


def test_with_contain_a_failing_message_and_tick_are_handed_over_and_the_pass_goes_on():
    seen = []
    driver, autopilot, _ = driver_with(contain=lambda stage, exc: seen.append((stage, type(exc))))

    def broken_receive(msg, now, link="autopilot"):
        raise KeyError("corrupt state")

    def broken_tick(now, send=None):
        raise RuntimeError("planner bug")

    driver.bridge.receive_message = broken_receive
    driver.bridge.tick = broken_tick
    autopilot.put(Codec(1, 1).encode(heartbeat()))
    driver.step(T0)
    assert seen == [("HEARTBEAT from autopilot", KeyError), ("tick", RuntimeError)]


def test_a_shutdown_pass_sends_and_records_the_nodes_last_words_instead_of_a_tick():
    driver, autopilot, record = driver_with()
    driver.step(T0, PassKind.SHUTDOWN)
    sent = autopilot.take()
    texts = [m.text for raw in sent for m in Codec(1, 1).decode(raw) if m.get_type() == "STATUSTEXT"]
    assert texts == ["Companion shutting down: stopped"] and driver.node.phase is Phase.STOPPED
    assert [r[1] for r in record] == sent


def test_a_receive_pass_hands_messages_over_but_sends_nothing():
    driver, autopilot, record = driver_with()
    autopilot.put(Codec(1, 1).encode(heartbeat()))
    driver.step(T0, PassKind.RECEIVE)
    assert driver.node.autopilot == (1, 1) and autopilot.take() == [] and len(record) == 1


def test_a_failed_send_is_not_recorded():
    driver, autopilot, record = driver_with()
    autopilot.close()
    driver.step(T0)
    assert record == []


def test_the_loop_waits_between_passes_until_done_and_asks_running_before_each_pass():
    """Given a pipe whose wait moves a fake clock, When the loop runs until
    three passes are done, Then it waited twice (not after the last pass),
    each pass saw the clock of its own wait, and before_tick ran in every pass."""
    clock = [T0]
    waits, passes, before = [], [], []
    bridge = CompanionBridge(Node(CompanionConfig(), load_species()))
    pipe = MemoryPipe(on_wait=lambda s: (waits.append(s), clock.__setitem__(0, clock[0] + s)))
    driver = Driver(bridge, [Port("autopilot", pipe, bridge.codec.decode_packets)],
                    before_tick=before.append)
    driver.run(lambda: clock[0], wait_s=0.02, done=lambda: len(passes) == 3, after_pass=passes.append)
    assert waits == [0.02, 0.02]
    assert passes == before == [T0, T0 + 0.02, T0 + 0.04]

    passes.clear()
    driver.run(lambda: clock[0], wait_s=0.5, done=lambda: False, running=lambda: len(passes) < 2,
               after_pass=passes.append, wait_first=True)
    assert len(passes) == 2 and passes[0] == T0 + 0.04 + 0.5    # it waited before the first pass
