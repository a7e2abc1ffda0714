"""companion.mavlink.unpack builds, from a checked frame or a bare payload,
the very message object pymavlink's MAVLink.decode builds."""

from pathlib import Path

import pytest

from companion.mavlink import dialect
from companion.mavlink.codec import Codec
from companion.mavlink.framing import split_packets
from companion.mavlink.unpack import message_from_frame, message_from_payload
from sim.scenario import load_scenario
from sim.world import World

SHORT = Path(__file__).resolve().parents[1] / "data" / "short_survey.yaml"


def pymavlink_decode(frame: bytes) -> dialect.MAVLink_message:
    return dialect.MAVLink(None).decode(bytearray(frame))


def same_message(a: dialect.MAVLink_message, b: dialect.MAVLink_message) -> None:
    assert type(a) is type(b)
    assert vars(a._header) == vars(b._header)
    fields = {k: v for k, v in vars(a).items() if k != "_header"}
    other = {k: v for k, v in vars(b).items() if k != "_header"}
    assert repr(fields) == repr(other)       # repr: bit-exact floats, NaN equal to NaN


def frames_of_a_short_flight(flavor: str) -> list[bytes]:
    world = World.from_scenario(load_scenario(SHORT), flavor)
    world.add_endpoint("companion")
    world.add_endpoint("gcs", "normal")
    out: list[bytes] = []
    for _ in range(2500):                   # 10 s at 250 Hz: every stream, tracks, origin, home
        world.step()
        for data in world.drain().values():
            out += split_packets(data)
    return out


def odd_messages() -> list[dialect.MAVLink_message]:
    """Strings, arrays, NaN, all-zero and truncated payloads."""
    return [
        dialect.MAVLink_statustext_message(6, b"Companion: hello", 7, 0),
        dialect.MAVLink_param_value_message(b"COM_OF_LOSS_T", 1.0, 9, 500, 12),
        dialect.MAVLink_gps_status_message(3, bytes(range(20)), bytes(20), bytes(20), bytes(20), bytes(20)),
        dialect.MAVLink_hil_actuator_controls_message(1, [float(i) for i in range(16)], 2, 3),
        dialect.MAVLink_attitude_message(0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
        dialect.MAVLink_attitude_message(7, float("nan"), -0.0, 1e-40, 3.4e38, 1.0, 2.0),
        dialect.MAVLink_animal_track_message(1, 2, b"african_elephant", 1, 1.5, 2.5, 3.5, 0, 0, 0.0,
                                             0.1, 0.2, 0.0, 3.0, 0.3, 0.9, 0.0, 1),
    ]


@pytest.mark.parametrize("flavor", ["px4", "ardupilot"])
def test_every_frame_a_flight_sends_unpacks_to_what_pymavlink_decodes(flavor):
    # Given every frame the SITL sends a companion and a ground station in 10 s
    frames = frames_of_a_short_flight(flavor)
    assert len({f[7] | f[8] << 8 | f[9] << 16 for f in frames}) >= 5

    # Then each unpacks to pymavlink's own decode, field for field and header for header
    for frame in frames:
        same_message(message_from_frame(frame), pymavlink_decode(frame))


def test_strings_arrays_nan_and_truncated_payloads_unpack_as_pymavlink_decodes():
    codec = Codec(1, 1)
    for msg in odd_messages():
        frame = codec.encode(msg)
        same_message(message_from_frame(frame), pymavlink_decode(frame))


def test_a_bare_payload_gives_the_fields_and_sender_a_receiver_decodes():
    codec = Codec(7, 100)
    for msg in odd_messages():
        frame = codec.encode(msg)
        decoded = pymavlink_decode(frame)
        direct = message_from_payload(decoded.get_msgId(), frame[10:-2], 7, 100, frame[4])
        assert (direct.get_srcSystem(), direct.get_srcComponent()) == (7, 100)
        assert repr(direct.to_dict()) == repr(decoded.to_dict())


def test_the_codec_decodes_what_it_decoded_before():
    # Given a flight's frames, decoded by the codec (fast path) and by pymavlink
    frames = frames_of_a_short_flight("px4")
    packets = Codec(245, 191).decode_packets(b"".join(frames))

    # Then it finds every packet, and the same messages
    assert len(packets) == len(frames)
    for packet, frame in zip(packets, frames):
        assert packet.raw == frame
        same_message(packet.message, pymavlink_decode(frame))
