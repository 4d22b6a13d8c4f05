"""The README and the pages of ``docs/``: the example runs, links resolve, the README is short."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
DOCS = ROOT / "docs"
PYTHON_API = DOCS / "python-api.md"
PAGES = [README, *sorted(DOCS.glob("*.md"))]

# The README opens with exactly these two commands; `.ci/run` runs the second.
COMMANDS = (
    "```bash\n"
    "python3 -m venv .venv && .venv/bin/pip install -q -e . && .venv/bin/colift plan paper\n"
    "```\n",
    "```bash\n"
    "python3 -m venv .venv && .venv/bin/pip install -q -e '.[test]' && .venv/bin/python -m pytest\n"
    "```\n",
)


def test_python_api_example_runs(tmp_path, monkeypatch, capsys):
    text = PYTHON_API.read_text(encoding="utf-8")
    code = re.search(r"```python\n(.*?)```", text, re.S)
    assert code is not None
    monkeypatch.chdir(tmp_path)
    exec(compile(code.group(1), str(PYTHON_API), "exec"), {"__name__": "readme"})
    out = capsys.readouterr().out.splitlines()
    assert out[0].startswith("ok 0.47")  # T_optimal on paper (0.4773 s at 1001 points)
    assert out[-1].startswith("True")  # the MuJoCo verdict passed
    assert (tmp_path / "paper-optimal.json").is_file()


def test_readme_is_short_and_starts_with_the_two_commands():
    text = README.read_text(encoding="utf-8")
    assert len(text) < 8000, f"README.md has {len(text)} characters"
    assert text.startswith("# colift\n\n" + COMMANDS[0] + "\n" + COMMANDS[1])
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8")
    assert COMMANDS[1].splitlines()[1] in ci


def _slug(heading: str) -> str:
    """GitHub's anchor for a Markdown heading."""
    h = heading.strip().lower().replace("`", "")
    h = re.sub(r"[^\w\- ]", "", h)
    return h.replace(" ", "-")


def _anchors(page: Path) -> set[str]:
    text = re.sub(r"```.*?```", "", page.read_text(encoding="utf-8"), flags=re.S)
    return {_slug(m) for m in re.findall(r"^#{1,6} (.+)$", text, re.M)}


def _links(page: Path) -> list[str]:
    text = re.sub(r"```.*?```", "", page.read_text(encoding="utf-8"), flags=re.S)
    text = re.sub(r"`[^`\n]*`", "", text)  # inline code is not a link
    return re.findall(r"\]\(([^)\s]+)\)", text)


@pytest.mark.parametrize("page", PAGES, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_relative_link_points_to_an_existing_file(page):
    links = [u for u in _links(page) if not re.match(r"[a-z][a-z0-9+.-]*:", u)]
    assert links, f"{page.name} has no relative links"
    for url in links:
        path, _, anchor = url.partition("#")
        target = (page.parent / path).resolve() if path else page
        assert target.is_relative_to(ROOT), f"{page.name}: {url} leaves the repository"
        assert target.is_file(), f"{page.name}: {url} -> {target} does not exist"
        if anchor and target.suffix == ".md":
            assert anchor in _anchors(target), f"{page.name}: no heading #{anchor} in {target.name}"


def test_docs_pages_are_linked_from_the_readme():
    linked = {(README.parent / u.partition("#")[0]).resolve() for u in _links(README)}
    for page in DOCS.glob("*.md"):
        assert page.resolve() in linked, f"docs/{page.name} is not linked from README.md"


def test_cli_md_lists_every_embedded_scenario():
    """Issue 24 §9: docs/cli.md named 4 of the 9 embedded scenarios."""
    from colift.scenario import embedded_names

    text = (DOCS / "cli.md").read_text(encoding="utf-8")
    m = re.search(r"`SCENARIO` is an embedded name \(([^)]*)\)", text)
    assert m is not None, "docs/cli.md no longer says which names SCENARIO takes"
    listed = re.findall(r"`([^`]+)`", m.group(1))
    assert sorted(listed) == embedded_names()


def test_cli_md_export_layout_is_the_exported_one():
    """Issue 24 §9: the export section described the planar layout only (3 panel
    columns, (robots, M, 3)); the names and shapes it gives now are the code's."""
    from colift import load_scenario
    from colift.output.export import panel_columns

    text = " ".join((DOCS / "cli.md").read_text(encoding="utf-8").split())
    for name, width in (("paper", 3), ("ur5-pair", 6)):
        sc = load_scenario(name)
        cols = ", ".join(f"`{c}`" for c in panel_columns(sc))
        assert cols in text, cols
        assert sc.index.w == width and f"{width} (`" in text
        joints = [sc.index.labels[sl] for sl in sc.index.joint_slices]
        assert f"`{joints[0][0]}`" in text  # the prefixed name, as the export writes it
        for rob, names in zip(sc.robots, joints, strict=True):
            assert all(j.startswith(f"{rob.name}.") for j in names)
