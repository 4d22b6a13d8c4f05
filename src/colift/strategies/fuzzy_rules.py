"""The four rule tables of the paper's Fig. 8, transcribed exactly, in one place.

Rows are the first input and columns the second, both ordered NB NS ZE PS PB. The
axis names are the paper's: the static rules have rows "pseude velocity" (the MVC
difference ``e``) and columns "difference of position" (``P1y − P2y``); the
velocity rules have rows "change of error" (``de/ds``) and columns "ERROR" (``e``).
"""

from __future__ import annotations

from .fuzzy_engine import RuleTable

__all__ = [
    "FIG8",
    "TABLES",
    "VERTICAL",
    "ZETA1_STATIC",
    "ZETA1_VELOCITY",
    "ZETA2_STATIC",
    "ZETA2_VELOCITY",
    "ZETA7_STATIC",
    "ZETA7_VELOCITY",
    "ZETA8_STATIC",
    "ZETA8_VELOCITY",
]


def _t(text: str) -> tuple[tuple[str, ...], ...]:
    return tuple(tuple(line.split(":")[1].split()) for line in text.strip().splitlines())


ZETA1_STATIC = RuleTable(
    name="zeta1_static",
    row_input="pseudo velocity e",
    col_input="difference of position",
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
    name="zeta1_velocity",
    row_input="change of error de/ds",
    col_input="error e",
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
    name="zeta7_static",
    row_input="pseudo velocity e",
    col_input="difference of position",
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
    name="zeta7_velocity",
    row_input="change of error de/ds",
    col_input="error e",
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

# -- colift's "vertical" variant: NOT the paper's -----------------------------------------
# The paper gives tables for ζ1 and ζ7 only. These drive the vertical grasp forces
# ζ2 = f1y and ζ8 = f2y instead, as an opposed pair (ζ8 is ζ2 with every term negated),
# in the direction that lowers e on the three embedded scenarios: for e > 0 (left robot
# faster) ζ2 < 0 and ζ8 > 0. Static rule: the output follows e alone (the altitude
# difference does not change it); velocity rule: the usual diagonal PD table, output
# term = clip(index(de/ds) + index(e)), negated for ζ2.

_NEG = {"NB": "PB", "NS": "PS", "ZE": "ZE", "PS": "NS", "PB": "NB"}

ZETA2_STATIC = RuleTable(
    name="zeta2_static",
    row_input="pseudo velocity e",
    col_input="difference of position",
    output="zeta2",
    table=_t("""
        NB: PB PB PB PB PB
        NS: PS PS PS PS PS
        ZE: ZE ZE ZE ZE ZE
        PS: NS NS NS NS NS
        PB: NB NB NB NB NB
    """),
)

ZETA2_VELOCITY = RuleTable(
    name="zeta2_velocity",
    row_input="change of error de/ds",
    col_input="error e",
    output="delta zeta2",
    table=_t("""
        NB: PB PB PB PS ZE
        NS: PB PB PS ZE NS
        ZE: PB PS ZE NS NB
        PS: PS ZE NS NB NB
        PB: ZE NS NB NB NB
    """),
)


def _negated(t: RuleTable, name: str, output: str) -> RuleTable:
    return RuleTable(
        name=name,
        row_input=t.row_input,
        col_input=t.col_input,
        output=output,
        table=tuple(tuple(_NEG[c] for c in row) for row in t.table),
    )


ZETA8_STATIC = _negated(ZETA2_STATIC, "zeta8_static", "zeta8")
ZETA8_VELOCITY = _negated(ZETA2_VELOCITY, "zeta8_velocity", "delta zeta8")

#: the variant's tables, keyed by name
VERTICAL = {t.name: t for t in (ZETA2_STATIC, ZETA2_VELOCITY, ZETA8_STATIC, ZETA8_VELOCITY)}

#: (static, velocity) rule of each ζ element that has tables, in the paper's numbering
TABLES = {
    1: (ZETA1_STATIC, ZETA1_VELOCITY),
    7: (ZETA7_STATIC, ZETA7_VELOCITY),
    2: (ZETA2_STATIC, ZETA2_VELOCITY),
    8: (ZETA8_STATIC, ZETA8_VELOCITY),
}
