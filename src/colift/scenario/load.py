"""Scenarios by name or file: :func:`load_scenario` accepts the name of a scenario
shipped inside the package (``"paper"``, :func:`embedded_names`) or a TOML file."""

from __future__ import annotations

import tomllib
from importlib import resources
from pathlib import Path

from ..errors import ScenarioError
from .model import Scenario
from .parse import scenario_from_dict

__all__ = ["EMBEDDED", "embedded_names", "load_scenario"]

#: the package that holds the embedded scenarios
EMBEDDED = "colift.scenarios"


def embedded_names() -> list[str]:
    """Names of the scenarios shipped inside the package."""
    root = resources.files(EMBEDDED)
    return sorted(p.name[:-5] for p in root.iterdir() if p.name.endswith(".toml"))


def load_scenario(source: str | Path) -> Scenario:
    """Load an embedded scenario by name (``"paper"``) or a TOML file by path (its
    stem names it unless it gives a ``name``; relative files in it are read from its
    directory)."""
    text: str
    src = str(source)
    base_dir: Path | None = None
    if not src.endswith(".toml") and src in embedded_names():
        text = resources.files(EMBEDDED).joinpath(f"{src}.toml").read_text(encoding="utf-8")
        default_name = src
    else:
        p = Path(src)
        try:
            text = p.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as exc:
            hint = f" (embedded scenarios: {', '.join(embedded_names())})"
            raise ScenarioError("scenario", f"cannot read {src!r}: {exc}{hint}") from None
        default_name = p.stem
        base_dir = p.resolve().parent
    # a UTF-8 byte order mark (some Windows editors write one) is not TOML: drop it
    text = text.removeprefix("\ufeff")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError("scenario", f"{src!r} is not valid TOML: {exc}") from None
    except RecursionError:
        raise ScenarioError("scenario", f"{src!r} is nested too deeply for a scenario") from None
    return scenario_from_dict(data, default_name=default_name, base_dir=base_dir)
