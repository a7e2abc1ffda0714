"""The worst flight of each (family, config): disturbed first, then not
completed, then slowest; its map linked from the summary once drawn."""

from __future__ import annotations

from companion.sweep.worst import map_path, worst_flights, worst_markdown


def flight(seed, config="ours", disturbances=0, completed=True, time_s=100.0):
    return {"family": "f", "seed": seed, "config": config, "disturbances": disturbances, "completed": completed,
            "mission_time_s": time_s if completed else None, "flight_time_s": time_s + 60.0, "min_margin_m": 3.0}


def test_disturbed_beats_not_completed_beats_slowest_and_the_lower_seed_breaks_ties():
    assert worst_flights([flight(1, time_s=900.0), flight(2, completed=False), flight(3, disturbances=1),
                          flight(4, disturbances=2)])[("f", "ours")]["seed"] == 4
    assert worst_flights([flight(1, time_s=900.0), flight(2, completed=False)])[("f", "ours")]["seed"] == 2
    assert worst_flights([flight(1, time_s=100.0), flight(2, time_s=300.0)])[("f", "ours")]["seed"] == 2
    assert worst_flights([flight(5), flight(3)])[("f", "ours")]["seed"] == 3


def test_one_row_per_family_and_config_linking_only_the_maps_drawn(tmp_path):
    # Given ours' worst flight's map drawn, classic's not
    records = [flight(1), flight(2, disturbances=1), flight(1, config="classic", completed=False)]
    drawn = map_path(tmp_path, records[1])
    drawn.parent.mkdir()
    drawn.write_bytes(b"png")
    # When the section is written
    text = worst_markdown(records, tmp_path)
    # Then each (family, config) has one row, saying why, and only the drawn map is linked
    assert "| f | ours | 2 | 1 disturbance(s) | 3.0 | [f-2-ours.png](worst/f-2-ours.png) |" in text
    assert "| f | classic | 1 | not completed | 3.0 | not drawn |" in text
