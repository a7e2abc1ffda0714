"""The sweep's flight-time chart: a dot per flight at its time, in its config's colour, filled when it completed."""

from PIL import Image

from companion.reports.rates_chart import CONFIG_COLOURS
from companion.reports.times_chart import AXIS_PX, LABEL_PX, STRIP_PX, FlightTime, times_chart

TOP = 16 + 36


def test_each_flight_is_a_dot_at_its_time_on_a_shared_axis(tmp_path):
    # Given ours completing in 250 s and 400 s, and classic not completing in 1000 s, on one family
    times = [FlightTime("charging", "ours", 250.0, True), FlightTime("charging", "ours", 400.0, True),
             FlightTime("charging", "classic", 1000.0, False)]

    # When charted (the axis ends at 1000 s)
    image = Image.open(times_chart(times, tmp_path / "times.png")).convert("RGB")

    # Then ours' dots sit at 25 % and 40 % of the axis on its strip, filled
    ours_y, classic_y = TOP + STRIP_PX // 2, TOP + STRIP_PX + STRIP_PX // 2
    assert image.getpixel((LABEL_PX + AXIS_PX // 4, ours_y)) == CONFIG_COLOURS["ours"]
    assert image.getpixel((LABEL_PX + int(0.4 * AXIS_PX), ours_y)) == CONFIG_COLOURS["ours"]
    # And classic's flight that did not complete is a ring at the axis end: hollow in the middle
    assert image.getpixel((LABEL_PX + AXIS_PX + 3, classic_y)) == CONFIG_COLOURS["classic"]
    assert image.getpixel((LABEL_PX + AXIS_PX, classic_y)) != CONFIG_COLOURS["classic"]
