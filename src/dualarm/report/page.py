"""One HTML page of a run (DESIGN §15): ``DIR/index.html`` with the run's tables, interactive
plots (plotly) and its GIFs, beside the PNGs in the same folder.

The page works offline: plotly's JavaScript is written once beside it as
:data:`PLOTLY_JS` (plotly's own offline bundle), and every figure's data is inlined as JSON.
Tables are plain HTML built from the run's summary dict (the data of ``summary.json``): each
number cell carries ``data-key`` (its dotted path in that dict, list indices as numbers) and
``data-fmt`` (the Python format spec that printed it), so a test can check every number
shown against the file. Nothing here simulates; the figures come from
:mod:`dualarm.report.page_figures` and :mod:`dualarm.report.page_charts`. Units are those of
the summary (SI: s, rad, N m), named in each column's label.
"""

from __future__ import annotations

import html
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from dualarm.report.export import PathLike, atomic_path, ensure_dir, write_text_atomic
from dualarm.schema import is_number

if TYPE_CHECKING:
    import plotly.graph_objects as go

__all__ = [
    "PAGE",
    "PLOTLY_JS",
    "Column",
    "Page",
    "file_uri",
    "lookup",
]

PAGE = "index.html"
PLOTLY_JS = "plotly.min.js"

_CSS = """
body { font-family: system-ui, sans-serif; margin: 1.5em auto; max-width: 1200px;
       padding: 0 1em; color: #222; }
h1 { font-size: 1.5em; } h2 { margin-top: 2em; border-bottom: 1px solid #ccc; }
table { border-collapse: collapse; margin: 0.5em 0 1.5em; font-size: 0.85em; }
caption { text-align: left; font-weight: 600; padding: 0.3em 0; }
th, td { border: 1px solid #ccc; padding: 0.25em 0.5em; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
th { background: #f2f2f2; }
.plot { width: 100%; margin-bottom: 1em; }
.note { color: #555; font-size: 0.9em; }
figure { margin: 1em 0; } figcaption { color: #555; font-size: 0.9em; }
nav a { margin-right: 1em; }
"""


@dataclass(frozen=True)
class Column:
    """A table column: ``label`` (units in brackets), the dotted ``path`` of its value in a
    row's dict, and ``fmt``: a format spec (``".5f"``, ``"+.2%"``), ``"s"`` for text, or
    ``"binding"`` for a binding constraint's dict."""

    label: str
    path: str
    fmt: str = "s"


def lookup(data: Any, path: str) -> Any:
    """The value at dotted ``path`` in nested dicts and lists (indices as numbers); a key that
    holds dots itself (a sweep's axis ``object.mass``) is matched whole. None where a part is
    missing."""
    return _lookup(data, path.split(".")) if path else data


def _lookup(node: Any, parts: list[str]) -> Any:
    if not parts or node is None:
        return node
    if isinstance(node, Mapping):
        for n in range(len(parts), 0, -1):
            key = ".".join(parts[:n])
            if key in node:
                return _lookup(node[key], parts[n:])
        return None
    if isinstance(node, Sequence) and not isinstance(node, str) and parts[0].isdigit():
        i = int(parts[0])
        return _lookup(node[i], parts[1:]) if i < len(node) else None
    return None


def binding_text(b: Mapping[str, Any]) -> str:
    """A binding constraint (its JSON dict) in a few words."""
    what = str(b.get("kind", "")).replace("_", " ")
    where = f" arm {b['arm']} joint {b['joint']}" if b.get("arm") is not None else ""
    at = f" at {float(b['time']):.3f} s" if b.get("time") is not None else ""
    return f"{what}{where}{at}"


def _cell(value: Any, col: Column, key: str) -> str:
    if value is None:
        return "<td>-</td>"
    if col.fmt == "binding":
        return f'<td data-key="{html.escape(key)}">{html.escape(binding_text(value))}</td>'
    if col.fmt == "s" or not is_number(value):
        return f"<td>{html.escape(str(value))}</td>"
    text = format(value, col.fmt)
    return (
        f'<td class="num" data-key="{html.escape(key)}" data-fmt="{html.escape(col.fmt)}">'
        f"{html.escape(text)}</td>"
    )


@dataclass
class Page:
    """A page under construction: blocks of HTML in order; :meth:`write` writes it."""

    title: str
    intro: str = ""
    blocks: list[str] = field(default_factory=list)
    plots: list[tuple[str, str]] = field(default_factory=list)
    headings: list[tuple[str, str]] = field(default_factory=list)

    def heading(self, text: str) -> None:
        anchor = f"s{len(self.headings)}"
        self.headings.append((anchor, text))
        self.blocks.append(f'<h2 id="{anchor}">{html.escape(text)}</h2>')

    def note(self, text: str) -> None:
        self.blocks.append(f'<p class="note">{html.escape(text)}</p>')

    def table(
        self,
        caption: str,
        columns: Sequence[Column],
        rows: Sequence[Mapping[str, Any]],
        keys: Sequence[str],
    ) -> None:
        """A table of ``rows`` (dicts of the summary); ``keys[i]`` is row i's dotted path in
        the summary dict (its ``data-key`` prefix)."""
        head = "".join(f"<th>{html.escape(c.label)}</th>" for c in columns)
        body = []
        for row, key in zip(rows, keys, strict=True):
            cells = (_cell(lookup(row, c.path), c, f"{key}.{c.path}".strip(".")) for c in columns)
            body.append("<tr>" + "".join(cells) + "</tr>")
        self.blocks.append(
            f"<table><caption>{html.escape(caption)}</caption><thead><tr>{head}</tr></thead>"
            f"<tbody>{''.join(body)}</tbody></table>"
        )

    def plot(self, fig: go.Figure) -> None:
        """An interactive plot; its title is the figure's layout title."""
        pid = f"plot{len(self.plots)}"
        title = fig.layout.title.text or ""
        height = int(fig.layout.height or 450)
        self.plots.append((pid, fig.to_json()))
        self.blocks.append(
            f'<div class="plot" id="{pid}" style="height:{height}px" '
            f'data-title="{html.escape(title)}"></div>'
        )

    def image(self, src: str, caption: str) -> None:
        """An image file beside the page (a GIF), by its name."""
        self.blocks.append(
            f'<figure><img src="{html.escape(src)}" alt="{html.escape(caption)}">'
            f"<figcaption>{html.escape(caption)}</figcaption></figure>"
        )

    def html(self) -> str:
        nav = " ".join(f'<a href="#{a}">{html.escape(t)}</a>' for a, t in self.headings)
        data = ",\n".join(f'["{pid}", {js}]' for pid, js in self.plots)
        data = data.replace("</", "<\\/")  # no "</script>" inside the script
        intro = f'<p class="note">{html.escape(self.intro)}</p>' if self.intro else ""
        return (
            '<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
            f"<title>{html.escape(self.title)}</title><style>{_CSS}</style>"
            f'<script defer src="{PLOTLY_JS}"></script></head><body>'
            f"<h1>{html.escape(self.title)}</h1>{intro}<nav>{nav}</nav>"
            + "\n".join(self.blocks)
            + f"<script>\nconst FIGURES = [\n{data}\n];\n{_DRAW}</script></body></html>\n"
        )

    def write(self, out_dir: PathLike) -> list[Path]:
        """Write ``index.html`` and, unless it is there already, the plotly bundle into
        ``out_dir``; each file whole or not at all. Returns both paths."""
        out = ensure_dir(out_dir)
        js = out / PLOTLY_JS
        if not _same_bundle(js):
            from plotly.offline import get_plotlyjs

            with atomic_path(js, suffix=".js") as tmp:
                tmp.write_text(get_plotlyjs(), encoding="utf-8")
        return [write_text_atomic(out / PAGE, self.html()), js]


_DRAW = """
// Plots are drawn as they come near the window (a full study has dozens); drawAll() draws
// the rest at once (printing, tests).
const PENDING = new Map(FIGURES);
function draw(id) {
  const fig = PENDING.get(id);
  if (!fig) return Promise.resolve();
  PENDING.delete(id);
  const el = document.getElementById(id);
  return Plotly.newPlot(el, fig.data, fig.layout, {responsive: true, displaylogo: false})
    .then(() => { el.dataset.drawn = "1"; });
}
window.drawAll = () => Promise.all(Array.from(PENDING.keys()).map(draw));
// plotly.min.js is deferred (the tables show while it loads): start when the page is parsed
document.addEventListener("DOMContentLoaded", () => {
  if (typeof Plotly === "undefined") {
    console.error("plotly.min.js did not load: keep it beside index.html");
    return;
  }
  const seen = new IntersectionObserver((entries) => {
    for (const e of entries) if (e.isIntersecting) { seen.unobserve(e.target); draw(e.target.id); }
  }, {rootMargin: "400px"});
  for (const [id] of FIGURES) seen.observe(document.getElementById(id));
});
window.addEventListener("beforeprint", () => window.drawAll());
"""


def _same_bundle(js: Path) -> bool:
    """Whether ``js`` already holds this plotly's bundle (a rerun into one folder)."""
    from plotly.offline import get_plotlyjs_version

    try:
        with js.open(encoding="utf-8") as fh:
            head = fh.read(200)
    except (OSError, UnicodeDecodeError):
        return False
    return f"plotly.js v{get_plotlyjs_version()}\n" in head


def file_uri(path: PathLike) -> str:
    """The ``file://`` address of a page, for a person to open."""
    return Path(path).resolve().as_uri()
