"""Bad spatial input through the CLI: exit 2, one line naming the robot and the field,
no output file (issue: spatial integration, "Bad input")."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from colift.cli import main

DEMO = (Path(__file__).parent / "data" / "ur5-demo.toml").read_text()
LEFT_Q = "q_init = [-0.16, -1.25, 2.07, -2.40, -1.57, -1.23]"


def _variant(old: str, new: str, count: int = 1) -> str:
    assert old in DEMO, old
    return DEMO.replace(old, new, count)


PANDA_7 = _variant(
    'model = "ur5"\ntool_frame = "tool0"',
    'model = "panda"\ntool_frame = "panda_hand_tcp"',
)

CASES = {
    "missing urdf": (
        _variant('model = "ur5"', 'urdf = "no/such/arm.urdf"'),
        r"robots\['left'\]\.urdf: URDF file .*arm\.urdf' does not exist",
    ),
    "unparsable urdf": (
        _variant('model = "ur5"', 'urdf = "broken.urdf"'),
        r"robots\['left'\]\.urdf: URDF .*broken\.urdf' does not parse",
    ),
    "unknown model": (
        _variant('model = "ur5"', 'model = "ur7"'),
        r"robots\['left'\]\.model: unknown model 'ur7'; known models: panda, ur10, ur3, ur5",
    ),
    "unknown tool frame": (
        _variant('tool_frame = "tool0"', 'tool_frame = "tool9"'),
        r"robots\['left'\]\.tool_frame: unknown frame 'tool9'; frames: .*wrist_3_link",
    ),
    "wrong number of free joints": (
        PANDA_7,
        r"robots\['left'\]\.locked_joints: 9 free joints .* expected exactly 6",
    ),
    "q_init wrong length": (
        _variant(LEFT_Q, "q_init = [0.0, -1.2, 2.0]"),
        r"robots\['left'\]\.q_init: expected 6 values",
    ),
    "q_init outside limits": (
        _variant(LEFT_Q, "q_init = [-0.16, -1.25, 3.5, -2.40, -1.57, -1.23]"),
        r"robots\['left'\]\.q_init: elbow_joint = 3\.5 is outside its limits",
    ),
    "unknown locked joint": (
        _variant(LEFT_Q, LEFT_Q + "\nlocked_joints = { knee = 0.0 }"),
        r"robots\['left'\]\.locked_joints: unknown joint 'knee'; joints: shoulder_pan_joint",
    ),
    "torque limits wrong length": (
        _variant(LEFT_Q, LEFT_Q + "\ntorque_limits = [1.0, 2.0]"),
        r"robots\['left'\]\.torque_limits: expected 6 numbers",
    ),
    "velocity limits not positive": (
        _variant(LEFT_Q, LEFT_Q + "\nvelocity_limits = [1.0, 2.0, 3.0, 1.0, 1.0, 0.0]"),
        r"robots\['left'\]\.velocity_limits: must be positive",
    ),
    "base xyz wrong length": (
        _variant("base = { xyz = [0.12, -0.62, 0.0]", "base = { xyz = [0.12, -0.62]"),
        r"robots\['left'\]\.base\.xyz: expected 3 numbers",
    ),
    "grasp rpy wrong length": (
        _variant(
            "grasp = { xyz = [0.0, -0.35, 0.002], rpy = [3.141592653589793, 0.0, 0.0] }",
            "grasp = { xyz = [0.0, -0.35, 0.002], rpy = [3.14, 0.0] }",
        ),
        r"robots\['left'\]\.grasp\.rpy: expected 3 numbers",
    ),
    "nan in base": (
        _variant("base = { xyz = [0.12, -0.62, 0.0]", "base = { xyz = [0.12, nan, 0.0]"),
        r"robots\['left'\]\.base\.xyz: must be finite",
    ),
    "nan in q_init": (
        _variant(LEFT_Q, "q_init = [-0.16, nan, 2.07, -2.40, -1.57, -1.23]"),
        r"robots\['left'\]\.q_init: must be finite",
    ),
    "nan in friction": (
        _variant(LEFT_Q, LEFT_Q + "\nfriction = [0.0, 0.0, nan, 0.0, 0.0, 0.0]"),
        r"robots\['left'\]\.friction: must be finite",
    ),
    "unknown robot field": (
        _variant(LEFT_Q, LEFT_Q + "\nelbow = 1"),
        r"robots\[0\]\.elbow: unknown field",
    ),
    "mixing planar and spatial": (
        DEMO.split("[[robots]]")[0]
        + "[[robots]]"
        + DEMO.split("[[robots]]")[1]
        + """[[robots]]
name = "planar"
base = [0.0, 0.0]
link_lengths = [1.0, 1.0, 0.2]
link_masses = [1.0, 1.0, 1.0]
torque_limits = [100.0, 100.0, 100.0]
grasp = [0.3, 0.0]
grasp_angle = 0.0
elbow = 1
""",
        r"robots\[1\]: a planar robot, but robots\[0\] is spatial: mixing planar .* and "
        r"spatial .* robots",
    ),
}


@pytest.mark.parametrize("case", list(CASES))
def test_bad_spatial_input_is_one_line(case, tmp_path, capsys):
    text, pattern = CASES[case]
    (tmp_path / "broken.urdf").write_text("<robot name='x'><link name='a'></robot>")
    scen = tmp_path / "bad.toml"
    scen.write_text(text)
    out = tmp_path / "out.json"
    code = main(["plan", str(scen), "--grid", "11", "-o", str(out)])
    err = capsys.readouterr().err
    assert code == 2, err
    assert "Traceback" not in err
    lines = err.strip().splitlines()
    assert len(lines) == 1, lines
    assert re.search(pattern, lines[0]), lines[0]
    assert not out.exists()
