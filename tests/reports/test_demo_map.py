"""The demo's map (companion.reports.demo_map), from a report as the demo
writes it: each animal named and ringed once from the judge's ground truth,
a marker where each disturbance happened, a legend entry for every mark."""

from companion.reports import render
from companion.reports.demo_map import DISTURBANCE_LABEL, map_canvas, map_marks


def report_of_one_pass():
    """An elephant at north 60, east 400 (its 100 m keep-out, 200 m caution
    ring), passed by a flight along north 0; the companion tracked it under
    three track ids (lost and found again), the judge counted one disturbance
    where the drone entered at east 320; a goose 2 km away was never near."""
    track = {"species": "african_elephant", "alert_radius_m": 100.0, "at_closest_ne": None}
    return {
        "scenario": "pass", "flavor": "px4", "disturbances": 1, "mission_complete": True,
        "animals": [
            {"id": "elephant-1", "species": "african_elephant", "alert_radius_m": 100.0, "caution_radius_m": 200.0,
             "min_horizontal_m": 60.0, "animal_at_min_horizontal_ned": [60.0, 400.0, 0.0], "disturbances": 1},
            {"id": "goose-1", "species": "geese", "alert_radius_m": 300.0, "caution_radius_m": 600.0,
             "min_horizontal_m": 2000.0, "animal_at_min_horizontal_ned": [2000.0, 400.0, 0.0], "disturbances": 0}],
        "events": {"disturbances": [{"t_s": 64.0, "animal_id": "elephant-1", "drone_ned": [0.0, 320.0, -40.0],
                                     "animal_ned": [60.0, 400.0, 0.0]}]},
        "path": {"track": [[t, 0.0, 5.0 * t, -40.0] for t in range(0, 161, 4)]},
        "companion": {"map": {
            "vehicle": [], "waypoints": [[0.0, 800.0, -40.0]], "plans": [[[0.0, 0.0], [0.0, 800.0]]],
            "tracks": {f"100:{k}": {**track, "points": [[float(k), 58.0 + k, 398.0 + k], [k + 2.0, 59.0, 401.0]]}
                       for k in (1, 2, 3)}}},
    }


def test_an_animal_tracked_under_three_ids_is_ringed_once_where_the_judge_had_it():
    # When the map's marks are taken from the report
    marks = map_marks(report_of_one_pass())

    # Then the elephant is one animal, at its ground-truth position, with its keep-out and caution ring;
    # the far goose, never near and never tracked, is not on the map
    ((elephant),) = marks.animals
    assert (elephant.animal_id, elephant.north_m, elephant.east_m) == ("elephant-1", 60.0, 400.0)
    assert (elephant.keepout_m, elephant.caution_m) == (100.0, 200.0)


def test_the_animal_is_named_and_each_kind_of_mark_has_a_legend_entry():
    # When the map is drawn
    canvas = map_canvas(report_of_one_pass())

    # Then the elephant is named with its species beside it, and the disturbance with its time
    assert [lb.text for lb in canvas._labels] == ["elephant-1 (african_elephant)", "elephant-1 64 s"]

    # And every kind of mark drawn has its legend entry: keep-out and caution rings, plans, tracks, flight, marks
    assert canvas.legend_labels == [
        "african_elephant: keep-out (judge)", "caution ring (paler)", "planned paths",
        "tracks the companion received (species colour)", "flown", "waypoints", "take-off",
        "animal at closest approach", DISTURBANCE_LABEL]


def test_the_disturbance_is_marked_where_the_drone_entered_the_keep_out():
    # When the map is drawn
    canvas = map_canvas(report_of_one_pass())
    img = canvas.image()
    ox, oy = canvas._origin

    # Then the disturbance marker's colour is at the drone's entry point (north 0, east 320)
    x, y = canvas.world_px(0.0, 320.0)
    assert img.getpixel((round(x + ox), round(y + oy))) == render.DISTURBANCE
    (mark,) = map_marks(report_of_one_pass()).disturbances
    assert (mark.north_m, mark.east_m, mark.t_s) == (0.0, 320.0, 64.0)

    # And the map has metre axes, a scale bar and a north arrow
    assert canvas._axes is not None
    assert sorted(type(f).__name__ for f in canvas._furniture) == ["NorthArrow", "ScaleBar"]
