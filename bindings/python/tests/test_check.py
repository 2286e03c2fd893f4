"""vfc.check: diagnostics with codes, places and help, rendered as the CLI does."""

import vfc


def test_a_clean_file_has_no_diagnostics(root):
    assert vfc.check(str(root / "fixtures/vf/teleop.vf")) == []


def test_text_with_mistakes_gives_every_diagnostic_with_its_place():
    text = "uses frame tip;\nconstraint floor {\n    plane tip normal (0, 0, 1) through (0, 0, 0)\n}\n"
    (d,) = vfc.check(text)
    assert d.code == "E0001"
    assert d.severity == "error"
    assert (d.file, d.line) == ("<string>", 3), "after the clause that lacks it"
    assert "E0001" in str(d) and "<string>:3" in str(d)

    text = "constraint floor { plane hand normal (0, 0, 1) through (0, 0, 0); }\n"
    (d,) = vfc.check(text)
    assert d.code == "E0101" and "hand" in d.message
    assert d.labels[0][1:3] == (1, 26)
    assert d.help


def test_a_urdf_robot_checks_the_joint_names(root):
    text = "constraint limits { joint_limits [panda_joint1, panda_joint9] absolute; }\n"
    robot = root / "fixtures/robots/panda.urdf"
    codes = [d.code for d in vfc.check(text, robot=str(robot))]
    assert codes == ["E0107"]
    assert vfc.check(text.replace("9", "7"), robot=str(robot)) == []


def test_a_missing_file_is_a_diagnostic_not_an_exception(root):
    (d,) = vfc.check(str(root / "no/such/file.vf"))
    assert d.code == "E0002"
