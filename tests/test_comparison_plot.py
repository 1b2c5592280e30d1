"""plot_comparison draws each arm's interval: the t-interval over seeds, or, for an arm of one
seed, the Wilson interval of its episodes (and says so in the panel's title)."""

import numpy as np
import pytest

import mingle


def vertical_segments(ax) -> list[tuple[float, float]]:
    out = []
    for collection in ax.collections:
        for segment in getattr(collection, "get_segments", lambda: [])():
            (x0, y0), (x1, y1) = segment
            if np.isclose(x0, x1):
                out.append((min(y0, y1), max(y0, y1)))
    return out


@pytest.mark.parametrize(("name", "interval"), [("time_to_competence", "t"), ("doors4_control", "wilson")])
def test_the_error_bars_are_the_files_intervals(name, interval):
    results = mingle.judging.benchmark_results(name)
    fig = mingle.judging.plot_comparison(results)
    ax = fig.axes[0]  # success rate
    drawn = vertical_segments(ax)
    for arm in results["arms"].values():
        for actions in ("sampled", "mode"):
            row = arm["summary"][actions]["success_rate"]
            low, high = row["t_interval"] if interval == "t" else (row["pooled"]["low"], row["pooled"]["high"])
            assert any(np.allclose(seg, (low, high)) for seg in drawn), (actions, low, high)
    assert ("Wilson" in ax.get_title()) == (interval == "wilson")


def test_the_learning_curves_come_from_the_seeds_records_when_no_runs_are_given():
    results = mingle.judging.benchmark_results("time_to_competence")
    assert len(mingle.judging.plot_comparison(results).axes) == 2  # this file keeps no curves
    expected = {}
    for i, arm in enumerate(results["arms"].values()):
        for k, record in enumerate(arm["seeds"]):
            curve = {"frames": [1e5 * (j + 1) for j in range(3)], "success_rate": [0.1 * i, 0.2 + 0.01 * k, 0.5]}
            record["curve"] = curve
            expected[(i, k)] = curve
    ax = mingle.judging.plot_comparison(results).axes[2]
    drawn = [(list(line.get_xdata()), list(line.get_ydata())) for line in ax.get_lines()]
    assert drawn == [(c["frames"], c["success_rate"]) for c in expected.values()]
    assert "training batches" in ax.get_title()


def test_a_pilot_of_many_arms_gets_one_full_width_panel_per_metric():
    # learning_per_frame holds more arms than fit side by side: each metric gets its own row,
    # each tick one line naming arm and way of acting, and the title counts the arms
    results = mingle.judging.benchmark_results("learning_per_frame")
    arms = list(results["arms"])
    assert len(arms) > mingle.judging.plots.MANY_ARMS
    fig = mingle.judging.plot_comparison(results)
    success, collision_free = fig.axes[:2]
    assert success.get_position().width == pytest.approx(collision_free.get_position().width)
    assert success.get_position().y0 > collision_free.get_position().y1  # stacked, not side by side
    labels = [t.get_text() for t in success.get_xticklabels()]
    assert labels[:2] == [f"{arms[0]} · sampled", f"{arms[0]} · mode"] and len(labels) == 2 * len(arms)
    assert fig.texts[0].get_text().startswith(f"{len(arms)} arms:")


def test_three_arms_with_long_names_are_stacked_and_counted_not_squeezed():
    results = mingle.judging.benchmark_results("learning_per_frame_confirmation")
    arms = list(results["arms"])
    assert len(arms) <= mingle.judging.plots.MANY_ARMS and max(map(len, arms)) > 20
    fig = mingle.judging.plot_comparison(results)
    success, collision_free = fig.axes[:2]
    assert success.get_position().y0 > collision_free.get_position().y1
    assert fig.texts[0].get_text().startswith(f"{len(arms)} arms:")
    short = mingle.judging.plot_comparison(mingle.judging.benchmark_results("time_to_competence"))
    left, right = short.axes[:2]
    assert left.get_position().x1 < right.get_position().x0  # short names still side by side
