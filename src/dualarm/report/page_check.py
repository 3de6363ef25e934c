"""Open a written page (:mod:`dualarm.report.page`) in headless Chromium and report what a
person would see: console errors, plots drawn, the numbers of its tables, the load time and a
screenshot. For the tests and benchmarks (it needs the ``playwright`` package of the dev
extra, driving the system's Chromium: no browser download); the library never calls it.

:func:`find_browser` says why no browser can be used (:class:`BrowserUnavailableError`), so that a
test can be skipped with that reason. Times in s.
"""

from __future__ import annotations

import os
import shutil
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from html.parser import HTMLParser
from pathlib import Path
from typing import Any

from dualarm.report.export import PathLike
from dualarm.report.page import lookup

__all__ = [
    "BROWSERS",
    "BrowserUnavailableError",
    "PageView",
    "check_numbers",
    "find_browser",
    "page_cells",
    "view_page",
]

BROWSERS = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")
"""Executables tried in order on PATH (``DUALARM_CHROMIUM`` names one instead)."""


class BrowserUnavailableError(RuntimeError):
    """No headless browser can be driven here; the message says why."""


@dataclass(frozen=True)
class PageView:
    """What the browser showed: ``errors`` (console errors and uncaught exceptions),
    ``plots`` (id -> {"title", "drawn", "traces": the curves' names, "axes": the axis titles}), ``cells`` (the table cells with a
    data-key: key, fmt, text), ``load_time`` (navigation start to every plot drawn) and the
    screenshot's path."""

    errors: list[str]
    plots: dict[str, dict[str, Any]]
    cells: list[dict[str, str]]
    load_time: float
    screenshot: Path | None
    images: list[dict[str, Any]] = field(default_factory=list)
    all_drawn: float = float("nan")
    """From the start to every plot drawn, those below the window included [s]."""
    first_paint: float = float("nan")
    """The page's first contentful paint (its title and tables) [s], by its own clock."""


class _Cells(HTMLParser):
    """The table cells that carry a data-key: (key, fmt, text)."""

    def __init__(self) -> None:
        super().__init__()
        self.cells: list[dict[str, str]] = []
        self._open: dict[str, str] | None = None

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        a = dict(attrs)
        if tag == "td" and "data-key" in a:
            self._open = {"key": str(a["data-key"]), "fmt": a.get("data-fmt") or "", "text": ""}

    def handle_data(self, data: str) -> None:
        if self._open is not None:
            self._open["text"] += data

    def handle_endtag(self, tag: str) -> None:
        if tag == "td" and self._open is not None:
            self.cells.append(self._open)
            self._open = None


def page_cells(path: PathLike) -> list[dict[str, str]]:
    """The number cells of a written page (no browser needed): key, fmt, text."""
    parser = _Cells()
    parser.feed(Path(path).read_text(encoding="utf-8"))
    return parser.cells


def check_numbers(cells: list[dict[str, str]], summary: Mapping[str, Any]) -> int:
    """Check that every number cell equals its summary.json value as printed, and to its
    shown digits (AssertionError naming the cell where not); returns how many were checked."""
    n = 0
    for c in cells:
        value = lookup(summary, c["key"])
        if value is None:
            raise AssertionError(f"{c['key']} is not in summary.json: {c}")
        if not c["fmt"]:  # a binding constraint: its time is the JSON's
            if f"{value['time']:.3f} s" not in c["text"]:
                raise AssertionError(f"{c} is not the binding {value}")
            continue
        shown = float(c["text"].rstrip("%").replace("+", ""))
        scale = 100.0 if c["fmt"].endswith("%") else 1.0
        digits = len(c["text"].rstrip("%").partition(".")[2])
        tol = 0.5 * 10.0**-digits * (1 + 1e-9) + 1e-12 * abs(shown)
        if c["text"] != format(value, c["fmt"]) or abs(shown - scale * value) > tol:
            raise AssertionError(f"{c} shows another number than summary.json's {value!r}")
        n += 1
    return n


def find_browser() -> str:
    """The Chromium executable to drive; BrowserUnavailableError says why there is none."""
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        raise BrowserUnavailableError(
            "the playwright package is not installed (pip install -e '.[dev]')"
        ) from None
    env = os.environ.get("DUALARM_CHROMIUM")
    names = (env,) if env else BROWSERS
    for name in names:
        path = shutil.which(name)
        if path:
            return path
    raise BrowserUnavailableError(
        f"no Chromium found on PATH (tried {', '.join(names)}); install it with "
        "`apt-get install -y chromium` or set DUALARM_CHROMIUM"
    )


_STATE = """() => {
  const plots = {};
  for (const el of document.querySelectorAll("div.plot")) {
    plots[el.id] = {
      title: el.dataset.title || "",
      drawn: el.dataset.drawn === "1" && !!el.querySelector(".main-svg"),
      traces: (el.data || []).map(t => t.name || ""),
      axes: Array.from(el.querySelectorAll(".infolayer text")).filter(
        e => /^[xy][0-9]*title$/.test(e.getAttribute("class") || "")).map(e => e.textContent),
    };
  }
  const cells = Array.from(document.querySelectorAll("td[data-key]")).map(td => ({
    key: td.dataset.key, fmt: td.dataset.fmt || "", text: td.textContent}));
  const images = Array.from(document.images).map(im => ({
    src: im.getAttribute("src"), width: im.naturalWidth, complete: im.complete}));
  const paint = performance.getEntriesByName("first-contentful-paint")[0];
  return {plots, cells, images, paint_ms: paint ? paint.startTime : NaN};
}"""


_FIRST_VIEW = """() => document.readyState === "complete" && Array.from(
  document.querySelectorAll("div.plot")).every(
    el => el.dataset.drawn === "1" || el.getBoundingClientRect().top > window.innerHeight)"""
_ALL_DRAWN = """() => Array.from(document.querySelectorAll("div.plot")).every(
  el => el.dataset.drawn === "1")"""


def view_page(
    page: PathLike,
    screenshot: PathLike | None = None,
    *,
    timeout: float = 30.0,
    width: int = 1280,
    height: int = 900,
) -> PageView:
    """Load ``page`` (a file) in headless Chromium without network access, wait until the
    plots in the window (``width`` x ``height`` pixels) are drawn, then draw the others and
    wait for them (or ``timeout``); return what it showed. ``screenshot``: a PNG of the
    whole page. Raises BrowserUnavailableError when no browser can be started."""
    exe = find_browser()
    from playwright.sync_api import Error, sync_playwright

    url = Path(page).resolve().as_uri()
    errors: list[str] = []
    try:
        pw = sync_playwright().start()
    except Error as exc:
        raise BrowserUnavailableError(f"playwright cannot start: {exc}") from None
    try:
        try:
            browser = pw.chromium.launch(executable_path=exe, args=["--no-sandbox"])
        except Error as exc:
            raise BrowserUnavailableError(f"{exe} does not start headless: {exc}") from None
        ctx = browser.new_context(viewport={"width": width, "height": height}, offline=True)
        tab = ctx.new_page()
        tab.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
        tab.on("pageerror", lambda e: errors.append(f"uncaught: {e}"))
        tab.on("requestfailed", lambda r: errors.append(f"request failed: {r.url}"))
        t0 = time.perf_counter()
        tab.goto(url, wait_until="load", timeout=timeout * 1000)
        load = _wait(tab, _FIRST_VIEW, timeout, t0, errors, "the plots in the window")
        tab.evaluate("() => window.drawAll && window.drawAll()")
        every = _wait(tab, _ALL_DRAWN, timeout, t0, errors, "every plot")
        state = tab.evaluate(_STATE)
        shot = None
        if screenshot is not None:
            shot = Path(screenshot)
            tab.screenshot(path=str(shot), full_page=True)
        browser.close()
    finally:
        pw.stop()
    return PageView(
        errors,
        state["plots"],
        state["cells"],
        load,
        shot,
        state["images"],
        all_drawn=every,
        first_paint=state["paint_ms"] / 1000.0,
    )


def _wait(
    tab: Any, condition: str, timeout: float, t0: float, errors: list[str], what: str
) -> float:
    """Seconds from ``t0`` until ``condition`` holds; NaN and an entry in ``errors`` when it
    does not within ``timeout``."""
    from playwright.sync_api import TimeoutError as Timeout

    try:
        tab.wait_for_function(condition, timeout=timeout * 1000)
    except Timeout:
        errors.append(f"{what} not drawn within {timeout:g} s")
        return float("nan")
    return time.perf_counter() - t0
