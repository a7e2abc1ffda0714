"""results.jsonl: appended per flight, resumed without duplicates."""

from __future__ import annotations

import json

from companion.sweep.store import ResultStore


def _record(seed, config="ours"):
    return {"family": "tiny", "seed": seed, "config": config, "completed": True}


def _lines(path):
    return [json.loads(line) for line in path.read_text().splitlines()]


def test_a_reopened_store_skips_done_triples(tmp_path):
    # Given a store that has recorded seeds 1 and 2 with "ours"
    store = ResultStore(tmp_path)
    assert store.append(_record(1)) and store.append(_record(2))
    # When it is opened again (the sweep restarted)
    again = ResultStore(tmp_path)
    # Then only the missing triples are pending, in order, once each
    wanted = [("tiny", s, c) for s in (1, 2, 3) for c in ("ours", "classic")] + [("tiny", 3, "ours")]
    assert again.pending(wanted) == [("tiny", 1, "classic"), ("tiny", 2, "classic"),
                                     ("tiny", 3, "ours"), ("tiny", 3, "classic")]


def test_appending_a_done_triple_writes_nothing(tmp_path):
    store = ResultStore(tmp_path)
    store.append(_record(1))
    assert not ResultStore(tmp_path).append(_record(1))
    assert not store.append(_record(1))
    assert _lines(store.path) == [_record(1)]


def test_a_torn_last_line_is_dropped_and_that_flight_flown_again(tmp_path):
    # Given a file whose last write was cut off mid-line
    store = ResultStore(tmp_path)
    store.append(_record(1))
    with store.path.open("a") as f:
        f.write('{"family": "tiny", "seed": 2, "con')
    # When reopened
    again = ResultStore(tmp_path)
    # Then the torn record is not counted as done and the file holds whole lines only
    assert again.pending([("tiny", 2, "ours")]) == [("tiny", 2, "ours")]
    again.append(_record(2))
    assert _lines(store.path) == [_record(1), _record(2)]
