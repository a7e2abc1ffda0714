"""Physics-only benchmark: sim.physics.dynamics.step + sim.physics.controller.Controller.update.

    .venv/bin/python tools/bench_physics.py [--seconds 60] [--hz 250] [--gusts] [--reference]

Flies a closed-loop mission (take off, a square of position steps with yaw,
a velocity leg) for `--seconds` of sim time and reports steps per second of
wall time (best of `--repeat`; the machine may be shared), microseconds per
step, the real-time factor at `--hz`, and a split into controller, wind and
dynamics from a separately timed run. `--reference` flies the pure-Python
references of the compiled kernels instead (ReferenceController,
dynamics.step_reference), for the speed-up on the same machine. No MAVLink,
no animals: the full lockstep benchmark with telemetry lives with the world
(H4's tools).
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from sim.physics import dynamics  # noqa: E402
from sim.physics.control_target import ControlTarget  # noqa: E402
from sim.physics.controller import Controller  # noqa: E402
from sim.physics.controller_reference import ReferenceController  # noqa: E402
from sim.physics.dynamics import QuadState  # noqa: E402
from sim.physics.wind import Wind  # noqa: E402
from sim.vehicle_file import default_vehicle  # noqa: E402

LEGS = [
    ControlTarget.position(0.0, 0.0, -10.0, yaw_rad=0.0),
    ControlTarget.position(20.0, 0.0, -10.0, yaw_rad=0.0),
    ControlTarget.position(20.0, 20.0, -15.0, yaw_rad=math.pi / 2),
    ControlTarget.position(0.0, 20.0, -15.0, yaw_rad=math.pi),
    ControlTarget.velocity(2.0, -2.0, 0.0),
    ControlTarget.position(0.0, 0.0, -10.0, yaw_rad=0.0),
]


def _setup(gusts: bool, reference: bool):
    vehicle = default_vehicle()
    wind = Wind((1.0, 2.0, 0.0), gust_sigma_m_s=1.0 if gusts else 0.0, seed=1)
    if reference:
        return vehicle, ReferenceController(vehicle), dynamics.step_reference, wind
    return vehicle, Controller(vehicle), dynamics.step, wind


def run_plain(seconds: float, hz: float, gusts: bool,
              reference: bool = False) -> tuple[float, float, QuadState]:
    """Wall and CPU seconds for the whole loop, no per-part timers."""
    vehicle, controller, step, wind = _setup(gusts, reference)
    dt = 1.0 / hz
    n = round(seconds * hz)
    leg_steps = max(1, n // len(LEGS))
    state = QuadState.landed()
    start, cpu_start = time.perf_counter(), time.process_time()
    for k in range(n):
        target = LEGS[min(k // leg_steps, len(LEGS) - 1)]
        commands = controller.update(state, target, dt)
        state = step(state, commands, vehicle, dt, wind.sample(k * dt))
    return time.perf_counter() - start, time.process_time() - cpu_start, state


def run_split(seconds: float, hz: float, gusts: bool, reference: bool = False) -> dict:
    """Microseconds per step spent in the controller, the wind and the dynamics."""
    vehicle, controller, step, wind = _setup(gusts, reference)
    dt = 1.0 / hz
    n = round(seconds * hz)
    leg_steps = max(1, n // len(LEGS))
    state = QuadState.landed()
    t_dyn = t_ctl = t_wind = 0.0
    clock = time.perf_counter
    for k in range(n):
        target = LEGS[min(k // leg_steps, len(LEGS) - 1)]
        a = clock()
        commands = controller.update(state, target, dt)
        b = clock()
        air = wind.sample(k * dt)
        c = clock()
        state = step(state, commands, vehicle, dt, air)
        d = clock()
        t_ctl += b - a
        t_wind += c - b
        t_dyn += d - c
    return {"us_dynamics": t_dyn / n * 1e6, "us_controller": t_ctl / n * 1e6,
            "us_wind": t_wind / n * 1e6}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=60.0, help="sim seconds to fly")
    parser.add_argument("--hz", type=float, default=250.0, help="physics rate")
    parser.add_argument("--gusts", action="store_true", help="turn gusts on (1 m/s sigma)")
    parser.add_argument("--repeat", type=int, default=3, help="runs; the fastest counts")
    parser.add_argument("--reference", action="store_true",
                        help="fly the pure-Python references instead of the compiled kernels")
    args = parser.parse_args(argv)
    wall, cpu, final = min((run_plain(args.seconds, args.hz, args.gusts, args.reference)
                            for _ in range(args.repeat)), key=lambda r: r[0])
    steps = round(args.seconds * args.hz)
    split = run_split(args.seconds, args.hz, args.gusts, args.reference)
    print(f"{steps} steps of 1/{args.hz:g} s in {wall:.3f} s wall (best of {args.repeat}): "
          f"{steps / wall:.0f} steps/s, {wall / steps * 1e6:.1f} us/step, "
          f"{args.seconds / wall:.0f}x real time")
    print(f"CPU time of that run: {cpu / steps * 1e6:.1f} us/step, "
          f"{args.seconds / cpu:.0f}x real time on one core (robust to a shared machine)")
    print(f"split (timed separately): controller {split['us_controller']:.1f} us, "
          f"dynamics {split['us_dynamics']:.1f} us, wind {split['us_wind']:.1f} us")
    north, east, down = final.position_ned
    print(f"final position NED: ({north:.2f}, {east:.2f}, {down:.2f})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
