"""`make demo`'s flight on a busy machine, many times: does the quick start hold?

    python tools/loaded_demo.py [--runs 10] [--loops 4] [--min-rate 19] [--out out/loaded_demo]

Starts `--loops` busy CPU loops (processes spinning on nothing), then runs
`companion demo` (the UDP demo the README's quick start runs) `--runs` times
beside them, one after another, each with its own report. Per run it prints
whether the mission completed, the failsafes, the setpoint rate in sim time,
the pace the SITL achieved (x real time) and how often it waited for the
companion. Exit code 0 when every run completed with no failsafe and a
setpoint rate >= --min-rate Hz, else 1. The loops are stopped on the way
out, Ctrl-C included.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SPIN = "while True: pass"


def run_demo(out: Path, k: int) -> dict:
    report = out / f"run{k:02d}.json"
    cmd = [sys.executable, "-m", "companion", "demo", "--report", str(report),
           "--png", str(out / f"run{k:02d}.png"), "--record", str(out / f"run{k:02d}.tlog")]
    started = time.monotonic()
    proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    wall_s = time.monotonic() - started
    if not report.exists():
        return {"exit": proc.returncode, "wall_s": wall_s, "error": proc.stderr.strip()[-300:]}
    data = json.loads(report.read_text())
    realtime = data.get("realtime") or {}
    return {"exit": proc.returncode, "wall_s": wall_s, "complete": data.get("mission_complete"),
            "failsafes": data.get("failsafes"), "rate_hz": data.get("setpoint_rate_hz"),
            "disturbances": data.get("disturbances"), "pace_x": realtime.get("speed_achieved_x"),
            "waits": realtime.get("waits_for_companion")}


def passed(run: dict, min_rate: float) -> bool:
    return bool(run.get("complete")) and run.get("failsafes") == 0 and run.get("disturbances") == 0 \
        and (run.get("rate_hz") or 0.0) >= min_rate


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--runs", type=int, default=10)
    p.add_argument("--loops", type=int, default=4, help="busy CPU loops beside the demo")
    p.add_argument("--min-rate", type=float, default=19.0, help="setpoint rate (Hz, sim time) a run must keep")
    p.add_argument("--out", type=Path, default=ROOT / "out" / "loaded_demo")
    args = p.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    loops = [subprocess.Popen([sys.executable, "-c", SPIN]) for _ in range(args.loops)]
    ok = 0
    try:
        print(f"{args.runs} runs of `companion demo` beside {args.loops} busy loops "
              f"(pass: complete, 0 failsafes, 0 disturbances, >= {args.min_rate:g} Hz)", flush=True)
        print(f"{'run':>3} {'exit':>4} {'complete':>8} {'failsafes':>9} {'rate Hz':>7} {'pace x':>6} "
              f"{'waits':>6} {'wall s':>6}  verdict", flush=True)
        for k in range(1, args.runs + 1):
            run = run_demo(args.out, k)
            good = passed(run, args.min_rate)
            ok += good
            print(f"{k:>3} {run['exit']:>4} {str(run.get('complete')):>8} {str(run.get('failsafes')):>9} "
                  f"{str(run.get('rate_hz')):>7} {str(run.get('pace_x')):>6} {str(run.get('waits')):>6} "
                  f"{run['wall_s']:>6.1f}  {'pass' if good else 'FAIL ' + run.get('error', '')}", flush=True)
    finally:
        for proc in loops:
            proc.kill()
            proc.wait()
    print(f"{ok} of {args.runs} runs passed")
    return 0 if ok == args.runs else 1


if __name__ == "__main__":
    sys.exit(main())
