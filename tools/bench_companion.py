"""Benchmark the companion: latency, replan time and daemon memory.

    .venv/bin/python tools/bench_companion.py                # all three parts, ~1.5 min
    .venv/bin/python tools/bench_companion.py --skip-rss --seconds 60

1. Telemetry-in -> setpoint-out latency. A CompanionBridge + Node in the
   MISSION phase is fed real MAVLink bytes on a simulated clock, as the
   daemon's loop would receive them: LOCAL_POSITION_NED at 30 Hz (PX4's
   default on the API link), ANIMAL_TRACK for 50 tracks (one datagram of 50
   tracks per detector scan at 5 Hz: an elephant herd crossing the survey
   line, giraffes, impala, geese, low-confidence unknowns), an autopilot
   HEARTBEAT at 1 Hz, and idle loop passes every 5 ms. The planner's window is
   1000 x 1000 cells of 1 m (window_margin_m 500, max_window_cells 1000).
   Each loop pass is the daemon's (companion.mavlink.driver over an in-memory
   pipe): receive and decode what arrived, then tick, timed with perf_counter
   from the start of the pass to the last packet sent (the replan runs after
   that); the figure is that time for every pass that
   sent a SET_POSITION_TARGET_LOCAL_NED (20 Hz). Target p99 <= 10 ms.
2. Full replan (predict + inflate + search + smooth): the planner's own
   timings (Plan.timings_ms, a perf_counter clock given to the planner) of
   every replan made during part 1. Target p99 <= 20 ms.
3. Daemon RSS: `companion run` against `python -m sim` (default scenario,
   real time) over UDP loopback for --rss-seconds; VmRSS and VmHWM from
   /proc/PID/status. Target <= 150 MB.

The vehicle moves toward the companion's last setpoint at up to cruise speed
(a kinematic stand-in for the autopilot), so the plans are the ones a real
flight along the line would need.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import signal
import socket
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from companion.configfiles.reader import load_species
from companion.core.config import CompanionConfig, MissionConfig, Waypoint
from companion.core.messages import AnimalObservation
from companion.core.node import Node, Phase
from companion.mavlink import dialect
from companion.mavlink.bridge import CompanionBridge
from companion.mavlink.codec import Codec
from companion.mavlink.driver import Driver, Port
from companion.mavlink.outbound import observation_to_animal_track
from companion.mavlink.transport import MemoryPipe

ROOT = Path(__file__).resolve().parents[1]
T0 = 1_800_000_000.0           # the node's clock: UNIX-like seconds
POSITION_HZ = 30.0
SCAN_HZ = 5.0
IDLE_PASS_S = 0.005
PX4_OFFBOARD = 6 << 16        # PX4 custom_mode: main mode 6 (OFFBOARD) in bits 16-23
BASE_ARMED = dialect.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED | dialect.MAV_MODE_FLAG_SAFETY_ARMED
ALTITUDE_M = 40.0


def config_1000() -> CompanionConfig:
    base = CompanionConfig()
    mission = MissionConfig(takeoff_alt_m=ALTITUDE_M, waypoints=(Waypoint(north_m=0.0, east_m=900.0),),
                            cruise_speed_m_s=5.0, final_action="hold", arm_and_takeoff=False)
    planner = dataclasses.replace(base.planner, cell_m=1.0, window_margin_m=500.0, max_window_cells=1000)
    return dataclasses.replace(base, mission=mission, planner=planner,
                               recording=dataclasses.replace(base.recording, enabled=False))


@dataclasses.dataclass
class Animal:
    species: str
    north_m: float
    east_m: float
    v_north_m_s: float
    v_east_m_s: float
    confidence: float


def scene(count: int, seed: int) -> list[Animal]:
    """50 animals around a 900 m east-west line at north 0."""
    rng = np.random.default_rng(seed)
    groups = [  # share, species, centre (n, e), spread m, velocity (n, e), confidence
        (0.30, "african_elephant", (330.0, 450.0), 15.0, (-1.2, 0.0), 0.9),
        (0.15, "giraffe", (-280.0, 700.0), 25.0, (0.0, 0.3), 0.9),
        (0.20, "impala", (-380.0, 170.0), 20.0, (0.4, 0.2), 0.9),
        (0.15, "geese", (430.0, 300.0), 10.0, (0.0, 0.0), 0.9),
        (0.20, "unknown", None, 0.0, (0.0, 0.0), 0.3),
    ]
    out: list[Animal] = []
    for share, species, centre, spread, (vn, ve), conf in groups:
        for _ in range(max(1, round(share * count))):
            if len(out) >= count:
                break
            if centre is None:      # scattered low-confidence detections away from the line
                n = float(rng.choice([-1, 1]) * rng.uniform(420, 490))
                e = float(rng.uniform(-400, 1300))
            else:
                n = centre[0] + float(rng.normal(0, spread))
                e = centre[1] + float(rng.normal(0, spread))
            out.append(Animal(species, n, e, vn, ve, conf))
    while len(out) < count:
        out.append(Animal("impala", -380.0 + float(rng.normal(0, 20)), 170.0, 0.4, 0.2, 0.9))
    return out


class Traffic:
    """Encodes what the autopilot (sys 1 comp 1) and detector (comp 100) send."""

    def __init__(self) -> None:
        self.autopilot = Codec(1, 1)
        self.detector = Codec(1, 100)

    def heartbeat(self, offboard: bool) -> bytes:
        msg = dialect.MAVLink_heartbeat_message(
            dialect.MAV_TYPE_QUADROTOR, dialect.MAV_AUTOPILOT_PX4,
            BASE_ARMED if offboard else dialect.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED,
            PX4_OFFBOARD if offboard else (4 << 16 | 3 << 24), dialect.MAV_STATE_ACTIVE, 3)
        return self.autopilot.encode(msg)

    def position(self, t: float, n: float, e: float, d: float, vn: float, ve: float) -> bytes:
        msg = dialect.MAVLink_local_position_ned_message(int(t * 1000), n, e, d, vn, ve, 0.0)
        return self.autopilot.encode(msg)

    def scan(self, t: float, animals: list[Animal], rng: np.random.Generator) -> bytes:
        out = bytearray()
        for i, a in enumerate(animals):
            obs = AnimalObservation(t, i, a.species, a.north_m + float(rng.normal(0, 2.0)),
                                    a.east_m + float(rng.normal(0, 2.0)), 0.0, a.v_north_m_s, a.v_east_m_s,
                                    position_sigma_m=3.0, velocity_sigma_m_s=0.3, confidence=a.confidence,
                                    source_component=100)
            out += self.detector.encode(observation_to_animal_track(obs))
        return bytes(out)


def percent(values: list[float], q: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, max(0, math.ceil(q * len(ordered)) - 1))]


def describe(name: str, values_ms: list[float], target_ms: float | None = None) -> str:
    if not values_ms:
        return f"{name}: no samples"
    p50, p99 = percent(values_ms, 0.50), percent(values_ms, 0.99)
    verdict = "" if target_ms is None else ("  PASS" if p99 <= target_ms else "  MISS") + f" (p99 <= {target_ms:g} ms)"
    return (f"{name}: n={len(values_ms)} p50 {p50:.2f} ms  p99 {p99:.2f} ms  max {max(values_ms):.2f} ms  "
            f"mean {statistics.fmean(values_ms):.2f} ms{verdict}")


def latency_bench(seconds: float, tracks: int, seed: int, clock=time.perf_counter) -> dict:
    species = load_species()
    config = config_1000()
    node = Node(config, species, timing_clock=clock)
    loop = _PipeLoop(node, clock)
    traffic = Traffic()
    rng = np.random.default_rng(seed)
    animals = scene(tracks, seed)
    n, e, d = 0.0, 0.0, -ALTITUDE_M
    vn = ve = 0.0
    t = _reach_mission(loop, node, traffic, n, e, d)

    start = t
    next_pos = next_scan = next_hb = t
    samples = _Samples()
    seen_plan = node.navigator.plan
    last_sp = node.last_setpoint
    while t - start < seconds:
        due = min(next_pos, next_scan, next_hb, t + IDLE_PASS_S)
        dt = due - t
        t = due
        n, e, vn, ve = _fly_toward(node.last_setpoint, n, e, vn, ve, dt)
        for a in animals:
            a.north_m += a.v_north_m_s * dt
            a.east_m += a.v_east_m_s * dt
        inbound = b""
        if t >= next_pos - 1e-12:
            inbound += traffic.position(t, n, e, d, vn, ve)
            next_pos += 1.0 / POSITION_HZ
        if t >= next_scan - 1e-12:
            inbound += traffic.scan(t, animals, rng)
            next_scan += 1.0 / SCAN_HZ
        if t >= next_hb - 1e-12:
            inbound += traffic.heartbeat(True)
            next_hb += 1.0
        plans_before = node.navigator.plans_made
        elapsed_ms, receive_ms = loop.timed_pass(inbound, T0 + t)
        samples.pass_ms.append(elapsed_ms)
        if len(inbound) > 1000:
            samples.scan_receive_ms.append(receive_ms)
        if node.last_setpoint is not last_sp:
            samples.setpoint_ms.append(elapsed_ms)
            last_sp = node.last_setpoint
            if node.navigator.plans_made == plans_before:
                samples.plain_setpoint_ms.append(elapsed_ms)
        if node.navigator.plans_made != plans_before:
            samples.replan_pass_ms.append(elapsed_ms)
        plan = node.navigator.plan
        if plan is not seen_plan and plan is not None:
            seen_plan = plan
            if plan.timings_ms:
                samples.plan_ms.append(plan.timings_ms["total"])
    grid = seen_plan.grid if seen_plan is not None else None
    return {"setpoint_ms": samples.setpoint_ms, "pass_ms": samples.pass_ms,
            "replan_pass_ms": samples.replan_pass_ms, "plain_setpoint_ms": samples.plain_setpoint_ms,
            "scan_receive_ms": samples.scan_receive_ms, "plan_ms": samples.plan_ms,
            "grid": None if grid is None else (grid.rows, grid.cols),
            "tracks": len(node.tracks), "phase": node.phase.value, "sim_s": t - start,
            "east_m": e, "plans": node.navigator.plans_made,
            "stages": _stage_stats(node)}


@dataclasses.dataclass
class _Samples:
    """Latency samples (ms) of the loop passes, by kind."""
    setpoint_ms: list[float] = dataclasses.field(default_factory=list)
    pass_ms: list[float] = dataclasses.field(default_factory=list)
    replan_pass_ms: list[float] = dataclasses.field(default_factory=list)
    plain_setpoint_ms: list[float] = dataclasses.field(default_factory=list)
    scan_receive_ms: list[float] = dataclasses.field(default_factory=list)
    plan_ms: list[float] = dataclasses.field(default_factory=list)


def _reach_mission(loop: _PipeLoop, node: Node, traffic: Traffic, n: float, e: float,
                   d: float) -> float:
    """Bind and reach MISSION: the pilot has engaged OFFBOARD (arm_and_takeoff
    off). Returns the time reached."""
    t = 0.0
    loop.pass_(traffic.heartbeat(False), T0 + t)
    for k in range(40):
        t = k / POSITION_HZ
        loop.pass_(traffic.position(t, n, e, d, 0, 0), T0 + t)
    loop.pass_(traffic.heartbeat(True), T0 + t)
    assert node.phase is Phase.MISSION, node.phase
    return t


def _fly_toward(target, n: float, e: float, vn: float, ve: float,
                dt: float) -> tuple[float, float, float, float]:
    """(n, e, vn, ve) after `dt`: the autopilot flies toward the setpoint at <= 5 m/s."""
    if target is None:
        return n, e, vn, ve
    dn, de = target.north_m - n, target.east_m - e
    dist = math.hypot(dn, de)
    step = min(dist, 5.0 * dt)
    vn, ve = ((dn / dist * step / dt, de / dist * step / dt) if dist > 1e-9 and dt > 0 else (0.0, 0.0))
    return n + vn * dt, e + ve * dt, vn, ve


class _PipeLoop:
    """The daemon's driver loop over an in-memory pipe, timed by `clock`."""

    def __init__(self, node: Node, clock) -> None:
        bridge = CompanionBridge(node)
        self.clock = clock
        self.sent_s = 0.0          # when the last packet was handed to the link
        self.pipe = MemoryPipe("bench", on_send=self._sent)
        self.driver = Driver(bridge, [Port("autopilot", self.pipe, bridge.codec.decode_packets)])

    def _sent(self, _raw: bytes) -> None:
        self.sent_s = self.clock()

    def pass_(self, inbound: bytes, now: float) -> None:
        self.pipe.put(inbound)
        self.driver.step(now)

    def timed_pass(self, inbound: bytes, now: float) -> tuple[float, float]:
        """One loop pass: (ms from its start to the last packet sent, ms receiving)."""
        c0 = self.clock()
        if inbound:
            self.pipe.put(inbound)
            self.driver.receive(now)
        c1 = self.clock()
        self.sent_s = c0
        # Telemetry in -> setpoint out: up to the last packet handed to the
        # link; the replan after it (Node.replan_if_due) delays no setpoint.
        self.driver.tick(now)
        return 1e3 * (self.sent_s - c0), 1e3 * (c1 - c0)


def _stage_stats(node: Node) -> str:
    plan = node.navigator.plan
    if plan is None or not plan.timings_ms:
        return ""
    return ", ".join(f"{k} {v:.2f}" for k, v in plan.timings_ms.items())


def free_udp_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def rss_bench(seconds: float, speed: float = 5.0) -> dict:
    """`companion run` against `python -m sim` for `seconds` of wall time,
    both at `speed` x so the mission (and its replanning) is under way, not
    just the take-off."""
    port = free_udp_port()
    with tempfile.TemporaryDirectory() as tmp:
        companion = subprocess.Popen(
            [sys.executable, "-m", "companion", "run", "--config", str(ROOT / "configs" / "default.yaml"),
             "--mavlink", f"udpin:127.0.0.1:{port}", "--log-dir", tmp, "--log-level", "WARNING",
             "--speed", f"{speed:g}"],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        time.sleep(1.5)
        sim = subprocess.Popen([sys.executable, "-m", "sim", "--endpoint", f"udpout:127.0.0.1:{port}",
                                "--speed", f"{speed:g}", "--log-level", "WARNING"],
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        samples = []
        try:
            deadline = time.monotonic() + seconds
            while time.monotonic() < deadline:
                time.sleep(1.0)
                samples.append(_proc_status(companion.pid))
        finally:
            for proc in (companion, sim):
                proc.send_signal(signal.SIGTERM)
                proc.wait(15)
        tlogs = list(Path(tmp).glob("*.tlog"))
        size = tlogs[0].stat().st_size if tlogs else 0
        plans = _count_setpoints(tlogs[0]) if tlogs else 0
    rss = [s.get("VmRSS", 0) for s in samples]
    hwm = max((s.get("VmHWM", 0) for s in samples), default=0)
    return {"rss_mb": max(rss) / 1024 if rss else None, "hwm_mb": hwm / 1024, "samples": len(samples),
            "tlog_bytes": size, "setpoints": plans, "speed": speed}


def _count_setpoints(path: Path) -> int:
    from companion.mavlink.tlog import read_tlog
    count = 0
    for record in read_tlog(path).records():
        if record.message is not None and record.message.get_type() == "SET_POSITION_TARGET_LOCAL_NED":
            count += 1
    return count


def _proc_status(pid: int) -> dict:
    out = {}
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            key, _, value = line.partition(":")
            if key in ("VmRSS", "VmHWM"):
                out[key] = int(value.split()[0])      # kB
    except OSError:
        pass
    return out


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seconds", type=float, default=60.0, help="simulated seconds of traffic (latency part)")
    p.add_argument("--tracks", type=int, default=50)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--rss-seconds", type=float, default=20.0, help="wall seconds of the daemon against the SITL")
    p.add_argument("--rss-speed", type=float, default=5.0, help="SITL and daemon clock speed-up for the RSS part")
    p.add_argument("--skip-rss", action="store_true")
    p.add_argument("--clock", choices=("wall", "cpu"), default="wall",
                   help="time passes and plans by perf_counter (wall, includes being descheduled on a "
                        "loaded machine) or by thread CPU time (what an unloaded core would take)")
    args = p.parse_args(argv)

    wall = time.perf_counter()
    clock = time.perf_counter if args.clock == "wall" else time.thread_time
    r = latency_bench(args.seconds, args.tracks, args.seed, clock)
    print(f"[{args.clock} clock] latency: {r['sim_s']:.0f} s simulated in {time.perf_counter() - wall:.1f} s wall, "
          f"grid {r['grid']}, {r['tracks']} live tracks, {r['plans']} plans, phase {r['phase']}, "
          f"vehicle at east {r['east_m']:.0f} m")
    print(describe("telemetry-in -> setpoint-out (receive + tick, passes that sent a setpoint)",
                   r["setpoint_ms"], 10.0))
    print(describe("  of which passes that also replanned", r["replan_pass_ms"]))
    print(describe("  of which passes without a replan", r["plain_setpoint_ms"], 10.0))
    print(describe("receive of one 50-track detector scan", r["scan_receive_ms"]))
    print(describe("every loop pass", r["pass_ms"]))
    print(describe("full replan (predict + inflate + search + smooth)", r["plan_ms"], 20.0))
    if r["stages"]:
        print(f"  last plan stages (ms): {r['stages']}")
    if not args.skip_rss:
        m = rss_bench(args.rss_seconds, args.rss_speed)
        ok = m["hwm_mb"] <= 150
        print(f"daemon RSS: max VmRSS {m['rss_mb']:.1f} MB, VmHWM {m['hwm_mb']:.1f} MB over {m['samples']} s "
              f"against the SITL at {m['speed']:g}x (tlog {m['tlog_bytes'] / 1e6:.1f} MB, "
              f"{m['setpoints']} setpoints sent)  {'PASS' if ok else 'MISS'} (<= 150 MB)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
