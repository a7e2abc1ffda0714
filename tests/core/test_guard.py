"""The autopilot guard as a pure state machine (companion.core.guard): what it asks for first,
that arming waits for it only so long, and that it never holds anything up when it is off.
(Against the SITL, in lockstep: tests/app/test_autopilot_guard.py.)"""

import dataclasses
from dataclasses import dataclass, field

from companion.configfiles.reader import load_species
from companion.core.config import CompanionConfig
from companion.core.flavor import ArduCopter, Px4
from companion.core.frames import GeoOrigin
from companion.core.guard import AutopilotGuard
from companion.core.guard_config import AutopilotGuardConfig
from companion.core.protocol import MISSION_TYPE_FENCE, MISSION_TYPE_RALLY, MissionRequestListOut, ParamRead
from companion.core.state import NedState
from companion.core.tracks import TrackTable

SPECIES = load_species()


@dataclass
class Host:
    flavor: object = field(default_factory=Px4)
    position: NedState | None = NedState(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    origin: GeoOrigin | None = GeoOrigin(-19.2850, 23.4370, 945.0)
    home_ned: tuple | None = (0.0, 0.0, 0.0)
    tracks: TrackTable = field(default_factory=lambda: TrackTable(CompanionConfig().tracks))


def guard(**settings):
    config = dataclasses.replace(CompanionConfig(), autopilot_guard=AutopilotGuardConfig(**settings))
    return AutopilotGuard(config, SPECIES)


def run(g, host, t0, t1, dt=0.05):
    out, texts, t = [], [], t0
    while t < t1:
        out += g.tick(t, host, lambda now, severity, text: texts.append(text))
        t = round(t + dt, 6)
    return out, texts


def test_off_it_sends_nothing_and_never_holds_arming():
    g = guard(enabled=False)
    out, texts = run(g, Host(), 0.0, 5.0)
    assert out == [] and texts == [] and g.settled(0.0) and not g.busy


def test_it_starts_by_reading_the_originals_and_downloading_what_the_vehicle_has():
    g = guard(enabled=True)
    out, texts = run(g, Host(flavor=ArduCopter()), 0.0, 0.05)
    reads = {o.name for o in out if isinstance(o, ParamRead)}
    assert reads == {"FENCE_TYPE", "FENCE_ENABLE", "FENCE_ACTION", "OA_TYPE", "RALLY_LIMIT_KM", "RALLY_INCL_HOME",
                     "RTL_ALT"}
    assert [o for o in out if isinstance(o, MissionRequestListOut)] == [MissionRequestListOut(MISSION_TYPE_FENCE)]
    assert texts == ["Guard: setting the autopilot's failsafes"]
    assert not g.settled(0.05)                             # arming waits ...
    run(g, Host(flavor=ArduCopter()), 0.05, 1.0)
    assert MissionRequestListOut(MISSION_TYPE_RALLY) not in out   # ... one transfer at a time


def test_a_silent_autopilot_holds_arming_only_until_the_setup_timeout_and_it_is_said():
    g = guard(enabled=True, setup_timeout_s=15.0)
    _, early = run(g, Host(), 0.0, 14.9)
    assert not g.settled(14.9)
    assert g.settled(15.0)
    _, late = run(g, Host(), 15.0, 20.0)
    assert "Guard: no COM_OBL_RC_ACT on the autopilot" in early        # each unanswered read is told (3 s)
    assert late[0] == "Guard: setup incomplete after 15 s"


def test_nothing_starts_before_the_autopilot_is_bound_and_the_position_known():
    g = guard(enabled=True)
    out, _ = run(g, Host(flavor=None), 0.0, 1.0)
    out2, _ = run(g, Host(position=None), 1.0, 2.0)
    assert out == out2 == [] and not g.settled(2.0)
