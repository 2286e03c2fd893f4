"""The C++ teleoperation loop (examples/cpp/teleop.cpp, built with CMake by
scripts/test.sh) gives the joint trajectory of `vfc run` on the same scenario."""

import os

import numpy as np
import pytest

import vfc


def test_the_cpp_loop_moves_the_arm_as_vfc_run_does(root):
    path = os.environ.get("VFC_CPP_TELEOP")
    if not path:
        pytest.skip("scripts/test.sh builds the C++ example and sets VFC_CPP_TELEOP")
    rows = [line.split() for line in open(root / path)]
    out = vfc.run(root / "examples/teleop_plane/scenario.toml")
    assert [int(r[0]) for r in rows] == list(range(0, 4000, 500)) + [3999]
    for r in rows:
        k, q = int(r[0]), np.array([float(x) for x in r[1:]])
        np.testing.assert_allclose(q, out["q"][k], rtol=0, atol=1e-12, err_msg=f"cycle {k}")
    assert np.ptp(out["q"][:, 0]) > 0.1, "the arm did move"
