"""Pictures of trees in map coordinates count their ticks from a round origin."""

from __future__ import annotations

from orchard.report.style import local_origin, metres_axis, new_figure


def test_far_axes_count_from_a_round_origin_named_in_the_label() -> None:
    assert local_origin(-3.0, 40.0) == 0.0  # near the origin: plain metres
    assert local_origin(512_857.3, 512_881.0) == 512_800.0
    assert local_origin(-5_000.5, -4_990.0) == -5_100.0
    fig = new_figure(4, 3)
    ax = fig.add_subplot()
    ax.set_xlim(512_857.3, 512_881.0)
    metres_axis(ax.xaxis, "x", 512_857.3, 512_881.0)
    metres_axis(ax.yaxis, "y", 0.0, 3.0)
    assert ax.get_xlabel() == "x - 512,800 (m)" and ax.get_ylabel() == "y (m)"
    assert ax.xaxis.get_major_formatter()(512_865.0, 0) == "65"
