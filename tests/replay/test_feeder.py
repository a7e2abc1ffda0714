"""Our own .tlog as the driver loop's transport: how the records split into
the loop passes that wrote them."""

from companion.mavlink import dialect
from companion.mavlink.codec import Codec
from companion.mavlink.tlog import TlogRecord
from companion.replay.feeder import LogFeeder

OURS = 191
PX4, COMPANION = Codec(1, 1), Codec(1, OURS)


def record(t_s: float, codec: Codec | None) -> TlogRecord:
    if codec is None:                     # an id our dialect lacks
        return TlogRecord(t_s, b"\xfd unknown", None)
    raw = codec.encode(dialect.MAVLink_heartbeat_message(2, 12, 0, 0, 4, 3))
    return TlogRecord(t_s, raw, Codec(255, 0).decode_frame(raw).message)


def passes(records):
    feeder = LogFeeder(records, OURS)
    out = []
    feeder.wait()
    while feeder.has_pass():
        out.append((feeder.now(), len(feeder.current.inbound), len(feeder.current.outbound), feeder.is_last))
        feeder.wait()
    return out, feeder


def test_a_pass_is_inbound_then_ours_at_one_time_and_ends_where_time_changes_or_inbound_follows_ours():
    log = [record(1.0, PX4), record(1.0, PX4), record(1.0, COMPANION), record(1.0, COMPANION),  # one pass
           record(1.0, PX4), record(1.0, COMPANION),          # same time, inbound after ours: the next pass
           record(2.0, PX4),                                  # a pass whose tick sent nothing
           record(3.0, COMPANION), record(3.5, COMPANION)]    # two ticks with nothing received
    out, feeder = passes(log)
    assert out == [(1.0, 2, 2, False), (1.0, 1, 1, False), (2.0, 1, 0, False), (3.0, 0, 1, False),
                   (3.5, 0, 1, True)]
    assert feeder.inbound == 4 and feeder.outbound == 5 and feeder.records_reached == len(log)


def test_unknown_ids_are_counted_and_skipped_and_time_is_whole_microseconds():
    out, feeder = passes([record(1.0000004, PX4), record(1.0, None), record(1.0000001, COMPANION)])
    assert out == [(1.0, 1, 1, True)] and feeder.unknown == 1


def test_received_bytes_decode_to_the_readers_packets_and_what_the_driver_sends_is_kept():
    feeder = LogFeeder([record(1.0, PX4), record(1.0, COMPANION)], OURS)
    feeder.wait()
    (raw,) = feeder.receive()
    (packet,) = feeder.decoded(raw)
    assert packet is feeder.current.inbound[0]                  # no second decoding
    other = PX4.encode(dialect.MAVLink_heartbeat_message(2, 12, 0, 0, 4, 3))
    assert feeder.decoded(other)[0].message.get_type() == "HEARTBEAT"   # anything else: decoded
    assert feeder.send(b"regenerated") and feeder.take_sent() == [b"regenerated"]
