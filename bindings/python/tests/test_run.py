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


def test_a_start_outside_the_box_is_recovered_and_explained(root):
    out = vfc.run(root / "examples/outside_box/scenario.toml")
    s = out["summary"]
    assert s["recovering"] > 0 and s["optimal"] + s["recovering"] == s["cycles"]
    assert s["worst_fixture"] == "box" and s["worst_unit"] == "m"
    assert s["worst_violation"] == pytest.approx(0.0535, abs=1e-3)
    (v,) = s["violations"]
    assert v["source"].endswith("outside_box.vf:16:12") and v["relaxed_cycles"] > 0
    recovering = [c for st, c in zip(out["status"], out["conflict"]) if st == "recovering"]
    assert set(recovering) == {"box"}
    assert out["tip"][-1, 0] <= 0.55 + 1e-6


def test_a_broken_scenario_is_an_exception(root, tmp_path):
    with pytest.raises(vfc.VfcError, match="cannot read"):
        vfc.run(tmp_path / "missing.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("rate = -1\n")
    with pytest.raises(vfc.VfcError):
        vfc.run(bad)
