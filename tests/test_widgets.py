"""The chapter 3 explorer: a static frame where widgets cannot run, live widgets where they can."""

import numpy as np
import pytest

from mingle import scenario_of
from mingle.widgets import Explorer, explorer, use_widgets


def test_static_explorer_shows_one_frame(monkeypatch):
    ex = explorer(layout="open", n_agents=2, static=True)
    assert ex.widget is None
    frame = ex.frame()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
    assert frame.shape[0] > 100 and frame.shape[1] > 100
    shown = []
    monkeypatch.setattr("IPython.display.display", lambda obj: shown.append(obj))
    ex.show()
    image = shown[0]
    assert image.format == "png" and image.data[:8] == b"\x89PNG\r\n\x1a\n"
    assert "still" in shown[1].data


def test_static_is_chosen_when_asked_or_in_fast_mode(monkeypatch):
    monkeypatch.delenv("MINGLE_FAST", raising=False)
    monkeypatch.setenv("MINGLE_STATIC", "1")
    assert not use_widgets()
    assert explorer(layout="open", n_agents=1).widget is None
    monkeypatch.delenv("MINGLE_STATIC")
    monkeypatch.setenv("MINGLE_FAST", "1")
    assert not use_widgets()


def test_step_and_reset_buttons_drive_the_world():
    widgets = pytest.importorskip("ipywidgets")
    ex = explorer(layout="doors", n_agents=2, seed=3, static=False)
    assert isinstance(ex.widget, widgets.Widget)
    start = ex.controls["image"].value
    assert start[:4] == b"\x89PNG" and ex.time == 0.0
    ex.controls["step"].click()
    assert ex.time == pytest.approx(0.1 * ex.steps_per_click)
    assert ex.controls["image"].value != start and "t = 0.5 s" in ex.controls["status"].value
    ex.controls["reset"].click()
    assert ex.time == 0.0 and ex.controls["image"].value == start  # same seed, same start


def test_controls_rebuild_the_world():
    pytest.importorskip("ipywidgets")
    ex = explorer(layout="doors", n_agents=2, static=False)
    ex.controls["n_agents"].value = 3
    assert scenario_of(ex.env).n == 3
    ex.controls["layout"].value = "corridor"
    assert scenario_of(ex.env).layout.name == "corridor"
    ex.controls["lidar_noise_std"].value = 0.02
    assert scenario_of(ex.env).lidar.noise_std == pytest.approx(0.02)
    ex.controls["door_period"].value = (3.0, 4.0)
    assert ex.settings["door_period"] == (3.0, 4.0)


def test_a_bad_setting_is_reported_and_the_world_kept():
    pytest.importorskip("ipywidgets")
    ex = explorer(layout="open", n_agents=1, static=False)
    before = ex.env
    ex._changed("n_agents", 500)  # more robots than the arena holds
    assert ex.env is before and ex.settings["n_agents"] == 1
    status = ex.controls["status"].value
    assert status.startswith("not changed: n_agents must be") and "got 500" in status


def test_steps_per_click_must_be_positive():
    with pytest.raises(ValueError, match="steps_per_click"):
        Explorer(steps_per_click=0)
