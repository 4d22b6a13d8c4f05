"""The report of a spatial cell (issue 11, figures "in the report too"): two UR5s."""

from __future__ import annotations

import base64
import io
import re

import pytest
from PIL import Image

from colift.cli import main


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("report") / "report.html"
    assert main(["report", "ur5-pair", "--grid", "51", "--fps", "5", "--out", str(out)]) == 0
    return out.read_text()


def _images(text: str) -> dict[str, Image.Image]:
    pat = r'<img[^>]*src="data:image/(?:png|gif);base64,([^"]+)"[^>]*alt="([^"]+)"'
    return {alt: Image.open(io.BytesIO(base64.b64decode(b))) for b, alt in re.findall(pat, text)}


def test_spatial_report_has_every_strategy_and_the_cell(report):
    """Catches: a strategy section missing, the scenario table without the URDF arms,
    the planar gravity axis, a missing MuJoCo verdict."""
    secs = dict(re.findall(r"<section id='strategy-(\w+)'[^>]*>(.*?)</section>", report, re.S))
    assert set(secs) == {"none", "optimal", "fuzzy"}
    for name, body in secs.items():
        assert re.search(r"MuJoCo feed-forward replay: <b>(PASS|FAIL)</b>", body), name
    assert report.count("ur5, tool frame tool0") == 2
    assert "(0, 0, −9.81) m/s²" in report


def test_spatial_report_figures_show_six_joints_and_six_components(report):
    """Catches: torque figures with three joint panels (as planar), wrench figures with
    three components, a still or missing 3-D animation, an image that does not decode."""
    imgs = _images(report)
    for name in ("none", "optimal", "fuzzy"):
        wr, an = imgs[f"{name} wrenches"], imgs[f"{name} animation"]
        for robot in ("left", "right"):  # one figure per robot: two rows of three joints
            tq = imgs[f"{name} torques {robot}"]
            assert 1.3 < tq.size[0] / tq.size[1] < 2.2, tq.size  # three joints: 3.0
        assert wr.size[1] / wr.size[0] > 1.0, wr.size  # six components stacked
        assert an.format == "GIF" and an.n_frames >= 2
    for alt, im in imgs.items():
        im.load()  # decodes
        assert im.size[0] > 100 and im.size[1] > 100, alt
