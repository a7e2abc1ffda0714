"""Recorded against regenerated outbound messages, tick by tick: counts,
first differences, and where and how far the setpoints diverge
(companion.replay.rerun's `replay_own` reports these)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from companion.core.errors import InvalidInput
from companion.mavlink.codec import Codec

SETPOINT = "SET_POSITION_TARGET_LOCAL_NED"
COMPARED = (SETPOINT, "COMMAND_LONG", "STATUSTEXT", "HEARTBEAT")
SHUTDOWN_TEXT = "Companion shutting down"      # companion.core.node.Node.shutdown's STATUSTEXT
MAX_DIFFERENCES = 10
DIVERGED_M = 0.01          # a setpoint pair this far apart horizontally counts as diverged
SPAN_GAP_S = 1.0           # diverged ticks closer than this belong to one span
MAX_SPANS = 20

_SHORT = {SETPOINT: "setpoint", "COMMAND_LONG": "command", "STATUSTEXT": "text", "HEARTBEAT": "heartbeat"}


@dataclass
class Outbound:
    """One outbound message, recorded or regenerated."""
    tick: int                 # index of the tick (the outbound group) it belongs to
    time_s: float             # UNIX seconds, the node's `now`
    kind: str
    msg: Any
    raw: bytes


@dataclass
class Comparison:
    counts: dict = field(default_factory=dict)     # kind -> {recorded, regenerated, mismatched}
    differences: list = field(default_factory=list)
    first_divergence_s: float | None = None
    byte_identical: int = 0
    pairs: list = field(default_factory=list)      # (time_s, recorded, regenerated) setpoint pairs
    missing: list = field(default_factory=list)    # (time_s, side missing it) unpaired setpoints
    same_setpoints: int = 0                        # pairs in byte-identical ticks (not in `pairs`)


def statustext_of(msg) -> str:
    text = msg.text
    return text.decode("utf-8", "replace") if isinstance(text, bytes) else str(text)


def decoded(decoder: Codec, raw: bytes, tick: int, t: float) -> Outbound:
    packet = decoder.decode_frame(raw)
    if packet is None or packet.message is None:     # our own encoder's output always decodes
        raise InvalidInput("regenerated packet", raw.hex(), "does not decode")
    return Outbound(tick, t, packet.message.get_type(), packet.message, raw)


def _fields(msg) -> dict:
    return {name: getattr(msg, name) for name in msg.get_fieldnames()}


def _same(a, b) -> bool:
    """Field equality where NaN equals NaN (COMMAND_LONG's "unchanged" params)."""
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return a == b


def _differ(a, b) -> bool:
    fa, fb = _fields(a), _fields(b)
    return any(not _same(fa[k], fb[k]) for k in fa)


def _fmt(value) -> str:
    if isinstance(value, float):
        return f"{value:.2f}"
    if isinstance(value, (bytes, str)):
        text = value.decode("utf-8", "replace") if isinstance(value, bytes) else value
        return repr(text.rstrip("\x00"))
    return str(value)


def _summary(kind: str, msg) -> str:
    if kind == SETPOINT:
        return f"x {msg.x:.2f} y {msg.y:.2f} z {msg.z:.2f}"
    if kind == "STATUSTEXT":
        return _fmt(msg.text)
    if kind == "COMMAND_LONG":
        return str(msg.command)
    return kind


def compare(recorded: list[Outbound], regenerated: list[Outbound], log_start_s: float) -> Comparison:
    """Tick by tick, per message type in order: field-for-field pairs."""
    cmp = Comparison()
    for kind in COMPARED:
        cmp.counts[kind] = {"recorded": 0, "regenerated": 0, "mismatched": 0}
    by_tick: dict[int, tuple[list, list]] = {}
    for o in recorded:
        by_tick.setdefault(o.tick, ([], []))[0].append(o)
    for o in regenerated:
        by_tick.setdefault(o.tick, ([], []))[1].append(o)
    for tick in sorted(by_tick):
        rec, reg = by_tick[tick]
        kinds = sorted({o.kind for o in rec + reg}, key=lambda k: (k not in COMPARED, k))
        for kind in kinds:
            a = [o for o in rec if o.kind == kind]
            b = [o for o in reg if o.kind == kind]
            counts = cmp.counts.setdefault(kind, {"recorded": 0, "regenerated": 0, "mismatched": 0})
            counts["recorded"] += len(a)
            counts["regenerated"] += len(b)
            for i in range(max(len(a), len(b))):
                x = a[i] if i < len(a) else None
                y = b[i] if i < len(b) else None
                t = (x or y).time_s
                when = f"t={t - log_start_s:.2f} s"
                if x is not None and y is not None:
                    if x.raw == y.raw:
                        cmp.byte_identical += 1
                    fy = _fields(y.msg)
                    changed = [(name, va, fy[name]) for name, va in _fields(x.msg).items()
                               if not _same(va, fy[name])]
                    if kind == SETPOINT:
                        cmp.pairs.append((t, x.msg, y.msg))
                    if not changed:
                        continue
                    text = ", ".join(f"{n} {_fmt(va)} -> {_fmt(vb)}" for n, va, vb in changed[:4])
                    diff = f"{when}: {_SHORT.get(kind, kind)} {text}"
                else:
                    side = "recorded but not regenerated" if y is None else "regenerated but not recorded"
                    diff = f"{when}: {_SHORT.get(kind, kind)} {_summary(kind, (x or y).msg)} {side}"
                    if kind == SETPOINT:
                        cmp.missing.append((t, "regenerated" if y is None else "recorded"))
                counts["mismatched"] += 1
                if cmp.first_divergence_s is None:
                    cmp.first_divergence_s = round(t - log_start_s, 6)   # whole microseconds
                if len(cmp.differences) < MAX_DIFFERENCES:
                    cmp.differences.append(diff)
    return cmp


def divergence(cmp: Comparison, log_start_s: float) -> dict:
    """Where and how much the regenerated setpoints differ from the recorded."""
    paired = len(cmp.pairs) + cmp.same_setpoints
    out: dict[str, Any] = {"paired_setpoints": paired, "unpaired_setpoints": len(cmp.missing),
                           "differing_setpoints": 0, "max_horizontal_m": 0.0, "mean_horizontal_m": 0.0,
                           "max_vertical_m": 0.0, "max_velocity_difference_m_s": 0.0,
                           "max_heading_difference_deg": 0.0, "spans": [], "span_count": 0,
                           "diverged_time_s": 0.0}
    unpaired = [round(m[0] - log_start_s, 6) for m in cmp.missing]
    if not cmp.pairs:
        out.update(_spans(sorted(unpaired), {}))
        return out
    t = np.round(np.array([p[0] for p in cmp.pairs]) - log_start_s, 6)     # log time, whole microseconds
    rec = np.array([(p[1].x, p[1].y, p[1].z) for p in cmp.pairs], dtype=float)
    reg = np.array([(p[2].x, p[2].y, p[2].z) for p in cmp.pairs], dtype=float)
    horizontal = np.hypot(*(reg[:, :2] - rec[:, :2]).T)
    vertical = np.abs(reg[:, 2] - rec[:, 2])
    differs = np.array([_differ(p[1], p[2]) for p in cmp.pairs])
    v_rec = np.array([(p[1].vx, p[1].vy) for p in cmp.pairs], dtype=float)
    v_reg = np.array([(p[2].vx, p[2].vy) for p in cmp.pairs], dtype=float)
    dv = np.hypot(*(v_reg - v_rec).T)
    heading = np.degrees(np.abs(np.angle(np.exp(1j * (np.arctan2(v_reg[:, 1], v_reg[:, 0])
                                                      - np.arctan2(v_rec[:, 1], v_rec[:, 0]))))))
    moving = (np.hypot(*v_rec.T) > 0.3) & (np.hypot(*v_reg.T) > 0.3)   # headings of slower ones are noise
    k = int(np.argmax(horizontal))
    out.update({
        "differing_setpoints": int(differs.sum()),
        "max_horizontal_m": float(horizontal[k]),
        "max_horizontal_at_s": float(t[k]),
        "recorded_at_max_ned": [float(v) for v in rec[k]],
        "regenerated_at_max_ned": [float(v) for v in reg[k]],
        "mean_horizontal_m": float(horizontal.sum() / paired),
        "mean_horizontal_diverged_m": float(horizontal[horizontal > DIVERGED_M].mean())
        if np.any(horizontal > DIVERGED_M) else 0.0,
        "max_vertical_m": float(vertical.max()),
        # Guidance leads the position setpoint only lead_time_s ahead and
        # carries the motion in the velocity feed-forward: that is where a
        # different plan shows first.
        "max_velocity_difference_m_s": float(dv.max()),
        "max_velocity_difference_at_s": float(t[int(np.argmax(dv))]),
        "mean_velocity_difference_m_s": float(dv.sum() / paired),
        "max_heading_difference_deg": float(heading[moving].max()) if moving.any() else 0.0,
        "max_heading_difference_at_s": float(t[moving][int(np.argmax(heading[moving]))]) if moving.any() else None,
    })
    out.update(_spans(sorted([float(x) for x in t[differs]] + unpaired),
                      dict(zip((float(x) for x in t), horizontal))))
    return out


def _spans(times: list[float], distance_at: dict) -> dict:
    """Runs of differing (or unpaired) setpoints, merged across gaps shorter
    than SPAN_GAP_S, with the largest horizontal distance in each."""
    spans: list[dict] = []
    for x in times:
        d = float(distance_at.get(x, 0.0))
        if spans and x - spans[-1]["end_s"] <= SPAN_GAP_S:
            spans[-1]["end_s"] = x
            spans[-1]["setpoints"] += 1
            spans[-1]["max_horizontal_m"] = max(spans[-1]["max_horizontal_m"], d)
        else:
            spans.append({"start_s": x, "end_s": x, "setpoints": 1, "max_horizontal_m": d})
    return {"spans": spans[:MAX_SPANS], "span_count": len(spans),
            "diverged_time_s": float(sum(s["end_s"] - s["start_s"] for s in spans))}


# ---- what the companion would have commanded along someone else's track --------
