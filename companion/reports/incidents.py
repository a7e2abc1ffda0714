"""Every failsafe, hold and stop of a flight, each saying when, where and why,
for the demo's and lockstep's reports and the demo's summary table.

    records = [event_record(e, t0) for e in node.events]     # JSON-ready NodeEvents
    report["incidents"] = incidents(sim_report["events"]["failsafes"], records)
    lines = incident_lines(report["incidents"])

An incident (JSON-ready), in order of `sim_time_s`:

* `kind`: `failsafe` (the autopilot took one: the SITL's ground truth),
  `hold` (the companion held: a HOLD or WAIT safety decision), `stop`
  (the companion stopped commanding: a STOP_COMMANDING decision);
* `sim_time_s`: when, on the SITL's clock (for the companion's events over
  UDP, the autopilot's clock as the companion knew it, companion.core.events:
  late by up to a telemetry period; exact in lockstep);
* `position`: `north_m`, `east_m`, `alt_m` (local NED about the EKF origin,
  alt_m = -down_m): the SITL's truth for a failsafe, the companion's last
  position for its own events; None when not known;
* `what`: the failsafe and the mode it took, or the companion's STATUSTEXT;
* `autopilot_text`: the autopilot's STATUSTEXT that came with it: for a
  failsafe the one it sent then, for the companion's events what the
  companion heard from the autopilot in the AUTOPILOT_WINDOW_S before;
* `companion_reason`: the safety table's reason (companion.core.safety.Reason)
  when the companion caused it: its own holds and stops, and a failsafe
  that followed the companion stopping of its own accord (OWN_STOPS: not a
  stop that answered the autopilot's mode change or disarm); else None;
* `duration_s` (holds): until the companion's next safety decision (None:
  still holding when the flight ended).
"""

from __future__ import annotations

import math

from companion.core.events import NodeEvent
from companion.core.safety import TABLE, Action, Reason

AUTOPILOT_WINDOW_S = 2.0       # autopilot texts this long before a companion event came with it
OWN_STOPS = {Reason.ARM_TIMED_OUT.value, Reason.TAKEOFF_TIMED_OUT.value, Reason.SHUTTING_DOWN.value}
_KINDS = {Action.HOLD: "hold", Action.WAIT: "hold", Action.STOP_COMMANDING: "stop"}


def event_record(event: NodeEvent, t0: float, sim_epoch_s: float | None = None) -> dict:
    """One NodeEvent as the reports keep it: `time_s` on the node's clock
    from `t0`; `sim_time_s` exact when the node's clock is the sim's shifted
    by `sim_epoch_s` (lockstep), else the autopilot's clock as the node knew it."""
    p = event.position
    at = event.time_s - sim_epoch_s if sim_epoch_s is not None else event.autopilot_time_s
    return {"time_s": round(event.time_s - t0, 3), "text": event.text,
            "source": "autopilot" if event.autopilot else "companion",
            "reason": None if event.reason is None else event.reason.value,
            "sim_time_s": None if at is None or not math.isfinite(at) else round(at, 2),
            "position": None if p is None else {"north_m": _m(p.north_m), "east_m": _m(p.east_m),
                                                "alt_m": _m(-p.down_m)}}


def incidents(failsafes: list[dict], events: list[dict]) -> list[dict]:
    """The flight's failsafes (the SITL's `events.failsafes`), holds and
    stops (the companion's event records), by sim time."""
    heard = [e for e in events if e.get("source") == "autopilot" and e.get("sim_time_s") is not None]
    decisions = [e for e in events if e.get("source") == "companion" and e.get("reason")]
    out = []
    for k, e in enumerate(decisions):
        kind = _KINDS.get(TABLE[Reason(e["reason"])][0])
        if kind is None:
            continue
        t = e.get("sim_time_s")
        item = {"kind": kind, "sim_time_s": t, "position": e.get("position"), "what": e["text"],
                "autopilot_text": _heard_before(heard, t), "companion_reason": e["reason"]}
        if kind == "hold":
            later = decisions[k + 1]["sim_time_s"] if k + 1 < len(decisions) else None
            item["duration_s"] = None if later is None or t is None else round(later - t, 2)
        out.append(item)
    stops = [i for i in out if i["companion_reason"] in OWN_STOPS and i["sim_time_s"] is not None]
    taken = []
    for f in failsafes:
        before = [s for s in stops if s["sim_time_s"] <= f["t_s"]]
        taken.append({"kind": "failsafe", "sim_time_s": f["t_s"], "position": f.get("position"),
                      "what": f"{f['what']} -> {f['mode']}", "autopilot_text": f.get("statustext") or None,
                      "companion_reason": before[-1]["companion_reason"] if before else None})
    # Failsafes first at equal times: the companion's answer to one comes with it.
    return sorted(taken + out, key=lambda i: math.inf if i["sim_time_s"] is None else i["sim_time_s"])


def incident_lines(items: list[dict]) -> list[str]:
    """One line per incident for the summary table: when, what, where, why."""
    lines = []
    for i in items:
        p = i.get("position")
        where = "position unknown" if p is None else (
            f"N {_d(p['north_m']):7.1f} E {_d(p['east_m']):7.1f} alt {_d(p['alt_m']):5.1f} m")
        t = "-" if i["sim_time_s"] is None else f"{i['sim_time_s']:.1f}"
        why = [f"companion: {i['companion_reason']}" if i["companion_reason"] else "",
               f"autopilot: \"{i['autopilot_text']}\"" if i["autopilot_text"] else ""]
        held = f" for {i['duration_s']:.1f} s" if i.get("duration_s") is not None else ""
        lines.append(f"    t {t:>7} s  {i['kind']:<8}  {where}  {i['what']}{held}"
                     + "".join(f"; {w}" for w in why if w))
    return lines


def _m(value: float) -> float:
    return round(value, 2) + 0.0          # + 0.0: never "-0.0"


def _d(value: float) -> float:
    """`value` as shown to a decimetre, never "-0.0"."""
    return round(value, 1) + 0.0


def _heard_before(heard: list[dict], t: float | None) -> str | None:
    if t is None:
        return None
    said = [e["text"] for e in heard if t - AUTOPILOT_WINDOW_S <= e["sim_time_s"] <= t]
    return " | ".join(said) or None
