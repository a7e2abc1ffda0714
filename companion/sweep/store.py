"""The sweep's results: one JSON line per finished flight in OUT/results.jsonl.

Each line is flushed as its flight finishes, so an interrupted sweep loses
at most the flights in the air; on restart the (family, seed, config)
triples already on file are skipped, never flown or written twice. A torn
last line (the process died mid-write) is ignored and overwritten.
"""

from __future__ import annotations

import json
from collections.abc import Iterable
from pathlib import Path
from typing import Any

RESULTS_FILE = "results.jsonl"

Triple = tuple[str, int, str]      # (family, seed, config)


def triple_of(record: dict[str, Any]) -> Triple:
    return (str(record["family"]), int(record["seed"]), str(record["config"]))


class ResultStore:
    """Appends records to `out_dir`/results.jsonl and knows which triples are done."""

    def __init__(self, out_dir: str | Path) -> None:
        self.path = Path(out_dir) / RESULTS_FILE
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.records: list[dict[str, Any]] = []
        self._truncate_torn_tail()
        if self.path.exists():
            for line in self.path.read_text().splitlines():
                if line.strip():
                    self.records.append(json.loads(line))
        self.done: set[Triple] = {triple_of(r) for r in self.records}

    def _truncate_torn_tail(self) -> None:
        if not self.path.exists():
            return
        data = self.path.read_bytes()
        if data and not data.endswith(b"\n"):
            self.path.write_bytes(data[:data.rfind(b"\n") + 1])

    def pending(self, wanted: Iterable[Triple]) -> list[Triple]:
        """`wanted` minus what is on file, in order, without repeats."""
        seen = set(self.done)
        todo = []
        for triple in wanted:
            if triple not in seen:
                seen.add(triple)
                todo.append(triple)
        return todo

    def append(self, record: dict[str, Any]) -> bool:
        """Write one record (flushed); False (nothing written) when its triple is already done."""
        triple = triple_of(record)
        if triple in self.done:
            return False
        with self.path.open("a") as f:
            f.write(json.dumps(record, allow_nan=False, sort_keys=True) + "\n")
            f.flush()
        self.done.add(triple)
        self.records.append(record)
        return True
