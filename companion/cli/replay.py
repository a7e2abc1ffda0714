"""`companion replay`: a flown log against an overlay of animals.

    companion replay LOG [--scenario OVERLAY.yaml] [--config C.yaml] [--dt S]
                         [--report out.json] [--png out.png] [--json] [--no-core]

LOG is any flight log `companion.logs` reads (MAVLink .tlog, ArduPilot
DataFlash .bin / text .log, PX4 .ulg; the format is sniffed from the content).
The flown trajectory is extracted in local NED; with an overlay
(companion.replay.overlay, the schema) the animals are stepped along it and
the summary gives, per animal, the minimum 3-D distance against its alert
radius and every disturbance. Our own tlogs are re-run through the
companion's core, and with an overlay what the companion would have
commanded is judged against the same animals (companion.replay.log_replay);
`--no-core` skips both (the fast what-if).
`--json` prints the same report as one JSON object (machine use), `--report`
writes it to a file, `--png` draws the track, the animals and their keep-outs.
A progress bar goes to stderr (a terminal only) once the work has taken more
than a couple of seconds.

The shell only: parse the arguments, call companion.replay, print, and map a
failing core replay, or animals the flown track disturbed, to exit code 1.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import TextIO

from companion.cli.main import EXIT_FAILED, EXIT_OK
from companion.logs import NoPosition
from companion.replay.log_replay import replay_log
from companion.replay.report import to_report
from companion.replay.summary import describe, describe_log
from companion.reports.replay_map import draw_replay

HELP = "replay a flight log (tlog, DataFlash, ULog) against an overlay of animals"
EXIT_CODES = """exit codes:
  0  replayed: no overlay animal disturbed, and our own tlog's setpoints regenerated identically
  1  the flown track disturbed an overlay animal, or the core replay failed (setpoints differ)
  2  bad input: unreadable log, config, overlay or arguments
  130  interrupted (Ctrl-C)"""
PROGRESS_DELAY_S = 2.0


# ---- progress ------------------------------------------------------------------

class ProgressBar:
    """A plain-text bar on a terminal, drawn only once the work has taken longer
    than `delay_s` (fast replays print nothing). Stages share the bar by weight."""

    def __init__(self, stream: TextIO | None = None, delay_s: float = PROGRESS_DELAY_S,
                 enabled: bool | None = None, clock: Callable[[], float] = time.monotonic,
                 width: int = 30) -> None:
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = enabled if enabled is not None else bool(getattr(self.stream, "isatty", lambda: False)())
        self.delay_s, self.clock, self.width = delay_s, clock, width
        self.started = clock()
        self.drawn = False
        self.label, self.low, self.high = "", 0.0, 1.0

    def stage(self, label: str, low: float, high: float) -> Callable[[float], None]:
        """A callback mapping a stage's 0..1 onto [low, high] of the bar."""
        def update(fraction: float) -> None:
            self.label, self.low, self.high = label, low, high
            self.update(low + (high - low) * min(max(fraction, 0.0), 1.0))
        return update

    def update(self, fraction: float) -> None:
        if not self.enabled or self.clock() - self.started < self.delay_s:
            return
        filled = int(round(fraction * self.width))
        self.stream.write(f"\r[{'#' * filled}{'.' * (self.width - filled)}] {fraction * 100:3.0f}% {self.label:<24}")
        self.stream.flush()
        self.drawn = True

    def close(self) -> None:
        if self.drawn:
            self.stream.write("\r" + " " * (self.width + 32) + "\r")
            self.stream.flush()


# ---- the command ----------------------------------------------------------------

def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("log", type=Path, help="flight log: .tlog, DataFlash .bin/.log or PX4 .ulg")
    parser.add_argument("--scenario", type=Path, metavar="OVERLAY.yaml",
                        help="animals to place along the flown track (configs/scenarios/overlay_*.yaml)")
    parser.add_argument("--config", type=Path, metavar="C.yaml",
                        help="companion config (its species table; the core replay uses all of it)")
    parser.add_argument("--species", type=Path, metavar="FILE", help="species table (default configs/species.yaml)")
    parser.add_argument("--dt", type=float, metavar="S", help="fixed step in seconds (default: the log's samples)")
    parser.add_argument("--seed", type=int, help="override the overlay's seed")
    parser.add_argument("--report", type=Path, metavar="out.json", help="write the JSON report to a file")
    parser.add_argument("--png", type=Path, metavar="out.png", help="draw the track, animals and keep-outs")
    parser.add_argument("--json", action="store_true", help="print the report as JSON instead of a table")
    parser.add_argument("--no-core", action="store_true",
                        help="skip the companion core (its replay and commanded path): track and animals only")
    parser.add_argument("--progress", action=argparse.BooleanOptionalAction, default=None,
                        help="progress bar on stderr (default: on a terminal, after 2 s)")


def run(args: argparse.Namespace, out: TextIO | None = None) -> int:
    out = out or sys.stdout
    progress = ProgressBar(enabled=args.progress)
    skip_core = {"replay_own": None, "commands_along": None} if args.no_core else {}
    try:
        result = replay_log(args.log, overlay_path=args.scenario, config_path=args.config,
                            species_path=args.species, dt_s=args.dt, seed=args.seed, progress=progress,
                            **skip_core)
    except NoPosition as exc:
        progress.close()
        # Say what the file is before the one-line error (the CLI prints that).
        if exc.stats is not None and not args.json:
            print(describe_log(args.log, exc.stats, exc.vehicle, exc.warnings), file=out)
        raise
    progress.close()
    report = to_report(result)
    if args.report is not None:
        args.report.parent.mkdir(parents=True, exist_ok=True)
        args.report.write_text(json.dumps(report, indent=2) + "\n")
    if args.png is not None:
        draw_replay(result).save(args.png)
    if args.json:
        print(json.dumps(report), file=out)
    else:
        print(describe(result), file=out)
        for path in (args.report, args.png):
            if path is not None:
                print(f"wrote {path}", file=out)
    # The track and the animals were reported; a failing core replay, or an
    # overlay animal the flown track disturbed, still fails the run (exit 1).
    return EXIT_FAILED if result.core_error or report["disturbed"] else EXIT_OK
