"""The four rule tables of the paper's Fig. 8, transcribed exactly, in one place.

Rows are the first input and columns the second, both ordered NB NS ZE PS PB. The
axis names are the paper's: the static rules have rows "pseude velocity" (the MVC
difference ``e``) and columns "difference of position" (``P1y − P2y``); the
velocity rules have rows "change of error" (``de/ds``) and columns "ERROR" (``e``).
"""

from __future__ import annotations

from .fuzzy import RuleTable

__all__ = ["FIG8", "ZETA1_STATIC", "ZETA1_VELOCITY", "ZETA7_STATIC", "ZETA7_VELOCITY"]


def _t(text: str) -> tuple[tuple[str, ...], ...]:
    return tuple(tuple(line.split(":")[1].split()) for line in text.strip().splitlines())


ZETA1_STATIC = RuleTable(
    name="zeta1_static", row_input="pseudo velocity e", col_input="difference of position",
    output="zeta1",
    table=_t("""
        NB: NB NS NS NB NB
        NS: NS NS NS NS NS
        ZE: ZE ZE ZE ZE ZE
        PS: PS PS NS PS PB
        PB: PB PB NS PB PB
    """),
)

ZETA1_VELOCITY = RuleTable(
    name="zeta1_velocity", row_input="change of error de/ds", col_input="error e",
    output="delta zeta1",
    table=_t("""
        NB: NB NS NS NB ZE
        NS: NS NS NS ZE NS
        ZE: ZE ZE ZE ZE ZE
        PS: PS ZE NS PS PS
        PB: ZE PB NS PB PB
    """),
)

ZETA7_STATIC = RuleTable(
    name="zeta7_static", row_input="pseudo velocity e", col_input="difference of position",
    output="zeta7",
    table=_t("""
        NB: PS PS NS PS PB
        NS: PB PB NS PB PS
        ZE: ZE ZE ZE ZE ZE
        PS: NB NS NS NB NS
        PB: NS NS NS NS NB
    """),
)

ZETA7_VELOCITY = RuleTable(
    name="zeta7_velocity", row_input="change of error de/ds", col_input="error e",
    output="delta zeta7",
    table=_t("""
        NB: NB NS NS NB ZE
        NS: NS NS NS ZE NS
        ZE: ZE ZE ZE ZE ZE
        PS: PS ZE NS PS PB
        PB: ZE PB NS PB PB
    """),
)

#: every table of Fig. 8, keyed by name
FIG8 = {t.name: t for t in (ZETA1_STATIC, ZETA1_VELOCITY, ZETA7_STATIC, ZETA7_VELOCITY)}
