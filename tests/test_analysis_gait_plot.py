"""The gait figure: what it draws is read back from the matplotlib objects and compared with the inputs.

Footprints: one bar per stance phase that ends inside the window, right foot on the upper row. Joint panels: the
human mean ± sd in black, the model's mean ± sd in the run's colour, labelled with its stride count.
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import pytest
from matplotlib.collections import PolyCollection
from matplotlib.colors import same_color

from embody.analysis import gait

DT = 0.125  # exact in binary, so bar ends compare exactly
# Stance runs as (first step, step after the last), 40 steps = 5 s; the default 2 s window starts at 3 s.
RIGHT = [(0, 6), (10, 16), (20, 24), (30, 37)]  # (20, 24) ends exactly at 3 s: outside the window
LEFT = [(5, 11), (22, 26), (34, 40)]  # (22, 26) straddles the window's start
PCT = np.linspace(0.0, 100.0, 101)


def _contacts(n: int = 40) -> np.ndarray:
    c = np.zeros((n, 2), dtype=bool)
    for col, runs in enumerate((RIGHT, LEFT)):
        for a, b in runs:
            c[a:b, col] = True
    return c


def _profile(offset: float, n: int = 5) -> gait.JointProfile:
    mean = offset + 10.0 * np.sin(2 * np.pi * PCT / 100.0)
    return gait.JointProfile(mean, 1.0 + PCT / 50.0, n)


def _bars(ax) -> list[tuple[float, float, float, float]]:
    """(x0, width, y0, height) of every footprint bar."""
    out = []
    for coll in ax.collections:
        for path in coll.get_paths():
            v = path.vertices
            out.append((v[:, 0].min(), np.ptp(v[:, 0]), v[:, 1].min(), np.ptp(v[:, 1])))
    return sorted(out)


def _band(ax, colour) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper edge of the filled band drawn in ``colour``, on the 0–100 % grid."""
    (coll,) = [
        c for c in ax.collections if isinstance(c, PolyCollection) and same_color(c.get_facecolor()[0][:3], colour)
    ]
    v = coll.get_paths()[0].vertices
    lo = np.array([v[np.isclose(v[:, 0], x), 1].min() for x in PCT])
    hi = np.array([v[np.isclose(v[:, 0], x), 1].max() for x in PCT])
    return lo, hi


def _line(ax, label: str):
    (line,) = [ln for ln in ax.lines if ln.get_label() == label]
    return line


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def test_footprints_are_the_stance_phases_inside_the_window() -> None:
    fig = gait.plot_gait(_contacts(), DT, {}, colour="tab:purple")  # not matplotlib's first default colour
    (ax,) = fig.axes  # no profiles and no human curves: the footprint panel alone
    assert ax.get_xlim() == (3.0, 5.0) and ax.get_title() == "footprints" and ax.get_xlabel() == "time (s)"
    assert ax.get_yticks().size == 0
    bars = _bars(ax)
    # Upper row (centre 1): right foot; lower row (centre 0): left foot.
    right = [(x0, w) for x0, w, y0, h in bars if np.isclose(y0 + h / 2, 1.0)]
    left = [(x0, w) for x0, w, y0, h in bars if np.isclose(y0 + h / 2, 0.0)]
    assert right == [(30 * DT, 7 * DT)]
    assert left == [(22 * DT, 4 * DT), (34 * DT, 6 * DT)]
    assert len(bars) == 3
    lo, hi = ax.get_ylim()
    for _, _, y0, h in bars:  # rows do not overlap and stay inside the axes
        assert 0.0 < h < 1.0 and lo < y0 and y0 + h < hi
    assert lo + hi == pytest.approx(1.0)  # the same margin below the L row as above the R row
    assert all(same_color(c.get_facecolor()[0][:3], "tab:purple") for c in ax.collections)
    labels = {t.get_text(): t.get_position() for t in ax.texts}
    assert labels == {"R ": (3.0, 1), "L ": (3.0, 0)}
    # Drawn, each label ends at the window's left edge, level with its row.
    fig.canvas.draw()
    box = ax.get_window_extent()
    for t in ax.texts:
        ext = t.get_window_extent()
        row_y = ax.transData.transform(t.get_position())[1]
        assert ext.x1 == pytest.approx(box.x0, abs=1.0) and (ext.y0 + ext.y1) / 2 == pytest.approx(row_y, abs=1.0)


def test_window_and_default_colour() -> None:
    fig = gait.plot_gait(_contacts(), DT, {}, window_s=4.0)
    ax = fig.axes[0]
    assert ax.get_xlim() == (1.0, 5.0)
    right = [(x0, w) for x0, w, y0, h in _bars(ax) if np.isclose(y0 + h / 2, 1.0)]
    assert right == [(10 * DT, 6 * DT), (20 * DT, 4 * DT), (30 * DT, 7 * DT)]
    short = gait.plot_gait(_contacts(12), DT, {})  # 1.5 s: shorter than the window, drawn from 0
    assert short.axes[0].get_xlim() == (0.0, 1.5)
    assert len(_bars(short.axes[0])) == 3
    assert short._suptitle.get_text() == ""


def test_joint_panels_draw_the_model_and_the_human_curves() -> None:
    profiles = {"hip": _profile(5.0, n=4), "knee": _profile(30.0, n=4)}
    human = {"hip": (np.linspace(-10, 20, 101), np.full(101, 2.0)), "ankle": (np.zeros(101), np.ones(101))}
    fig = gait.plot_gait(_contacts(), DT, profiles, human, colour="tab:green", title="passive (seed0)")
    assert fig._suptitle.get_text() == "passive (seed0)"
    foot, hip, knee = fig.axes  # one panel per profile; the human-only ankle is not drawn
    assert foot.get_position().width > hip.get_position().width == pytest.approx(knee.get_position().width)
    for ax, name in ((hip, "hip"), (knee, "knee")):
        assert ax.get_xlabel() == "gait cycle (%)" and ax.get_ylabel() == f"{name} (deg)"
        assert ax.get_xlim() == (0.0, 100.0)
        model = _line(ax, "model (4 strides)")
        assert same_color(model.get_color(), "tab:green")
        np.testing.assert_array_equal(model.get_xdata(), PCT)
        np.testing.assert_array_equal(model.get_ydata(), profiles[name].mean_deg)
        lo, hi = _band(ax, "tab:green")
        np.testing.assert_allclose(lo, profiles[name].mean_deg - profiles[name].sd_deg)
        np.testing.assert_allclose(hi, profiles[name].mean_deg + profiles[name].sd_deg)
    ref = _line(hip, "human")
    assert same_color(ref.get_color(), "black")
    np.testing.assert_array_equal(ref.get_xdata(), PCT)
    np.testing.assert_array_equal(ref.get_ydata(), human["hip"][0])
    lo, hi = _band(hip, "black")
    np.testing.assert_allclose(lo, human["hip"][0] - 2.0)
    np.testing.assert_allclose(hi, human["hip"][0] + 2.0)
    assert [t.get_text() for t in hip.get_legend().get_texts()] == ["human", "model (4 strides)"]
    assert [t.get_text() for t in hip.texts] == []
    # The knee has no human curve: said in the panel, and no black line or band.
    assert [t.get_text() for t in knee.get_legend().get_texts()] == ["model (4 strides)"]
    assert [t.get_text() for t in knee.texts] == ["no human reference"]
    assert (
        knee.texts[0].get_position() == pytest.approx((0.5, 0.04)) and knee.texts[0].get_transform() == knee.transAxes
    )
    assert len(knee.lines) == 1 and len(knee.collections) == 1
    fig.canvas.draw()
    note, box = knee.texts[0].get_window_extent(), knee.get_window_extent()
    assert (note.x0 + note.x1) / 2 == pytest.approx((box.x0 + box.x1) / 2, abs=1.0)  # centred in the panel
    label_size = knee.yaxis.label.get_fontsize()
    assert knee.texts[0].get_fontsize() < label_size  # notes and legends in smaller type than the axis labels
    assert all(t.get_fontsize() < label_size for ax in (hip, knee) for t in ax.get_legend().get_texts())
    for ax in (hip, knee):
        for coll in ax.collections:  # the bands are translucent, so the mean lines show through
            assert 0.0 < coll.get_alpha() < 0.5


def test_without_model_profiles_the_human_curves_are_drawn_alone() -> None:
    human = {"hip": (np.linspace(0, 30, 101), np.ones(101)), "knee": (np.linspace(60, 0, 101), np.ones(101))}
    fig = gait.plot_gait(_contacts(), DT, {}, human)
    assert [ax.get_ylabel() for ax in fig.axes[1:]] == ["hip (deg)", "knee (deg)"]
    for ax, name in zip(fig.axes[1:], ("hip", "knee"), strict=True):
        assert [ln.get_label() for ln in ax.lines] == ["human"]
        np.testing.assert_array_equal(ax.lines[0].get_ydata(), human[name][0])
        assert len(ax.texts) == 0 and [t.get_text() for t in ax.get_legend().get_texts()] == ["human"]


def test_figure_width_grows_with_the_panels() -> None:
    one = gait.plot_gait(_contacts(), DT, {"hip": _profile(0.0)}).get_size_inches()
    three = gait.plot_gait(_contacts(), DT, {k: _profile(0.0) for k in ("hip", "knee", "ankle")}).get_size_inches()
    assert one[1] == three[1] and one[0] < three[0]
    assert three[0] / 4 == pytest.approx(one[0] / 2)  # the same width per panel
