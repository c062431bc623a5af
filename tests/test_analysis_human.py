"""Human reference tables: the packaged ones, a user's, and what is missing."""

import numpy as np
import pytest

from embody.analysis import human


def test_running_has_three_joints_walking_only_ankle():
    running, walking = human.builtin_reference("running"), human.builtin_reference("walking")
    assert running.missing() == []
    assert walking.missing() == ["hip", "knee"]
    # First data row of human_running_fukuchi2017.csv: hip 24.003 ± 5.053, ankle 3.891 ± 6.506.
    assert running.curves["hip"][0][0] == pytest.approx(24.003)
    assert running.curves["ankle"][1][0] == pytest.approx(6.506)
    assert walking.curves["ankle"][0].shape == (101,)


def test_user_reference_replaces_joints(tmp_path):
    path = tmp_path / "mine.csv"
    rows = "\n".join(f"{p},{p / 10:.1f},1.0" for p in range(0, 101, 10))
    path.write_text("# my lab, walking at 1.5 m/s\ncycle_pct,hip_mean,hip_std\n" + rows + "\n")
    ref = human.builtin_reference("walking").merged_with(human.load_reference(path))
    assert ref.missing() == ["knee"]
    np.testing.assert_allclose(ref.curves["hip"][0], np.linspace(0, 10, 101))
    assert ref.sources["hip"] == str(path)
    assert "fukuchi2018" in ref.sources["ankle"]


def test_malformed_reference_is_an_error(tmp_path):
    path = tmp_path / "bad.csv"
    path.write_text("pct,hip\n0,1\n")
    with pytest.raises(ValueError, match="cycle_pct"):
        human.load_reference(path)
