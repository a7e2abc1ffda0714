"""MovingAI .map/.scen: parsing, and the (x, y from top-left) -> (row from the
bottom, col) flip at the file boundary."""


import pytest

from companion.core.errors import ConfigError
from companion.core.search import astar
from companion.studies.movingai import from_cell, load_map, load_scen, parse_map, parse_scen, to_cell
from tests.shared_data import MOVINGAI

DATA = MOVINGAI
SMALL = """type octile
height 3
width 4
map
@...
.T..
...G
"""


def test_the_top_left_character_is_the_north_west_cell():
    # When a small map is parsed
    m = parse_map(SMALL)

    # Then the top line is the northern row, and only the '@' and the 'T' are blocked
    assert m.blocked.shape == (3, 4)
    assert m.blocked[2, 0]            # '@' on the first (northern) line
    assert m.blocked[1, 1]            # 'T' on the middle line
    assert m.blocked.sum() == 2       # '.' and 'G' are passable


def test_scen_points_convert_to_row_from_the_bottom():
    # Given a scenario line on the small map, from x, y = (0, 0) to (3, 2)
    text = "version 1\n0\tsmall.map\t4\t3\t0\t0\t3\t2\t3.82842712\n"

    # When it is parsed
    (p,) = parse_scen(text)

    # Then its cells count rows from the bottom, and convert back to x, y
    assert p.start == (2, 0) and p.goal == (0, 3)
    assert p.optimal_length == pytest.approx(3.82842712)
    assert from_cell(*p.start, 3) == (0, 0) and to_cell(3, 2, 3) == p.goal


def test_xy_to_cell_and_back_gives_the_same_point():
    for x in range(4):
        for y in range(3):
            assert from_cell(*to_cell(x, y, 3), 3) == (x, y)


@pytest.mark.parametrize("text, key", [
    ("type octile\nheight 1\nwidth 2\nmap\n.X\n", "line 5"),
    ("type octile\nheight 2\nwidth 2\nmap\n..\n", "map"),
    ("type octile\nheight 1\nwidth 3\nmap\n..\n", "line 5"),
    ("type octile\nwidth 2\nmap\n..\n", "height"),
    ("type hex\nheight 1\nwidth 1\nmap\n.\n", "type"),
    ("height 1\nwidth 1\n", "map"),
])
def test_bad_maps_name_the_problem(text, key):
    with pytest.raises(ConfigError) as err:
        parse_map(text, "bad.map")
    assert err.value.file == "bad.map" and err.value.key == key


@pytest.mark.parametrize("text", [
    "0\tm\t4\t3\t0\t0\t1\t1\t1.0\n",                          # no version line
    "version 1\n0\tm\t4\t3\t0\t0\t1\n",                        # too few fields
    "version 1\n0\tm\t4\t3\t0\t0\t1\tone\t1.0\n",              # not a number
    "version 1\n0\tm\t4\t3\t0\t5\t1\t1\t1.0\n",                # off the map
])
def test_bad_scen_lines_are_config_errors(text):
    with pytest.raises(ConfigError):
        parse_scen(text, "bad.scen")


def test_scen_for_another_map_size_is_rejected(tmp_path):
    # Given a scenario written for a 5 x 5 map
    f = tmp_path / "s.scen"
    f.write_text("version 1\n0\tm\t5\t5\t0\t0\t1\t1\t1.41421356\n")

    # When it is loaded for the 4 x 3 map
    # Then it is rejected
    with pytest.raises(ConfigError):
        load_scen(f, parse_map(SMALL, "small.map"))


def test_missing_file_is_a_config_error(tmp_path):
    with pytest.raises(ConfigError):
        load_map(tmp_path / "none.map")


@pytest.mark.skipif(not (DATA / "arena.map").exists(), reason="MovingAI data not present")
def test_arena_problems_solve_at_the_files_optimal_length():
    # Given the MovingAI arena and its 130 problems
    arena = load_map(DATA / "arena.map")
    problems = load_scen(DATA / "arena.map.scen", arena)
    assert (arena.height, arena.width) == (49, 49) and len(problems) == 130

    # When A* solves each
    for p in problems:
        # Then each start and goal is free, and the path costs the file's optimal length
        assert not arena.blocked[p.start] and not arena.blocked[p.goal]
        cost = astar(arena.blocked, p.start, p.goal, mode="octile", escape=False).cost
        assert cost == pytest.approx(p.optimal_length, rel=1e-6)
