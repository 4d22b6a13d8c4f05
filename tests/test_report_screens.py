"""The report on any screen (issue 12 §3): phone, tablet and desktop widths in Chromium."""

from __future__ import annotations

import os
import re
import shutil

import pytest

from colift.cli import main

WIDTHS = (390, 800, 1400)
ARGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
]


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("report") / "report.html"
    assert main(["report", "paper", "--grid", "101", "--fps", "5", "--out", str(out)]) == 0
    return out


def _sections(text: str) -> dict[str, str]:
    return dict(re.findall(r"<section id='strategy-(\w+)'[^>]*>(.*?)</section>", text, re.S))


def test_report_structure(report):
    """Catches: no viewport meta, no summary / contents, undefined 'MVC area' and
    'mean |e|', the none section captioned 'with the dashed none curves', a missing
    MuJoCo verdict."""
    text = report.read_text()
    assert "<meta name='viewport' content='width=device-width, initial-scale=1'>" in text
    assert text.index("id='summary'") < text.index("class='toc'") < text.index("id='scenario'")
    for anchor in re.findall(r"<a href='#([\w-]+)'>", text):
        assert f"id='{anchor}'" in text, anchor
    assert "<dt>MVC area</dt>" in text and "<dt>mean |e|</dt>" in text
    secs = _sections(text)
    assert set(secs) == {"none", "optimal", "fuzzy"}
    assert "dashed none curves" not in text
    assert "against none" not in secs["none"] and "against none" in secs["optimal"]
    assert "not bounds of the common MVC" in secs["optimal"]
    assert "no internal wrench" in secs["none"]
    for name, body in secs.items():
        assert re.search(r"MuJoCo feed-forward replay: <b>(PASS|FAIL|not run)</b>", body), name
        assert f"alt='{name} admissible'" in body or f'alt="{name} admissible"' in body, name
    summary = text[text.index("id='summary'") : text.index("class='toc'")]
    assert summary.count("MuJoCo replay") == 3
    assert "Strategies on one axes" in text and 'alt="comparison compare_torque_use"' in text


def _chromium() -> str | None:
    return shutil.which("chromium") or shutil.which("chromium-browser")


def test_report_fits_every_width(report):
    """Catches: the strategies table or a figure widening the page (scrollWidth >
    innerWidth) at 390 / 800 / 1400 px, console errors, an image that does not decode,
    six-panel figures shrunk to thumbnails on a phone."""
    exe = _chromium()
    if exe is None:
        if os.environ.get("COLIFT_REQUIRE_BROWSER"):
            pytest.fail("chromium is required (COLIFT_REQUIRE_BROWSER) but not installed")
        pytest.skip("chromium not installed")
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=exe, args=ARGS)
        try:
            for width in WIDTHS:
                errors: list[str] = []
                page = browser.new_page(viewport={"width": width, "height": 900})
                page.on(
                    "console",
                    lambda m, err=errors: err.append(m.text) if m.type == "error" else None,
                )
                page.on("pageerror", lambda e, err=errors: err.append(str(e)))
                page.goto(report.as_uri())
                page.wait_for_load_state("load")
                sw, iw = page.evaluate(
                    "() => [document.documentElement.scrollWidth, window.innerWidth]"
                )
                assert sw <= iw, f"{width} px: page is {sw} px wide"
                tw, cw = page.evaluate(
                    "() => { const t = document.getElementById('strategies-table');"
                    " return [t.scrollWidth, t.parentElement.clientWidth]; }"
                )
                if width >= 800:  # the whole table in view, no sideways scrolling
                    assert tw <= cw, f"{width} px: the strategies table is {tw} px in {cw}"
                images = page.evaluate(
                    "() => Array.from(document.images).map(i => "
                    "[i.alt, i.complete, i.naturalWidth, i.getBoundingClientRect().width])"
                )
                assert len(images) >= 3 * 5 + 4 + 1
                bad = [a for a, done, nw, _ in images if not (done and nw > 0)]
                assert bad == [], f"{width} px: not decoded: {bad}"
                # one torque figure per robot; at >= 1200 px the strategies are tabs, so
                # only the open tab's figures are laid out (the others have width 0)
                torques = [w for a, _, _, w in images if " torques " in a and w > 0]
                # six-panel figures keep a readable width (scrolling in their own box)
                assert torques and min(torques) >= 600, (width, torques)
                _layout_of_figures(page, width)
                assert errors == [], f"{width} px: {errors}"
                page.close()
        finally:
            browser.close()


def _layout_of_figures(page, width: int) -> None:
    """Catches (issue 23 §10): a figure shown below 70 % of its size (a 12-panel torque
    figure at 32 % on a tablet), 1× PNGs, no picture of the cell at the top, the
    strategies in one long column on a wide screen (or hidden on a narrow one)."""
    figs = page.evaluate(
        "() => Array.from(document.querySelectorAll('.fig img[width]')).map(i => "
        "[i.alt, i.getBoundingClientRect().width, +i.getAttribute('width'), i.naturalWidth,"
        " i.parentElement.scrollWidth > i.parentElement.clientWidth])"
    )
    shown = [f for f in figs if f[1] > 0]
    assert shown, width
    for alt, w, css, natural, scrolls in shown:
        if alt == "the cell":  # a picture without text shrinks to the page
            assert w <= width, (width, w)
            continue
        assert w >= 0.7 * css - 1, (width, alt, w, css)
        if alt != "the cell":
            assert abs(natural - 2 * css) <= 2, (width, alt, natural, css)  # 2× PNG
        if w < css - 1 and width < 800:
            assert scrolls or w >= css - 1, (width, alt)
    assert page.evaluate("() => document.querySelector('figure').id") == "cell"
    visible = page.evaluate(
        "() => Array.from(document.querySelectorAll('section.tab'))"
        ".filter(s => getComputedStyle(s).display !== 'none').length"
    )
    tabs = page.evaluate(
        "() => Array.from(document.querySelectorAll('.tabs>label'))"
        ".filter(l => getComputedStyle(l).display !== 'none').length"
    )
    if width >= 1200:
        assert (visible, tabs) == (1, 3), width
        page.click("label[for='tab-optimal']")
        assert (
            page.evaluate(
                "() => getComputedStyle(document.getElementById('strategy-optimal')).display"
            )
            == "block"
        )
        assert (
            page.evaluate(
                "() => getComputedStyle(document.getElementById('strategy-none')).display"
            )
            == "none"
        )
    else:
        assert (visible, tabs) == (3, 0), width
