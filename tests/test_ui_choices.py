"""The headings and comm range drop-downs speak the CLI's words and build the same SimConfig."""

from __future__ import annotations

from golden import scenes

from cslam_game.config import SimConfig
from cslam_game.ui.panel import COMM_RANGES, HEADINGS


def test_comm_range_none_means_unlimited_and_numbers_are_ranges():
    app = scenes.headless_app(SimConfig(map="map1", robots=3))
    try:
        assert app.panel.value("comm_range") == "unlimited" and "unlimited" in COMM_RANGES
        app.panel.set_value("comm_range", "6")
        assert app.panel.build(app.config).comm_range == 6
        app.panel.set_value("comm_range", "unlimited")
        assert app.panel.build(app.config).comm_range is None
        app.panel.set_value("headings", "random")
        assert app.panel.build(app.config).headings == "random" and HEADINGS == ["north", "random"]
    finally:
        app.close()


def test_a_cli_range_not_in_the_list_is_shown_and_kept():
    app = scenes.headless_app(SimConfig(map="map1", robots=3, comm_range=7))
    try:
        assert app.panel.value("comm_range") == "7"
        assert app.panel.build(app.config).comm_range == 7
        app.restart(app.config.replace(comm_range=None))
        assert app.panel.value("comm_range") == "unlimited"
    finally:
        app.close()
