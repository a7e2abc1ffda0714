"""The lockstep world: vehicle, controller, autopilot, animals, judge, detector,
wind and report, advanced together by `step(dt)`, speaking MAVLink bytes.

    world = World.from_scenario(load_scenario(path), flavor="px4")
    world.add_endpoint("companion")                  # PX4 'onboard' stream profile
    world.feed(bytes_from_companion, "companion")    # handled at world.now
    world.step()                                     # one physics step (1/physics_hz)
    out = world.drain()                              # {"companion": b"..."}

No sockets and no clock: sim.server puts UDP and a (scaled) wall clock around
it, lockstep tests pipe bytes straight into a companion node. Every timestamp
on the wire is sim time (time_boot_ms from sim boot).

Order of one step (physics at `physics_hz`, default 250 Hz, like PX4's
lockstep SITL): the autopilot's flight logic runs at `logic_hz` (50 Hz, the
rate PX4's position controller sees estimates at), the controller and the
dynamics every step; then animals, judge and report see the new true state;
the detector may release observations (ANIMAL_TRACK from its own component,
on every endpoint: `DetectorParams.component_id`, default 100 =
MAV_COMP_ID_CAMERA, since the detector sits behind the camera; the companion
must accept tracks from it, not from the autopilot's component 1); the
autopilot's due streams are encoded last (`Autopilot.tick_fields`: stream
messages with plain scalar fields come as their constructor arguments and are
packed straight to bytes, identical to pymavlink's `pack()`).

Bad input never stops it: undecodable bytes are counted by each endpoint's
codec (`counters()`), messages from the wrong system or with NaN fields by the
autopilot.
"""

from __future__ import annotations

import collections
import logging
import math
from dataclasses import dataclass, field

from companion.animals.field import AnimalField
from companion.configfiles.reader import load_species
from companion.mavlink.codec import Codec
from companion.mavlink.outbound import observation_to_animal_track
from sim.autopilot.autopilot import Autopilot
from sim.autopilot.modes import Mode
from sim.autopilot.params import params_for
from sim.autopilot.streams import Fields, Outgoing
from sim.detector import Detector
from sim.framer import Framer
from sim.judge import Judge
from sim.physics import dynamics
from sim.physics.control_target import ControlTarget
from sim.physics.controller import Controller
from sim.physics.dynamics import QuadState
from sim.physics.mixer import MOTORS_OFF
from sim.physics.vehicle import VehicleParams
from sim.physics.wind import Wind
from sim.report import ReportBuilder
from sim.vehicle_file import default_vehicle

log = logging.getLogger(__name__)

DEFAULT_PHYSICS_HZ = 250.0
DEFAULT_LOGIC_HZ = 50.0
SETPOINT_MESSAGES = frozenset({"SET_POSITION_TARGET_LOCAL_NED", "SET_POSITION_TARGET_GLOBAL_INT"})


@dataclass
class Endpoint:
    """One MAVLink peer of the world: its decoder, one framer per sending
    component (each has its own sequence numbers), and bytes waiting to go out."""
    name: str
    profile: str
    decoder: Codec
    encoders: dict[int, Framer]
    outbox: bytearray = field(default_factory=bytearray)
    # direct (no bytes): (component, msg id, payload) per message, or a framed
    # packet when the payload could not be packed; only the ids in `wanted`
    direct: list | None = None
    wanted: frozenset[int] = frozenset()


class World:
    def __init__(self, flavor: str, origin, *, vehicle: VehicleParams | None = None,
                 start: QuadState | None = None, wind: Wind | None = None,
                 animals: AnimalField | None = None, species_table=None,
                 detector: Detector | None = None, detector_component_id: int = 100,
                 param_overrides: dict[str, float] | None = None, system_id: int = 1,
                 physics_hz: float = DEFAULT_PHYSICS_HZ, logic_hz: float = DEFAULT_LOGIC_HZ,
                 scenario_name: str = "", seed: int | None = None, epoch_s: float = 0.0):
        if not (physics_hz > 0 and logic_hz > 0):
            raise ValueError("physics_hz and logic_hz must be > 0")
        self.flavor = flavor
        self.origin = origin
        self.vehicle = vehicle if vehicle is not None else default_vehicle()
        self.state = start if start is not None else QuadState.landed()
        self.wind = wind if wind is not None else Wind()
        self._calm = self.wind.is_calm
        self.animals = animals if animals is not None else AnimalField([])
        self.species_table = species_table if species_table is not None else load_species()
        self.judge = Judge.for_field(self.animals, self.species_table)
        self.report = ReportBuilder(self.judge, scenario=scenario_name, flavor=flavor, seed=seed)
        self.detector = detector
        self.detector_component_id = detector_component_id
        self.system_id = system_id
        self.params = params_for(flavor, param_overrides)
        self.autopilot = Autopilot(flavor, origin, self.params, system_id=system_id)
        self.autopilot.state = self.state
        self.controller = Controller(self.vehicle)
        self.dt = 1.0 / physics_hz
        self.logic_dt = 1.0 / logic_hz
        self.now = 0.0
        self.steps = 0
        self._t_base, self._n_since_base = 0.0, 0
        self._next_logic = 0.0
        self._target: ControlTarget | None = None
        self._was_armed = False
        self._failsafes_reported = 0
        self.endpoints: dict[str, Endpoint] = {}
        self._wanted: frozenset[int] | None = None
        # ANIMAL_TRACK.time_usec is UNIX time (wildlife.xml): the detector's
        # clock is `epoch_s` + sim time, synchronised with whoever shares it.
        self.epoch_s = float(epoch_s)
        self.last_setpoint_s: float | None = None    # sim time the last external setpoint came

    def companion_in_command(self) -> bool:
        """Armed in the mode an external setpoint stream flies (PX4 OFFBOARD,
        ArduPilot GUIDED): the SITL server's pacing waits only then."""
        logic = self.autopilot.logic
        return logic.armed and logic.mode in (Mode.OFFBOARD, Mode.GUIDED)

    @classmethod
    def from_scenario(cls, scenario, flavor: str | None = None, *, species_table=None,
                      vehicle: VehicleParams | None = None, **kwargs) -> World:
        """The world a sim.scenario.Scenario describes; `flavor` overrides the file's."""
        flavor = flavor or scenario.flavor
        table = species_table if species_table is not None else load_species()
        v = scenario.vehicle
        start = QuadState.landed(v.north_m, v.east_m, v.down_m, math.radians(v.yaw_deg))
        w = scenario.wind
        wind = Wind((w.north_m_s, w.east_m_s, w.down_m_s), w.gust_sigma_m_s, w.gust_time_constant_s,
                    seed=scenario.seed)
        animals = AnimalField(scenario.animals, seed=scenario.seed)
        detector = Detector(scenario.detector, seed=scenario.seed) if scenario.detector.enabled else None
        return cls(flavor, scenario.origin, vehicle=vehicle, start=start, wind=wind, animals=animals,
                   species_table=table, detector=detector,
                   detector_component_id=scenario.detector.component_id,
                   scenario_name=scenario.name, seed=scenario.seed, **kwargs)

    # ------------------------------------------------------------------ endpoints
    def add_endpoint(self, name: str, profile: str = "onboard", *, direct: frozenset[int] | None = None) -> None:
        """A MAVLink peer. PX4 profiles: 'onboard' (the offboard API link, 14540)
        or 'normal' (a ground station, 14550). `direct`: the message ids this
        peer wants, handed over unframed (`drain_direct`) instead of as bytes;
        what it sends the world is still bytes (`feed`)."""
        if name in self.endpoints:
            raise ValueError(f"endpoint {name!r} exists")
        encoders = {self.autopilot.component_id: Framer(self.system_id, self.autopilot.component_id),
                    self.detector_component_id: Framer(self.system_id, self.detector_component_id)}
        self.endpoints[name] = Endpoint(name, profile, Codec(self.system_id, self.autopilot.component_id),
                                        encoders, direct=None if direct is None else [],
                                        wanted=frozenset(direct or ()))
        self.autopilot.add_link(name, profile)
        eps = self.endpoints.values()
        self._wanted = (None if any(ep.direct is None for ep in eps)
                        else frozenset().union(*(ep.wanted for ep in eps)))

    def feed(self, data: bytes, from_endpoint: str) -> int:
        """Bytes received from an endpoint, handled now. Returns messages decoded."""
        ep = self.endpoints[from_endpoint]
        messages = ep.decoder.decode(data)
        for msg in messages:
            if msg.get_srcSystem() == self.system_id and msg.get_srcComponent() in ep.encoders:
                continue   # our own echo (a broadcast link can loop back)
            if msg.get_type() in SETPOINT_MESSAGES:
                self.last_setpoint_s = self.now
            self._send(self.autopilot.handle(msg, self.now, from_endpoint))
        return len(messages)

    def drain(self, endpoint: str | None = None):
        """Bytes waiting for one endpoint (bytes), or for all ({name: bytes})."""
        if endpoint is not None:
            ep = self.endpoints[endpoint]
            if not ep.outbox:
                return b""
            data = bytes(ep.outbox)
            ep.outbox.clear()
            return data
        out = {}
        for name, ep in self.endpoints.items():
            if ep.direct is not None:
                continue
            if ep.outbox:
                out[name] = bytes(ep.outbox)
                ep.outbox.clear()
            else:
                out[name] = b""
        return out

    def drain_direct(self, endpoint: str) -> list:
        """What waits for a direct endpoint: (component, msg id, payload) or a
        framed packet per message, in the order the world sent them."""
        ep = self.endpoints[endpoint]
        out, ep.direct = ep.direct, []
        return out

    def _send(self, outgoing, component: int | None = None) -> None:
        comp = self.autopilot.component_id if component is None else component
        endpoints = self.endpoints
        packed: dict[int, tuple] = {}     # one payload per message object
        payload, payload_of_fields = Framer.payload, Framer.payload_of_fields
        wanted = self._wanted           # None: a byte endpoint takes every message
        for link, msg in outgoing:
            if wanted is not None and (msg.cls.id if type(msg) is Fields else msg.get_msgId()) not in wanted:
                continue                # only direct endpoints, and none wants it: not even packed
            key = id(msg)
            done = packed.get(key)
            if done is None:
                if type(msg) is Fields:
                    pk = payload_of_fields(msg)
                    if pk is None:
                        msg = msg.build()
                        pk = payload(msg)
                else:
                    pk = payload(msg)
                packed[key] = done = (msg, pk)
            msg, pk = done
            if link is None:
                for ep in endpoints.values():
                    if ep.direct is None:
                        ep.outbox += ep.encoders[comp].frame(msg, pk)
                    else:
                        _hand_direct(ep, comp, msg, pk)
            else:
                ep = endpoints.get(link)
                if ep is None:
                    pass
                elif ep.direct is None:
                    ep.outbox += ep.encoders[comp].frame(msg, pk)
                else:
                    _hand_direct(ep, comp, msg, pk)

    # ------------------------------------------------------------------ time
    def step(self, dt: float | None = None) -> None:
        """Advance the world by one physics step (`dt`, default 1/physics_hz)."""
        if dt is None or dt == self.dt:
            # count steps instead of summing dt, so t = k * dt exactly (no drift)
            dt = self.dt
            self._n_since_base += 1
            now = self._t_base + self._n_since_base * dt
        else:
            now = self.now + dt
            self._t_base, self._n_since_base = now, 0
        ap = self.autopilot
        state = self.state
        if now >= self._next_logic - 1e-9:
            self._target = ap.update(now, state, max(self.logic_dt, dt))
            self._next_logic += self.logic_dt
            if self._next_logic <= now:
                self._next_logic = now + self.logic_dt
            self._report_failsafes()
        armed = ap.logic.armed
        if armed and not self._was_armed:
            self.controller.reset()
        self._was_armed = armed
        target = self._target
        if not armed:
            commands = MOTORS_OFF
        elif target is None:
            commands = self.controller.idle()
        else:
            commands = self.controller.update(state, target, dt)
        wind = (0.0, 0.0, 0.0) if self._calm else self.wind.sample(now)
        state = dynamics.step(state, commands, self.vehicle, dt, wind)
        self.state = state
        ap.state = state
        self.now = now
        self.steps += 1
        drone = state[:3]                  # (north_m, east_m, down_m): QuadState's field order
        animals = self.animals
        has_animals = len(animals)
        if has_animals:
            animals.advance(now, drone)
            # positions only if the judge looks (it skips most steps far from every animal)
            self.judge.step(now, drone, state[3:6], animals.positions)
        self.report.sample(now, drone, not state.on_ground, armed)
        if self.detector is not None and has_animals:
            observations = self.detector.update(now, drone, animals)
            if observations:
                epoch = self.epoch_s
                self._send([Outgoing(None, observation_to_animal_track(
                    o.at_time(o.time_s + epoch) if epoch else o)) for o in observations],
                           component=self.detector_component_id)
        if self.endpoints:
            outgoing = ap.tick_fields(now)
            if outgoing:
                self._send(outgoing)

    def run(self, duration_s: float, until=None) -> bool:
        """Step for `duration_s` of sim time, or until `until(world)` is true (checked
        every step). Returns True if `until` became true."""
        end = self.now + duration_s - 1e-9
        while self.now < end:
            self.step()
            if until is not None and until(self):
                return True
        return False

    def _report_failsafes(self) -> None:
        logic = self.autopilot.logic
        while self._failsafes_reported < len(logic.failsafes):
            t, what, text = logic.failsafes[self._failsafes_reported]
            self._failsafes_reported += 1
            kind, _, action = what.partition(": ")
            self.report.failsafe(t, kind, mode=action, statustext=text, drone_ned=self.state[:3])

    # ------------------------------------------------------------------ results
    def counters(self) -> dict[str, int]:
        """Everything ignored or rejected: the autopilot's counters plus each
        endpoint's decoder stats (prefixed with the endpoint name)."""
        out = collections.Counter(self.autopilot.counters)
        for name, ep in self.endpoints.items():
            for key, value in ep.decoder.stats.items():
                out[f"{name}.{key}"] += value
        return dict(out)

    def report_dict(self) -> dict:
        data = self.report.to_dict()
        data["autopilot"] = {"flavor": self.flavor, "mode": self.autopilot.logic.mode.value,
                             "armed": self.autopilot.logic.armed, "counters": self.counters()}
        return data

    def write_report(self, path, extra: dict | None = None) -> None:
        """The JSON report, with `extra` keys (the server's pace) added."""
        import json
        from pathlib import Path
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        data = {**self.report_dict(), **(extra or {})}
        path.write_text(json.dumps(data, indent=2, allow_nan=False, default=str) + "\n")


def _hand_direct(ep: Endpoint, comp: int, msg, pk) -> None:
    """One message for a direct endpoint: its payload as packed for the wire,
    or (a message the framer cannot pack) the framed packet."""
    direct = ep.direct
    if direct is None:
        return
    if pk is None:
        if msg.get_msgId() in ep.wanted:
            direct.append(ep.encoders[comp].frame(msg, None))
    elif pk[2] in ep.wanted:
        direct.append((comp, pk[2], pk[0]))
