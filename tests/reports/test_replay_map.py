"""The `companion replay --png` map (companion.reports.replay_map): metre
axes, scale bar, north arrow, animals named, a marker where the drone
entered each keep-out, a legend entry for every mark."""

import numpy as np
import pytest

from companion.animals.specs import AnimalSpec
from companion.configfiles.reader import load_species
from companion.logs.trajectory import LogStats, Trajectory
from companion.replay.exposure import compute_exposure
from companion.replay.log_replay import ReplayResult
from companion.reports import render
from companion.reports.replay_map import draw_replay


@pytest.fixture(scope="module")
def passed_koala():
    """An eastward pass at 10 m from east -100 m at 5 m/s, over a koala
    resting 20 m north of it (its keep-out: 50 m below 30 m), and a kangaroo
    500 m away: the pass enters the koala's keep-out where the horizontal
    distance first falls below 50 m, at east -sqrt(50^2 - 20^2) = -45.8 m."""
    t = np.arange(0.0, 40.0 + 1e-9, 0.5)
    track = Trajectory(time_s=t, north_m=np.zeros_like(t), east_m=-100.0 + 5.0 * t, down_m=np.full_like(t, -10.0),
                       source="test", stats=LogStats(format="test", packets=0), file="pass.tlog")
    animals = [AnimalSpec("koala-1", "koala", north_m=20.0, east_m=0.0),
               AnimalSpec("roo-1", "eastern_grey_kangaroo", north_m=500.0, east_m=0.0)]
    exposure = compute_exposure(track, animals, load_species())
    return ReplayResult(track, None, exposure, None, "", None, {})


def test_the_replay_map_has_metre_axes_a_scale_bar_a_north_arrow_and_names(passed_koala):
    # When the replay is drawn
    canvas = draw_replay(passed_koala)

    # Then it has metre axes, a scale bar and a north arrow, and each animal is named with its species
    assert canvas._axes is not None
    assert sorted(type(f).__name__ for f in canvas._furniture) == ["NorthArrow", "ScaleBar"]
    assert [lb.text for lb in canvas._labels] == ["koala-1 (koala)", "roo-1 (eastern_grey_kangaroo)"]

    # And every kind of mark drawn has its legend entry, the rings and the disturbance marker included
    assert canvas.legend_labels == ["flown track", "start", "end", "alert radius (disturbed)", "animal",
                                    "closest approach", "disturbance: where the drone entered",
                                    "alert radius (not disturbed)"]


def test_the_disturbance_is_marked_where_the_drone_entered_the_keep_out(passed_koala):
    # When the replay is drawn
    canvas = draw_replay(passed_koala)
    img = canvas.image()
    ox, oy = canvas._origin

    # Then the marker's colour is at the first sample inside the koala's keep-out (t = 11 s: east -45 m)
    (event,) = passed_koala.exposure.animals[0].events
    assert event.start_s == 11.0
    x, y = canvas.world_px(0.0, -45.0)
    assert img.getpixel((round(x + ox), round(y + oy))) == render.DISTURBANCE
