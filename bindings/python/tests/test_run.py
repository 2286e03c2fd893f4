"""vfc.run: a scenario simulated, its summary and its log as arrays."""

import numpy as np
import pytest

import vfc


def test_the_teleoperation_example_runs_and_stays_on_the_table(root):
    out = vfc.run(root / "examples/teleop_plane/scenario.toml")
    s = out["summary"]
    assert s["cycles"] == s["optimal"] == 4000
    n = len(out["joint_names"])
    assert out["q"].shape == (4000, n) and out["tip"].shape == (4000, 3)
    assert out["t"][1] - out["t"][0] == pytest.approx(0.002)
    assert out["tip"][:, 2].min() >= 0.10 - 1e-6
    assert "table" in out["room_columns"]
    assert out["rooms"].shape == (4000, len(out["room_columns"]))
    assert set(out["status"]) == {"optimal"}


def test_a_broken_scenario_is_an_exception(root, tmp_path):
    with pytest.raises(vfc.VfcError, match="cannot read"):
        vfc.run(tmp_path / "missing.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("rate = -1\n")
    with pytest.raises(vfc.VfcError):
        vfc.run(bad)
