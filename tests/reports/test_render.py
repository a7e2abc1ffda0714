"""The PNG canvas: north up, layers in place, vectors clipped, legend and title."""

import numpy as np
import pytest
from PIL import Image

from companion.core.grid import GridSpec
from companion.reports import map_furniture, map_labels, render

GRID = GridSpec(0.0, 0.0, 1.0, rows=4, cols=6)
PX = 10


def map_pixel(img, canvas, row, col):
    """Colour at the centre of cell (row, col) in the finished image."""
    x, y = canvas.cell_center_px(row, col)
    ox, oy = canvas._origin
    return img.getpixel((int(x + ox), int(y + oy)))


def test_row_0_is_drawn_at_the_bottom_north_up():
    canvas = render.Canvas(GRID, PX, grid_lines=False)
    mask = np.zeros(GRID.shape, dtype=bool)
    mask[0, 0] = True                        # south-west
    mask[3, 5] = True                        # north-east
    canvas.fill(mask, render.OBSTACLE)
    img = canvas.image()
    assert map_pixel(img, canvas, 0, 0) == render.OBSTACLE
    assert map_pixel(img, canvas, 3, 5) == render.OBSTACLE
    assert map_pixel(img, canvas, 3, 0) == render.FREE
    _, y_south = canvas.cell_center_px(0, 0)
    _, y_north = canvas.cell_center_px(3, 0)
    assert y_south > y_north                 # image y grows downwards


def test_later_layers_paint_over_earlier_ones():
    canvas = render.Canvas(GRID, PX, grid_lines=False)
    everything = np.ones(GRID.shape, dtype=bool)
    one = np.zeros(GRID.shape, dtype=bool)
    one[1, 1] = True
    canvas.fill(everything, render.INFLATED).fill(one, render.OBSTACLE)
    img = canvas.image()
    assert map_pixel(img, canvas, 1, 1) == render.OBSTACLE
    assert map_pixel(img, canvas, 2, 2) == render.INFLATED


def test_cost_shading_is_proportional():
    canvas = render.Canvas(GRID, PX, grid_lines=False)
    values = np.zeros(GRID.shape)
    values[0, 0], values[0, 1] = 1.0, 0.5
    canvas.shade(values, (0, 0, 0))
    img = canvas.image()
    assert map_pixel(img, canvas, 0, 0) == (0, 0, 0)
    assert map_pixel(img, canvas, 0, 1) == (128, 128, 128)
    assert map_pixel(img, canvas, 0, 2) == render.FREE


def test_path_is_drawn_through_cell_centres():
    canvas = render.Canvas(GRID, PX, grid_lines=False)
    canvas.path([(1, 0), (1, 5)], render.PATH, width=3)
    img = canvas.image()
    assert map_pixel(img, canvas, 1, 3) == render.PATH
    assert map_pixel(img, canvas, 2, 3) == render.FREE


def test_world_metres_map_to_the_same_pixels_as_cells():
    grid = GridSpec(100.0, 50.0, 2.0, rows=5, cols=5)
    canvas = render.Canvas(grid, PX)
    north, east = grid.cell_to_world(3, 1)
    assert canvas.world_px(north, east) == pytest.approx(canvas.cell_center_px(3, 1))


def test_circles_are_clipped_at_the_map_edge():
    canvas = render.Canvas(GRID, PX, grid_lines=False)
    canvas.circle_m(2.0, 3.0, 50.0, render.CIRCLE, width=3)   # far bigger than the map
    img = canvas.image()
    arr = np.asarray(img)
    assert not (arr == render.CIRCLE).all(axis=2).any()       # nothing drawn outside the map


def test_legend_and_title_add_space_and_text():
    bare = render.Canvas(GRID, PX).image()
    titled = render.Canvas(GRID, PX, title="n = 1").legend("obstacle", render.OBSTACLE).image()
    assert titled.height > bare.height and titled.width == bare.width


def test_mask_of_the_wrong_shape_is_rejected():
    with pytest.raises(ValueError):
        render.Canvas(GRID, PX).fill(np.zeros((2, 2), dtype=bool), render.OBSTACLE)


def test_save_writes_a_png_and_makes_the_directory(tmp_path):
    canvas = render.Canvas(GRID, PX, title="t")
    canvas.marker((0, 0), render.START, text="S", label="start").waypoints([(0, 0), (3, 5)])
    out = canvas.save(tmp_path / "sub" / "x.png")
    with Image.open(out) as img:
        assert img.format == "PNG" and img.size == canvas.image().size


def test_side_by_side_joins_panels():
    a = render.Canvas(GRID, PX).image()
    b = render.Canvas(GridSpec(0, 0, 1, 8, 3), PX).image()
    joined = render.side_by_side([a, b], gap_px=5)
    assert joined.width == a.width + b.width + 5 and joined.height == max(a.height, b.height)


# ---- axes, scale bar, north arrow -------------------------------------------------

WIDE = GridSpec(-50.0, -20.0, 1.0, rows=100, cols=300)     # north -50..50 m, east -20..280 m


def dark(img) -> np.ndarray:
    """[y, x] True where a pixel is clearly drawn (not white, not the faint metre grid)."""
    return (np.asarray(img).astype(int).sum(axis=2) < 3 * 180)


def margins(img, canvas):
    """Dark pixels left of the map and below it (axis tick labels live there)."""
    ox, oy = canvas._origin
    w, h = canvas.map_size_px
    d = dark(img)
    return d[oy:oy + h, :ox - 2], d[oy + h + 2:, ox:ox + w]


def test_nice_steps_are_1_2_5_times_a_power_of_ten():
    assert map_furniture.nice_step(1030.0, 8) == 200.0          # 1030 / 8 = 129 -> 200
    assert map_furniture.nice_step(14.0, 8) == 2.0
    assert map_furniture.nice_step(0.3, 8) == 0.05
    assert map_furniture.nice_floor(257.0) == 200.0 and map_furniture.nice_floor(99.0) == 50.0
    assert map_furniture.nice_floor(0.7) == 0.5 and map_furniture.nice_floor(100.0) == 100.0


def test_axes_label_metre_ticks_in_the_left_and_bottom_margins():
    bare = render.Canvas(WIDE, 2, grid_lines=False)
    with_axes = render.Canvas(WIDE, 2, grid_lines=False).axes(50.0)
    img_bare, img_axes = bare.image(), with_axes.image()
    left, below = margins(img_bare, bare)
    assert not left.any() and not below.any()               # nothing there without axes
    left, below = margins(img_axes, with_axes)
    assert left.any() and below.any()
    assert img_axes.width > img_bare.width and img_axes.height > img_bare.height
    north, east = with_axes._ticks()
    assert [n for n, _ in north] == [-50.0, 0.0, 50.0]
    assert [t for _, t in east] == ["0", "50", "100", "150", "200", "250"]


def test_tick_marks_sit_at_their_metre_positions():
    canvas = render.Canvas(WIDE, 2, grid_lines=False).axes(50.0, grid=False)
    img = canvas.image()
    ox, oy = canvas._origin
    w, h = canvas.map_size_px
    d = dark(img)
    x0, _ = canvas.world_px(0.0, 0.0)                        # east 0 m
    assert d[oy + h + 2, int(ox + x0)]                       # a tick just below the frame
    assert not d[oy + h + 2, int(ox + x0) + 10]              # and not 10 px (5 m) beside it
    _, y0 = canvas.world_px(0.0, 0.0)                        # north 0 m
    assert d[int(oy + y0), ox - 3] and not d[int(oy + y0) + 10, ox - 3]


def test_metre_grid_lines_are_drawn_under_the_data():
    canvas = render.Canvas(WIDE, 2, grid_lines=False).axes(50.0)
    canvas.path_m([(0.0, -20.0), (0.0, 280.0)], render.PATH, width=3)   # along north = 0
    img = canvas.image()
    ox, oy = canvas._origin
    x, y = canvas.world_px(25.0, 100.0)                      # on the east = 100 m line
    assert img.getpixel((int(ox + x), int(oy + y))) == render.METRE_LINE
    x, y = canvas.world_px(0.0, 100.0)                       # where the path crosses it
    assert img.getpixel((int(ox + x), int(oy + y))) == render.PATH


def test_scale_bar_is_as_long_as_its_length_in_metres():
    canvas = render.Canvas(WIDE, 2, grid_lines=False).scale_bar(50.0, corner="lower left")
    img = canvas.image()
    ox, oy = canvas._origin
    black = (np.asarray(img) == render.TEXT).all(axis=2)
    _, h = canvas.map_size_px
    rows = black[oy + h // 2: oy + h, ox + 2: ox + 150]     # the lower-left part of the map
    longest = max(_longest_run(r) for r in rows)
    assert longest == pytest.approx(50.0 * 2, abs=2)          # 50 m at 2 px/m: the bar's outline


def _longest_run(row) -> int:
    best = run = 0
    for v in row:
        run = run + 1 if v else 0
        best = max(best, run)
    return best


def test_default_scale_bar_is_a_round_length_within_a_quarter_of_the_width():
    canvas = render.Canvas(WIDE, 2).scale_bar()
    px, metres = canvas._scale_bar_px(canvas._furniture[0])
    assert metres == 50.0 and px == 100.0                     # 300 m wide: a quarter is 75 m


def test_furniture_goes_to_the_emptiest_corners():
    canvas = render.Canvas(WIDE, 2, grid_lines=False)
    everything = np.ones(WIDE.shape, dtype=bool)
    everything[:50, :150] = False                            # only the south-west quarter is empty
    canvas.fill(everything, render.INFLATED).north_arrow()
    img = canvas.image()
    ox, oy = canvas._origin
    w, h = canvas.map_size_px
    black = (np.asarray(img)[oy:oy + h, ox:ox + w] == render.TEXT).all(axis=2)
    assert black[h // 2:, : w // 2].any()                     # the arrow is in the lower left
    assert not black[: h // 2, :].any() and not black[:, w // 2:].any()


def test_two_auto_items_take_two_corners_and_bad_arguments_are_rejected():
    canvas = render.Canvas(WIDE, 2, grid_lines=False).scale_bar().north_arrow()
    img = canvas.image()
    assert img.size == render.Canvas(WIDE, 2).image().size  # furniture sits inside the map
    ox, oy = canvas._origin
    w, h = canvas.map_size_px
    black = (np.asarray(img)[oy:oy + h, ox:ox + w] == render.TEXT).all(axis=2)
    assert black[: h // 2, w // 2:].any() and black[: h // 2, : w // 2].any()   # upper right, upper left
    assert not black[h // 2:, :].any()
    with pytest.raises(ValueError):
        render.Canvas(WIDE, 2).scale_bar(corner="middle")
    with pytest.raises(ValueError):
        render.Canvas(WIDE, 2).scale_bar(-5.0)
    with pytest.raises(ValueError):
        render.Canvas(WIDE, 2).axes(float("nan"))


def test_font_px_sets_the_text_size():
    small = render.Canvas(GRID, PX, title="t").image()
    big = render.Canvas(GRID, PX, title="t", font_px=24).image()
    assert big.height > small.height


# ---- names and marks ------------------------------------------------------------

def test_names_beside_the_same_point_never_cover_each_other_the_furniture_or_leave_the_map():
    # Given three names at one point near the map's north-east corner, under a scale bar there
    canvas = render.Canvas(WIDE, 2, grid_lines=False).scale_bar(corner="upper right")
    names = ("elephant-1 (african_elephant)", "elephant-2 (african_elephant)", "calf")
    for name in names:
        canvas.label_m(25.0, 265.0, name)
    (bar,) = canvas._furniture
    size = bar.size_px(canvas._view)
    left, top = map_furniture.corner_box(canvas._view, "upper right", size)
    bar_box = (left, top, left + size[0], top + size[1])

    # When their places are worked out
    sizes = [(float(len(name) * 7), 14.0) for name in names]
    placed = map_labels.place(canvas._labels, sizes, canvas.map_size_px, [bar_box])

    # Then no two overlap, none covers the point or the bar, and all are inside the map
    boxes = [box for box, _ in placed]
    x, y = canvas.world_px(25.0, 265.0)
    point = (x - 5, y - 5, x + 5, y + 5)
    map_w, map_h = canvas.map_size_px
    for k, box in enumerate(boxes):
        assert 0 <= box[0] and 0 <= box[1] and box[2] <= map_w and box[3] <= map_h
        assert not map_labels.overlaps(box, point) and not map_labels.overlaps(box, bar_box)
        assert not any(map_labels.overlaps(box, other) for other in boxes[k + 1:])


def test_a_name_pushed_away_from_its_point_gets_a_leader_line():
    # Given a point boxed in on every side of its first ring by other things
    label = map_labels.MapLabel(100.0, 100.0, "x", (0, 0, 0), 5.0)
    first_ring = map_labels.candidate_boxes(100.0, 100.0, 20.0, 10.0, 5.0)[:8]

    # When its name is placed, Then it goes farther out, with a leader line
    ((box, leader),) = map_labels.place([label], [(20.0, 10.0)], (400, 400), first_ring)
    assert box not in first_ring and leader


def test_a_cross_marks_its_point_and_every_mark_kind_has_its_legend_entry():
    # Given a ring, a cross and a dot, each with a legend label
    canvas = render.Canvas(WIDE, 2, grid_lines=False)
    canvas.circle_m(0.0, 100.0, 20.0, render.CIRCLE, label="keep-out radius")
    canvas.cross_m(10.0, 50.0, render.DISTURBANCE, label="disturbance")
    canvas.point_m(-20.0, 0.0, render.ANIMAL, label="animal")

    # When it is drawn
    img = canvas.image()

    # Then the cross's colour is at its point, and the legend lists each mark once, in order
    x, y = canvas.world_px(10.0, 50.0)
    ox, oy = canvas._origin
    assert img.getpixel((int(x + ox), int(y + oy))) == render.DISTURBANCE
    assert canvas.legend_labels == ["keep-out radius", "disturbance", "animal"]
    assert [i.kind for i in canvas._legend.items] == ["ring", "cross", "dot"]
