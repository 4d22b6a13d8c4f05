"""Hardening (#24): deep nesting, and messages that mislead or overflow."""

from __future__ import annotations

import pytest

from colift.cli import main


def _one_line(capsys) -> str:
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    return err[0]


@pytest.mark.parametrize(
    "text",
    ["[" * 200000, "a = " + "[" * 100000 + "]" * 100000 + "\n"],
    ids=["tables", "arrays"],
)
def test_a_deeply_nested_toml_is_one_line(tmp_path, capsys, text):
    f = tmp_path / "deep.toml"
    f.write_text(text)
    assert main(["plan", str(f), "-o", str(tmp_path / "r.json")]) == 2
    line = _one_line(capsys)
    assert "deep.toml" in line and ("nested too deeply" in line or "not valid TOML" in line)
    assert not (tmp_path / "r.json").exists()


def test_any_recursion_error_is_one_line(monkeypatch, capsys):
    from colift.cli import scenario as verb

    def boom(args):
        raise RecursionError("maximum recursion depth exceeded")

    monkeypatch.setattr(verb, "run", boom)
    assert main(["scenario", "show", "paper"]) == 2
    assert "nested too deeply" in _one_line(capsys)


def test_a_utf8_bom_is_accepted(tmp_path, capsys):
    from colift import load_scenario
    from colift.scenario import scenario_to_toml

    f = tmp_path / "bom.toml"
    f.write_bytes(b"\xef\xbb\xbf" + scenario_to_toml(load_scenario("paper")).encode())
    assert load_scenario(f).robots == load_scenario("paper").robots
