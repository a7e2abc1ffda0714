"""The stand-in's FENCE and RALLY mission protocol (sim.autopilot.mission_server), message by
message: upload, download, clear, partial and failed transfers, and the MISSION_ACK result codes
each flavor answers with. Given an autopilot / When a client sends ... / Then it answers ..."""

import pytest

from companion.core.frames import GeoOrigin
from companion.mavlink import dialect as d
from companion.mavlink.codec import Codec
from sim.autopilot.autopilot import Autopilot
from sim.autopilot.params import params_for

ORIGIN = GeoOrigin(-19.2850, 23.4370, 945.0)
CLIENT = (1, 191)
FENCE, RALLY = d.MAV_MISSION_TYPE_FENCE, d.MAV_MISSION_TYPE_RALLY
CIRCLE_X = d.MAV_CMD_NAV_FENCE_CIRCLE_EXCLUSION
VERTEX_X = d.MAV_CMD_NAV_FENCE_POLYGON_VERTEX_EXCLUSION


def autopilot(flavor):
    ap = Autopilot(flavor, ORIGIN, params_for(flavor, {"SIM_EKF_READY_T": 1.0}))
    ap.add_link("api", "onboard")
    return ap


def send(ap, msg, now=2.0):
    tx, rx = Codec(*CLIENT), Codec(1, 1)
    (decoded,) = rx.decode(tx.encode(msg))
    return [o.message for o in ap.handle(decoded, now, "api")]


def latlon(north, east):
    lat, lon, _ = ORIGIN.to_geodetic(north, east, 0.0)
    return round(float(lat) * 1e7), round(float(lon) * 1e7)


def item(seq, command=CIRCLE_X, param1=100.0, north=150.0, east=0.0, kind=FENCE,
         frame=d.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT):
    x, y = latlon(north, east)
    return d.MAVLink_mission_item_int_message(1, 1, seq, frame, command, 0, 1, param1, 0, 0, 0, x, y, 0.0, kind)


def upload(ap, items, kind=FENCE, now=2.0):
    """The whole client side of an upload; returns every answer."""
    answers = send(ap, d.MAVLink_mission_count_message(1, 1, len(items), kind), now)
    for msg in items:
        answers += send(ap, msg, now)
    return answers


def names(messages):
    return [(m.get_type(), getattr(m, "seq", getattr(m, "type", None))) for m in messages]


@pytest.mark.parametrize("flavor", ["px4", "ardupilot"])
def test_an_upload_asks_for_each_item_then_acks_and_the_fence_takes_effect(flavor):
    ap = autopilot(flavor)
    answers = upload(ap, [item(0), item(1, param1=60.0, north=-200.0)])
    assert names(answers) == [("MISSION_REQUEST_INT", 0), ("MISSION_REQUEST_INT", 1),
                              ("MISSION_ACK", d.MAV_MISSION_ACCEPTED)]
    assert all(m.target_system == 1 and m.target_component == 191 for m in answers)
    fence = ap.logic.fence
    assert [round(c.radius_m) for c in fence.circles] == [100, 60]
    assert fence.breach_m(150.0, 0.0) == pytest.approx(100.0, abs=0.01) and fence.breach_m(0.0, 0.0) == 0.0


@pytest.mark.parametrize("flavor", ["px4", "ardupilot"])
def test_a_download_gives_back_what_was_uploaded(flavor):
    ap = autopilot(flavor)
    upload(ap, [item(0, d.MAV_CMD_NAV_RALLY_POINT, 0.0, 400.0, 300.0, RALLY)], RALLY)
    (count,) = send(ap, d.MAVLink_mission_request_list_message(1, 1, RALLY))
    (got,) = send(ap, d.MAVLink_mission_request_int_message(1, 1, 0, RALLY))
    assert send(ap, d.MAVLink_mission_ack_message(1, 1, d.MAV_MISSION_ACCEPTED, RALLY)) == []
    assert count.count == 1 and got.command == d.MAV_CMD_NAV_RALLY_POINT and (got.x, got.y) == latlon(400, 300)
    assert [tuple(round(v) for v in p) for p in ap.logic.rally_ned] == [(400, 300)]


def test_clear_all_and_a_count_of_zero_both_empty_a_type():
    ap = autopilot("px4")
    upload(ap, [item(0)])
    (ack,) = send(ap, d.MAVLink_mission_clear_all_message(1, 1, FENCE))
    assert ack.type == d.MAV_MISSION_ACCEPTED and ap.logic.fence.empty
    upload(ap, [item(0)])
    (ack,) = send(ap, d.MAVLink_mission_count_message(1, 1, 0, FENCE))
    assert ack.type == d.MAV_MISSION_ACCEPTED and ap.logic.fence.empty


@pytest.mark.parametrize("flavor, bad, result", [
    ("px4", item(0, command=d.MAV_CMD_NAV_WAYPOINT), d.MAV_MISSION_UNSUPPORTED),
    ("ardupilot", item(0, command=d.MAV_CMD_NAV_WAYPOINT), d.MAV_MISSION_UNSUPPORTED),
    ("px4", item(0, frame=d.MAV_FRAME_LOCAL_NED), d.MAV_MISSION_UNSUPPORTED_FRAME),
    ("ardupilot", item(0, frame=d.MAV_FRAME_MISSION), d.MAV_MISSION_UNSUPPORTED_FRAME),
    ("px4", item(0, command=VERTEX_X, param1=2.0), d.MAV_MISSION_ERROR),          # "too few vertices"
    ("ardupilot", item(0, param1=float("nan")), d.MAV_MISSION_INVALID_PARAM1),
])
def test_a_refused_item_is_answered_with_its_result_code_and_the_old_fence_stays(flavor, bad, result):
    ap = autopilot(flavor)
    upload(ap, [item(0, param1=80.0)])
    send(ap, d.MAVLink_mission_count_message(1, 1, 1, FENCE))
    (ack,) = send(ap, bad)
    assert ack.get_type() == "MISSION_ACK" and ack.type == result
    assert [round(c.radius_m) for c in ap.logic.fence.circles] == [80]


def test_ardupilot_checks_the_whole_fence_at_the_end_and_says_why():
    ap = autopilot("ardupilot")
    answers = upload(ap, [item(0), item(1, param1=0.0)])
    assert names(answers)[-2] == ("MISSION_ACK", d.MAV_MISSION_ERROR)
    assert answers[-1].get_type() == "STATUSTEXT" and answers[-1].text == "Non-positive circle radius"
    assert ap.logic.fence.empty


def test_too_many_items_is_no_space_and_a_second_transfer_is_busy():
    ap = autopilot("px4")
    (ack,) = send(ap, d.MAVLink_mission_count_message(1, 1, 9, RALLY))
    assert ack.type == d.MAV_MISSION_NO_SPACE
    send(ap, d.MAVLink_mission_count_message(1, 1, 2, FENCE))
    (ack,) = send(ap, d.MAVLink_mission_count_message(1, 1, 1, RALLY))
    assert ack.type == d.MAV_MISSION_ERROR


def test_a_lost_item_is_asked_for_again_and_a_silent_client_is_dropped_keeping_the_old_fence():
    # Given a fence, and a new upload whose client goes silent after the count
    ap = autopilot("px4")
    upload(ap, [item(0, param1=80.0)])
    send(ap, d.MAVLink_mission_count_message(1, 1, 2, FENCE), now=10.0)

    # When time passes
    asked, said = [], []
    t = 10.0
    while t < 16.0:
        t += 0.02
        ap.update(t, ap.state, 0.02)
        out = [o.message for o in ap.tick(t)]
        asked += [m.seq for m in out if m.get_type() == "MISSION_REQUEST_INT"]
        said += [m.text for m in out if m.get_type() == "STATUSTEXT"]

    # Then item 0 was asked for every 0.25 s, the transfer dropped after 5 s, the old fence kept
    assert 15 <= len(asked) <= 21 and set(asked) == {0}
    assert "Operation timeout" in said
    assert [round(c.radius_m) for c in ap.logic.fence.circles] == [80]


def test_a_repeated_last_item_after_a_lost_ack_is_acknowledged_again():
    ap = autopilot("px4")
    upload(ap, [item(0)])
    (ack,) = send(ap, item(0))
    assert ack.type == d.MAV_MISSION_ACCEPTED


def test_the_flight_mission_is_still_refused_and_downloads_empty():
    ap = autopilot("ardupilot")
    (ack,) = send(ap, d.MAVLink_mission_count_message(1, 1, 3, d.MAV_MISSION_TYPE_MISSION))
    (count,) = send(ap, d.MAVLink_mission_request_list_message(1, 1, d.MAV_MISSION_TYPE_MISSION))
    assert ack.type == d.MAV_MISSION_UNSUPPORTED and count.count == 0
