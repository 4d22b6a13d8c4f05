"""A broken URDF is refused in one line (issue 24 §3): urdfdom drops a malformed element
with C++ lines on stderr and plans the link massless; colift reads those lines, keeps
them off the terminal and validates the loaded model (masses, inertias, limits)."""

from __future__ import annotations

import re
import tomllib
from importlib import resources

import pytest

from colift.cli import main
from colift.robots.spatial.robot import model_path


def _urdf(tmp_path, old: str, new: str) -> str:
    text = model_path("ur5").read_text()
    assert old in text
    p = tmp_path / "broken.urdf"
    p.write_text(text.replace(old, new, 1))
    return str(p)


def _scenario(tmp_path, urdf: str) -> str:
    text = resources.files("colift.scenarios").joinpath("ur5-pair.toml").read_text()
    text = re.sub(r'model = "ur5"', f"urdf = {urdf!r}".replace("'", '"'), text)
    assert "urdf =" in text
    tomllib.loads(text)
    p = tmp_path / "cell.toml"
    p.write_text(text)
    return str(p)


@pytest.mark.parametrize(
    ("old", "new", "says"),
    [
        ('<mass value="8.393"', '<mass value="nan"', "mass [nan] is not a float"),
        ('<mass value="8.393"', '<mass value="-3"', "has mass -3.0"),
        ('ixx="0.22689067591"', 'ixx="-5"', "not positive semi-definite"),
    ],
)
def test_a_broken_urdf_is_one_line_and_no_parser_output(tmp_path, capfd, old, new, says) -> None:
    sc = _scenario(tmp_path, _urdf(tmp_path, old, new))
    assert main(["plan", sc, "--grid", "21"]) == 2
    out, err = capfd.readouterr()
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1, err
    assert says in lines[0] and "urdf" in lines[0]
