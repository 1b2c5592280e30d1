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
    results = mingle.benchmark_results(name)
    fig = mingle.plot_comparison(results)
    ax = fig.axes[0]  # success rate
    drawn = vertical_segments(ax)
    for arm in results["arms"].values():
        for actions in ("sampled", "mode"):
            row = arm["summary"][actions]["success_rate"]
            low, high = row["t_interval"] if interval == "t" else (row["pooled"]["low"], row["pooled"]["high"])
            assert any(np.allclose(seg, (low, high)) for seg in drawn), (actions, low, high)
    assert ("Wilson" in ax.get_title()) == (interval == "wilson")
