"""A parameter client as a pure state machine: read first, set, verify, restore.

    client = ParamClient(bytewise=True)          # PX4 packs INT32 bytewise
    client.want("COM_OBL_RC_ACT", 5)             # read it, then set it if it differs
    client.handle(param_value, now)              # every PARAM_VALUE from the autopilot
    out = client.tick(now)                       # ParamRead / ParamSet to send
    client.restore()                             # every value we changed goes back
    client.reports                               # what happened, for the operator (drained by the caller)

Each parameter is read (PARAM_REQUEST_READ -> PARAM_VALUE) before anything is
written: the first value seen is the original, the one `restore` puts back,
and its PARAM_VALUE gives the type to write with. A PARAM_SET counts as done
only once a PARAM_VALUE echoes the wanted value (mavlink.io parameter
protocol: "the drone ... responds with PARAM_VALUE", which the sender must
check; the echo carries the value the autopilot kept). No answer within
`timeout_s`, or an echo with another value, is retried up to `retries` sends;
then the parameter is reported `unknown` (never answered a read) or
`refused` (kept another value), and the caller carries on without it.
"""

from __future__ import annotations

import math
import struct
from dataclasses import dataclass

from companion.core.protocol import PARAM_TYPE_INT32, ParamRead, ParamSet, ParamValue

READ, WRITE, DONE = "read", "write", "done"


def encode(value: float, param_type: int, bytewise: bool) -> float:
    """The float to put in PARAM_SET.param_value: an INT32's bits when `bytewise` (PX4)."""
    if param_type == PARAM_TYPE_INT32 and bytewise:
        as_int = max(-2**31, min(2**31 - 1, round(value)))
        return float(struct.unpack("<f", struct.pack("<i", as_int))[0])
    return float(value)


def decode(raw: float, param_type: int, bytewise: bool) -> float:
    """The value a PARAM_VALUE.param_value carries."""
    if param_type == PARAM_TYPE_INT32 and bytewise:
        return float(struct.unpack("<i", struct.pack("<f", raw))[0])
    return float(raw)


def same_value(a: float, b: float, param_type: int) -> bool:
    if param_type == PARAM_TYPE_INT32:
        return round(a) == round(b)
    return math.isclose(a, b, rel_tol=1e-6, abs_tol=1e-6)     # float32 on the wire


@dataclass(frozen=True)
class ParamReport:
    """One parameter's outcome: set / refused / unknown / restored / restore_failed / read."""
    name: str
    outcome: str
    value: float | None = None       # what the autopilot holds (None: never heard)
    wanted: float | None = None


@dataclass
class _Entry:
    state: str = READ
    wanted: float | None = None      # None: read only
    original: float | None = None
    value: float | None = None
    param_type: int | None = None
    sends: int = 0
    due_s: float = -math.inf
    written: bool = False            # a verified write of ours stands
    restoring: bool = False


class ParamClient:
    def __init__(self, bytewise: bool, *, timeout_s: float = 1.0, retries: int = 3) -> None:
        self.bytewise = bytewise
        self.timeout_s = timeout_s
        self.retries = retries
        self.reports: list[ParamReport] = []
        self._entries: dict[str, _Entry] = {}

    # ---- requests -------------------------------------------------------
    def read(self, name: str) -> None:
        """Learn a parameter's value without writing it (`value(name)` once read)."""
        self._entries.setdefault(name, _Entry())

    def want(self, name: str, value: float) -> None:
        """Have the autopilot hold `value` (read first, write if it differs)."""
        entry = self._entries.setdefault(name, _Entry())
        if entry.restoring:
            return                       # handing back: too late to want anything
        entry.wanted = value
        if entry.original is None:
            if entry.state != DONE:      # being read: the answer writes it
                entry.state = READ
            return                       # DONE without a value: unknown, stays so
        self._write_if_needed(name, entry)

    def restore(self) -> None:
        """Put back the original of every parameter we may have changed."""
        for entry in self._entries.values():
            maybe_written = entry.written or (entry.state == WRITE and entry.sends > 0)
            if entry.original is None or not maybe_written:
                entry.state = DONE       # nothing of ours to undo; a pending read or write is dropped
                continue
            entry.wanted, entry.restoring = entry.original, True
            entry.state, entry.sends, entry.due_s = WRITE, 0, -math.inf

    # ---- state ----------------------------------------------------------
    @property
    def busy(self) -> bool:
        return any(entry.state != DONE for entry in self._entries.values())

    def pending(self, name: str) -> bool:
        entry = self._entries.get(name)
        return entry is not None and entry.state != DONE

    def value(self, name: str) -> float | None:
        entry = self._entries.get(name)
        return None if entry is None else entry.value

    def original(self, name: str) -> float | None:
        entry = self._entries.get(name)
        return None if entry is None else entry.original

    def changed(self) -> dict[str, tuple[float, float]]:
        """name -> (original, value now) for each parameter our writes changed."""
        return {name: (e.original, e.value) for name, e in self._entries.items()
                if e.written and e.original is not None and e.value is not None}

    # ---- in / out -------------------------------------------------------
    def handle(self, pv: ParamValue, now: float) -> None:
        entry = self._entries.get(pv.name)
        if entry is None:
            return                       # not one of ours
        value = decode(pv.raw, pv.param_type, self.bytewise)
        entry.value, entry.param_type = value, pv.param_type
        if entry.original is None:
            entry.original = value       # read before any write of ours: the original
        if entry.state == READ:
            entry.sends = 0
            if entry.wanted is None:
                entry.state = DONE
                self.reports.append(ParamReport(pv.name, "read", value))
            else:
                self._write_if_needed(pv.name, entry)
        elif entry.state == WRITE:
            assert entry.wanted is not None  # set with the WRITE state
            if same_value(value, entry.wanted, pv.param_type):
                entry.state = DONE
                entry.written = not entry.restoring
                self.reports.append(ParamReport(pv.name, "restored" if entry.restoring else "set", value))
            else:
                entry.due_s = now        # kept another value: try again at once (counted)

    def tick(self, now: float) -> list[ParamRead | ParamSet]:
        out: list[ParamRead | ParamSet] = []
        for name, entry in self._entries.items():
            if entry.state == DONE or now < entry.due_s:
                continue
            if entry.sends >= self.retries:
                self._give_up(name, entry)
                continue
            entry.sends += 1
            entry.due_s = now + self.timeout_s
            if entry.state == READ:
                out.append(ParamRead(name))
            else:
                assert entry.wanted is not None and entry.param_type is not None
                out.append(ParamSet(name, encode(entry.wanted, entry.param_type, self.bytewise), entry.param_type))
        return out

    # ---- helpers --------------------------------------------------------
    def _write_if_needed(self, name: str, entry: _Entry) -> None:
        assert entry.wanted is not None and entry.value is not None and entry.param_type is not None
        if same_value(entry.value, entry.wanted, entry.param_type):
            entry.state = DONE           # already so: nothing to write, nothing to restore
            if entry.value != entry.original:
                entry.written = True
            return
        entry.state, entry.sends, entry.due_s = WRITE, 0, -math.inf

    def _give_up(self, name: str, entry: _Entry) -> None:
        if entry.state == READ:
            outcome = "unknown"
        else:
            outcome = "restore_failed" if entry.restoring else "refused"
        entry.state = DONE
        self.reports.append(ParamReport(name, outcome, entry.value, entry.wanted))
