"""Figures, animation and the HTML report, checked as a person would see them."""

from __future__ import annotations

import io
import json
import os
import shutil
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from colift import load_scenario, plan
from colift.cli import main
from colift.output.plot import figures_for
from colift.results.document import result_to_dict
from colift.strategies import strategy_names


@pytest.fixture(scope="module")
def docs():
    sc = load_scenario("paper").with_grid(201)
    return {name: result_to_dict(plan(sc, name)) for name in strategy_names()}


@pytest.mark.parametrize("strategy", ["none", "optimal", "fuzzy"])
def test_every_axis_has_labels_with_units(docs, strategy):
    import matplotlib.pyplot as plt

    figs = figures_for(docs[strategy])
    expected = {"mvc", "phase", "admissible", "torques", "velocities", "wrenches"}
    if strategy == "fuzzy":
        expected |= {"fuzzy", "fuzzy_sets", "fuzzy_rules"}
    assert set(figs) == expected
    for stem, fig in figs.items():
        for ax in fig.axes:
            if stem == "fuzzy_rules":  # term grids: labels are the paper's axis names
                assert ax.get_xlabel() and ax.get_ylabel()
                continue
            assert "[" in ax.get_xlabel() and "]" in ax.get_xlabel(), (stem, ax.get_xlabel())
            assert "[" in ax.get_ylabel() and "]" in ax.get_ylabel(), (stem, ax.get_ylabel())
        plt.close(fig)


def test_optimal_mvc_figure_shows_the_none_reference(docs):
    import matplotlib.pyplot as plt

    fig = figures_for(docs["optimal"])["mvc"]
    labels = [line.get_label() for line in fig.axes[0].get_lines()]
    assert "common MVC (none)" in labels
    plt.close(fig)


def test_cli_plot_writes_png_and_svg(tmp_path, docs):
    src = tmp_path / "fuzzy.json"
    src.write_text(json.dumps(docs["fuzzy"]))
    out = tmp_path / "figs"
    assert main(["plot", str(src), "--out", str(out)]) == 0
    for stem in (
        "mvc",
        "phase",
        "admissible",
        "torques",
        "wrenches",
        "fuzzy",
        "fuzzy_sets",
        "fuzzy_rules",
    ):
        png = Image.open(out / f"{stem}.png")
        assert png.size[0] > 400 and png.size[1] > 200
        assert (out / f"{stem}.svg").read_text().lstrip().startswith("<?xml")


def test_cli_bad_output_paths_fail_before_any_work(tmp_path, docs, capsys, monkeypatch):
    import colift.output.animate
    import colift.output.report

    def must_not_run(*args, **kwargs):
        raise AssertionError("rendered before the output path was checked")

    monkeypatch.setattr(colift.output.animate, "animation_gif", must_not_run)
    monkeypatch.setattr(colift.output.report, "build_report", must_not_run)
    src = tmp_path / "none.json"
    src.write_text(json.dumps(docs["none"]))
    blocker = tmp_path / "file"
    blocker.write_text("x")
    missing = tmp_path / "no" / "x"
    assert main(["plot", str(src), "--out", str(blocker / "sub")]) == 2
    assert main(["animate", str(src), "--out", str(missing)]) == 2
    assert main(["report", "paper", "--out", str(missing)]) == 2
    assert main(["report", "paper", "--out", str(tmp_path)]) == 2  # a directory
    assert main(["plot", str(tmp_path / "missing.json"), "--out", str(tmp_path)]) == 2
    assert main(["tradeoff", "paper", "--output", str(missing)]) == 2
    assert main(["compare", "paper", "--output", str(missing)]) == 2
    assert main(["simulate", str(src), "--output", str(missing)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 8 and all(line.startswith("colift: error:") for line in err), err
    assert sum("does not exist" in line for line in err) == 5
    assert set(tmp_path.iterdir()) == {src, blocker}  # nothing half-written


def test_cli_animate_real_time(tmp_path, docs):
    src = tmp_path / "opt.json"
    src.write_text(json.dumps(docs["optimal"]))
    gif = tmp_path / "motion.gif"
    assert main(["animate", str(src), "--out", str(gif), "--fps", "10", "--slow", "1"]) == 0
    im = Image.open(gif)
    T = docs["optimal"]["traversal_time"]
    d = 0.1  # 10 fps: 100 ms frames, each 100 ms of plan
    n_all = len(np.arange(0.0, T + 0.5 + 1e-12, d))
    n_motion = int(np.count_nonzero(np.arange(0.0, T + 0.5 + 1e-12, d) < T))
    # the clock stops at T: the hold frames are identical and the GIF merges them
    assert im.n_frames == n_motion + 1
    assert im.info.get("duration") == pytest.approx(1000 * d, abs=0.5)
    total = 0
    for k in range(im.n_frames):
        im.seek(k)
        total += im.info["duration"]
    assert total == pytest.approx(1000 * d * n_all, abs=1)
    assert main(["animate", str(src), "--out", str(gif), "--fps", "0"]) == 2
    # 12 fps would need 8.33/100 s frames, which a GIF cannot store: refused (issue 9)
    assert main(["animate", str(src), "--out", str(gif), "--fps", "12"]) == 2


def _chromium() -> str | None:
    return shutil.which("chromium") or shutil.which("chromium-browser")


def test_report_in_headless_chromium(tmp_path):
    exe = _chromium()
    if exe is None:
        if os.environ.get("COLIFT_REQUIRE_BROWSER"):
            pytest.fail("chromium is required (COLIFT_REQUIRE_BROWSER) but not installed")
        pytest.skip("chromium not installed (.ci/run installs it)")
    from playwright.sync_api import sync_playwright

    out = tmp_path / "report.html"
    assert main(["report", "paper", "--grid", "201", "--fps", "10", "--out", str(out)]) == 0
    text = out.read_text()
    assert 'src="http' not in text and "src='http" not in text  # self-contained
    for needle in ("Strategies compared", "Trade-off", "Strategy fuzzy", "Resolved scenario"):
        assert needle in text
    errors: list[str] = []
    with sync_playwright() as p:
        browser = p.chromium.launch(
            executable_path=exe,
            args=[
                "--no-sandbox",
                "--disable-gpu",
                "--disable-background-networking",
                "--disable-component-update",
                "--disable-sync",
                "--no-first-run",
            ],
        )
        page = browser.new_page(viewport={"width": 1280, "height": 900})
        page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
        page.on("pageerror", lambda e: errors.append(str(e)))
        page.goto(out.as_uri())
        page.wait_for_load_state("load")
        images = page.evaluate(
            "() => Array.from(document.images).map(i => [i.alt, i.complete, i.naturalWidth])"
        )
        shot = Path(os.environ.get("COLIFT_SCREENSHOT_DIR", tmp_path)) / "report.png"
        page.screenshot(path=str(shot), full_page=True)
        browser.close()
    assert errors == []
    # figures of three strategies, their animations, the trade-off curve
    assert len(images) >= 4 * 3 + 3 + 3 + 1
    assert all(done and width > 0 for _, done, width in images), images
    alts = [a for a, _, _ in images]
    assert "trade-off curve" in alts and "fuzzy animation" in alts
    assert Image.open(io.BytesIO(shot.read_bytes())).size[0] == 1280


def test_core_does_not_import_matplotlib():
    import subprocess
    import sys

    code = (
        "import sys, colift, colift.planning.plan, colift.planning.analysis, "
        "colift.output.simulate, colift.cli, colift.results.document; "
        "colift.plan(colift.load_scenario('paper').with_grid(51)); "
        "print('matplotlib' in sys.modules)"
    )
    out = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        check=True,
        env={**os.environ, "MPLBACKEND": "Agg"},
    )
    assert out.stdout.strip() == "False"
