"""The mission-protocol client for FENCE and RALLY: upload, download, clear, with
timeouts and retries. Given a small working vehicle end of the protocol / When ... / Then ..."""

import pytest

from companion.core.mission_client import MissionClient
from companion.core.protocol import (
    MAV_CMD_NAV_FENCE_CIRCLE_EXCLUSION,
    MAV_CMD_NAV_RALLY_POINT,
    MISSION_ACCEPTED,
    MISSION_INVALID_PARAM1,
    MISSION_TYPE_FENCE,
    MISSION_TYPE_RALLY,
    MissionAckIn,
    MissionAckOut,
    MissionClearOut,
    MissionCountIn,
    MissionCountOut,
    MissionItem,
    MissionItemIn,
    MissionItemOut,
    MissionRequestIn,
    MissionRequestListOut,
    MissionRequestOut,
)

US = (1, 191)


def circle(radius, lat=-192850000, lon=234370000):
    return MissionItem(MAV_CMD_NAV_FENCE_CIRCLE_EXCLUSION, param1=radius, x=lat, y=lon)


class FakeVehicle:
    """Stores FENCE / RALLY items and answers the way the spec says; `drop(kind)`
    loses the next message of that class it receives, `refuse_radius_below`
    answers a small circle with MAV_MISSION_INVALID_PARAM1."""

    def __init__(self, stored=None, refuse_radius_below=0.0):
        self.stored = {MISSION_TYPE_FENCE: [], MISSION_TYPE_RALLY: [], **(stored or {})}
        self.refuse_radius_below = refuse_radius_below
        self.drops = []
        self.receiving = None           # (type, count, items so far)
        self.got_acks = []

    def drop(self, kind, times=1):
        self.drops += [kind] * times

    def answer(self, out):
        replies = []
        for msg in out:
            if type(msg) in self.drops:
                self.drops.remove(type(msg))
                continue
            replies += self._one(msg)
        return replies

    def _one(self, msg):
        kind = msg.mission_type
        if isinstance(msg, MissionClearOut):
            self.stored[kind] = []
            return [MissionAckIn(MISSION_ACCEPTED, kind, US)]
        if isinstance(msg, MissionCountOut):
            if msg.count == 0:
                self.stored[kind] = []
                return [MissionAckIn(MISSION_ACCEPTED, kind, US)]
            self.receiving = (kind, msg.count, [])
            return [MissionRequestIn(0, kind, US)]
        if isinstance(msg, MissionItemOut):
            if self.receiving is None:      # our ACK was lost and the last item came again (PX4: ACK again)
                return [MissionAckIn(MISSION_ACCEPTED, kind, US)]
            _, count, items = self.receiving
            if msg.seq != len(items):
                return [MissionRequestIn(len(items), kind, US)]
            if msg.item.param1 < self.refuse_radius_below:
                self.receiving = None
                return [MissionAckIn(MISSION_INVALID_PARAM1, kind, US)]
            items.append(msg.item)
            if len(items) == count:
                self.stored[kind] = list(items)
                self.receiving = None
                return [MissionAckIn(MISSION_ACCEPTED, kind, US)]
            return [MissionRequestIn(len(items), kind, US)]
        if isinstance(msg, MissionRequestListOut):
            return [MissionCountIn(len(self.stored[kind]), kind, US)]
        if isinstance(msg, MissionRequestOut):
            return [MissionItemIn(msg.seq, self.stored[kind][msg.seq], kind, US)]
        if isinstance(msg, MissionAckOut):
            self.got_acks.append(msg)
        return []


def run(client, vehicle, t0=0.0, t1=20.0, dt=0.05):
    t, sent = t0, []
    while t < t1:
        out = client.tick(t)
        sent += out
        for reply in vehicle.answer(out):
            client.handle(reply, t)
        t = round(t + dt, 6)
    return sent


def test_an_upload_sends_the_count_then_each_item_asked_for_and_ends_on_the_ack():
    vehicle = FakeVehicle()
    client = MissionClient(US)
    items = [circle(105.0), circle(60.0)]
    client.upload(MISSION_TYPE_FENCE, items)

    sent = run(client, vehicle)

    assert sent == [MissionCountOut(2, MISSION_TYPE_FENCE), MissionItemOut(0, items[0], MISSION_TYPE_FENCE),
                    MissionItemOut(1, items[1], MISSION_TYPE_FENCE)]
    assert vehicle.stored[MISSION_TYPE_FENCE] == items
    (result,) = client.results
    assert (result.op, result.ok, result.result) == ("upload", True, MISSION_ACCEPTED)
    assert not client.busy


@pytest.mark.parametrize("lost", [MissionCountOut, MissionItemOut, MissionRequestIn, MissionAckIn])
def test_one_lost_packet_either_way_is_recovered_by_a_resend_after_the_timeout(lost):
    # Given a link that loses one message of a kind (ours or theirs)
    vehicle = FakeVehicle()
    client = MissionClient(US, timeout_s=1.5)
    items = [circle(105.0), circle(60.0)]
    client.upload(MISSION_TYPE_FENCE, items)
    if lost in (MissionCountOut, MissionItemOut):
        vehicle.drop(lost)
        answer = vehicle.answer
    else:                                 # lose one of the vehicle's replies
        dropped = []

        def answer(out, inner=vehicle.answer):
            replies = inner(out)
            kept = [r for r in replies if not (isinstance(r, lost) and not dropped and not dropped.append(r))]
            return kept
    vehicle.answer = answer

    run(client, vehicle)

    # Then the fence is up all the same
    assert vehicle.stored[MISSION_TYPE_FENCE] == items
    assert [r.ok for r in client.results] == [True]


def test_a_refused_item_ends_the_upload_with_its_result_code_and_leaves_the_fence_as_it_was():
    old = [circle(200.0)]
    vehicle = FakeVehicle({MISSION_TYPE_FENCE: old}, refuse_radius_below=10.0)
    client = MissionClient(US)
    client.upload(MISSION_TYPE_FENCE, [circle(105.0), circle(1.0)])

    run(client, vehicle)

    (result,) = client.results
    assert (result.ok, result.result) == (False, MISSION_INVALID_PARAM1)
    assert "refused" in result.why
    assert vehicle.stored[MISSION_TYPE_FENCE] == old


def test_a_silent_vehicle_fails_the_transfer_after_five_retries():
    client = MissionClient(US, timeout_s=1.5, retries=5)
    client.upload(MISSION_TYPE_RALLY, [MissionItem(MAV_CMD_NAV_RALLY_POINT)])
    sent = []
    t = 0.0
    while t < 20.0:
        sent += client.tick(t)
        t += 0.05
    assert sent == [MissionCountOut(1, MISSION_TYPE_RALLY)] * 6
    (result,) = client.results
    assert (result.ok, result.result) == (False, None) and "no answer" in result.why


def test_a_download_asks_for_every_item_and_acknowledges_the_last():
    stored = [MissionItem(MAV_CMD_NAV_RALLY_POINT, x=1, y=2, z=50.0), MissionItem(MAV_CMD_NAV_RALLY_POINT, x=3)]
    vehicle = FakeVehicle({MISSION_TYPE_RALLY: stored})
    vehicle.drop(MissionRequestOut)                 # one lost request on the way
    client = MissionClient(US)
    client.download(MISSION_TYPE_RALLY)

    run(client, vehicle)

    (result,) = client.results
    assert result.ok and result.items == tuple(stored)
    assert vehicle.got_acks == [MissionAckOut(MISSION_ACCEPTED, MISSION_TYPE_RALLY)]


def test_an_empty_download_and_a_clear_finish_at_once():
    vehicle = FakeVehicle({MISSION_TYPE_FENCE: [circle(100.0)]})
    client = MissionClient(US)
    client.download(MISSION_TYPE_RALLY)
    client.clear(MISSION_TYPE_FENCE)
    run(client, vehicle)
    assert [(r.op, r.ok, r.items) for r in client.results] == [("download", True, ()), ("clear", True, ())]
    assert vehicle.stored[MISSION_TYPE_FENCE] == []


def test_transfers_run_one_at_a_time_and_a_newer_upload_replaces_a_queued_one():
    vehicle = FakeVehicle()
    client = MissionClient(US)
    client.upload(MISSION_TYPE_FENCE, [circle(100.0)])
    client.tick(0.0)                                        # the 100 m fence is on its way
    client.upload(MISSION_TYPE_RALLY, [MissionItem(MAV_CMD_NAV_RALLY_POINT)])
    client.upload(MISSION_TYPE_FENCE, [circle(101.0)])
    client.upload(MISSION_TYPE_FENCE, [circle(102.0)])     # replaces the queued 101 m one
    run(client, vehicle)
    assert [(r.type_name, r.items[0].param1) for r in client.results] == [
        ("fence", 100.0), ("rally", 0.0), ("fence", 102.0)]


def test_messages_for_another_component_or_type_are_ignored():
    client = MissionClient(US)
    client.upload(MISSION_TYPE_FENCE, [circle(100.0)])
    client.tick(0.0)
    client.handle(MissionAckIn(MISSION_ACCEPTED, MISSION_TYPE_FENCE, (255, 190)), 0.1)   # the GCS's transfer
    client.handle(MissionAckIn(MISSION_ACCEPTED, MISSION_TYPE_RALLY, US), 0.1)
    assert client.results == [] and client.busy
