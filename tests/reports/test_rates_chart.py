"""The sweep's rates chart: a bar per (family, config) sized by its rate, in the config's colour."""

from PIL import Image

from companion.reports.rates_chart import BAR_PX, CONFIG_COLOURS, LABEL_PX, PANEL_PX, Panel, Rate, rates_chart


def test_each_bar_is_as_long_as_its_rate_in_its_configs_colour(tmp_path):
    # Given ours completing 100 % and classic 50 % of one family
    panel = Panel("completion", [Rate("charging", "ours", 1.0, 0.6, 1.0), Rate("charging", "classic", 0.5, 0.2, 0.8)])

    # When charted
    image = Image.open(rates_chart([panel], tmp_path / "rates.png", title="2 flights")).convert("RGB")

    # Then the ours bar spans the whole axis and classic's stops at half of it
    top = 16 + 36
    ours_y, classic_y = top + BAR_PX // 2 - 3, top + BAR_PX + BAR_PX // 2 - 3
    assert image.getpixel((LABEL_PX + int(0.9 * PANEL_PX), ours_y)) == CONFIG_COLOURS["ours"]
    assert image.getpixel((LABEL_PX + int(0.4 * PANEL_PX), classic_y)) == CONFIG_COLOURS["classic"]
    assert image.getpixel((LABEL_PX + int(0.6 * PANEL_PX), classic_y)) != CONFIG_COLOURS["classic"]
