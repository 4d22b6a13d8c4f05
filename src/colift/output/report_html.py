"""The report's HTML pieces: its style sheet, figures as 2× PNG that keep at least
:data:`MIN_SCALE` of their size (scrolling sideways in their own box on a narrow
screen), and the strategies as tabs on a wide screen."""

from __future__ import annotations

import base64
import html
from typing import Any

__all__ = ["CSS", "DPI", "MIN_SCALE", "figure_html", "img_html", "strategy_tabs"]

#: the figures' resolution: twice the 110 dpi at which they are laid out (sharp on
#: high-density screens)
DPI = 220
#: the layout resolution: one CSS pixel per 1/110 inch of the figure
CSS_DPI = 110
#: a figure never shrinks below this share of its size: below it, it scrolls
MIN_SCALE = 0.7
#: from this viewport width on, the strategies are tabs side by side
TABS_FROM = 1200

CSS = f"""
*{{box-sizing:border-box}}
body{{font-family:system-ui,-apple-system,'Segoe UI',sans-serif;max-width:1300px;margin:2em auto;
padding:0 1em;color:#222;line-height:1.45;overflow-wrap:anywhere}}
h1{{margin-bottom:.2em}} h2{{border-bottom:2px solid #ddd;padding-bottom:.2em;margin-top:2em}}
.scroll{{overflow-x:auto;max-width:100%}}
table{{border-collapse:collapse;margin:1em 0;font-size:.95em}}
th,td{{border:1px solid #ccc;padding:.3em .7em;text-align:right;overflow-wrap:normal}}
th{{background:#f3f3f3}} td:first-child,th:first-child{{text-align:left}}
img{{max-width:100%;height:auto;border:1px solid #eee;margin:.5em 0}}
.note{{background:#fff8e1;border-left:4px solid #f0b400;padding:.6em 1em;margin:1em 0}}
.bad{{background:#fdecea;border-left-color:#d62728}}
.good{{background:#e8f5e9;border-left-color:#2ca02c}}
.finding{{background:#eef4fb;border-left:4px solid #3182bd;padding:.6em 1em;margin:1em 0}}
pre{{background:#f7f7f7;padding:1em;overflow-x:auto;font-size:.85em;overflow-wrap:normal}}
figure{{margin:1em 0}} figcaption{{color:#555;font-size:.9em}}
.fig{{overflow-x:auto;max-width:100%}}
dl.defs dt{{font-weight:600;margin-top:.4em}} dl.defs dd{{margin-left:1.2em}}
nav.toc ul{{columns:2;padding-left:1.2em}}
.tabs>input,.tabs>label{{display:none}}
.view3d{{margin:1em 0}}
@media (max-width:1000px){{table{{font-size:.76em}} th,td{{padding:.25em .3em}}}}
@media (max-width:640px){{body{{margin:1em auto;font-size:15px}} nav.toc ul{{columns:1}}}}
@media (min-width:{TABS_FROM}px){{
.tabs>label{{display:inline-block;padding:.45em 1.2em;margin:0 .2em -2px 0;border:2px solid #ddd;
border-bottom:none;border-radius:6px 6px 0 0;cursor:pointer;background:#f3f3f3;font-weight:600}}
.tabs>section.tab{{display:none;border-top:2px solid #ddd}}
.tabs>section.tab>h2{{border-bottom:none;margin-top:.6em}}
}}
"""


def img_html(
    data: bytes,
    mime: str,
    alt: str,
    size: tuple[float, float] | None = None,
    min_scale: float = MIN_SCALE,
) -> str:
    """An ``<img>`` of ``data``; with ``size`` (CSS px) it keeps that width at most and
    ``min_scale`` of it at least (a picture without text may shrink freely: 0)."""
    b64 = base64.b64encode(data).decode("ascii")
    attrs = ""
    if size is not None:
        w, h = size
        attrs = f" width='{w:.0f}' height='{h:.0f}'"
        if min_scale > 0:
            attrs += f" style='min-width:{min_scale * w:.0f}px'"
    return f'<img src="data:{mime};base64,{b64}" alt="{html.escape(alt)}"{attrs}>'


def _png2x(fig: Any) -> tuple[bytes, tuple[float, float]]:
    """The figure as PNG at :data:`DPI` and its layout size in CSS px (then closed).

    Drawn once on its own canvas and read from the pixel buffer: ``savefig`` would lay a
    constrained figure out in a first drawing pass, encode a full-colour PNG and have it
    decoded again here; the pixels are the same (``benchmarks/bench_report.py``)."""
    import io

    import matplotlib.pyplot as plt
    import numpy as np
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from PIL import Image

    w, h = fig.get_size_inches()
    canvas = fig.canvas if isinstance(fig.canvas, FigureCanvasAgg) else FigureCanvasAgg(fig)
    fig.set_dpi(DPI)
    canvas.draw()
    rgb = Image.fromarray(np.asarray(canvas.buffer_rgba())[..., :3].copy())
    plt.close(fig)
    # a figure has few colours: a 256-colour palette (no dithering) keeps every line and
    # letter as drawn and the file at 34–37 % of its size (benchmarks/bench_views.py)
    out = io.BytesIO()
    rgb.quantize(colors=256, method=Image.Quantize.FASTOCTREE, dither=Image.Dither.NONE).save(
        out, format="PNG"
    )
    return out.getvalue(), (float(w) * CSS_DPI, float(h) * CSS_DPI)


def figure_html(fig: Any, alt: str, caption: str) -> str:
    """A matplotlib figure as a captioned 2× PNG in its own sideways-scrolling box."""
    data, size = _png2x(fig)
    return (
        f"<figure><div class='fig'>{img_html(data, 'image/png', alt, size)}</div>"
        f"<figcaption>{html.escape(caption)}</figcaption></figure>"
    )


def strategy_tabs(sections: dict[str, str]) -> str:
    """The strategies' sections, one below the other on a narrow screen, as tabs from
    :data:`TABS_FROM` px on (the first one open)."""
    radios = "".join(
        f"<input type='radio' name='strategy-tab' id='tab-{n}'{' checked' if k == 0 else ''}>"
        f"<label for='tab-{n}'>{html.escape(n)}</label>"
        for k, n in enumerate(sections)
    )
    rules = "".join(
        f".tabs>#tab-{n}:checked~#strategy-{n}{{display:block}}"
        f".tabs>#tab-{n}:checked+label{{background:#fff;border-color:#3182bd}}"
        for n in sections
    )
    return (
        f"<style>@media (min-width:{TABS_FROM}px){{{rules}}}</style>"
        f"<div class='tabs' id='strategy-tabs'>{radios}{''.join(sections.values())}</div>"
    )
