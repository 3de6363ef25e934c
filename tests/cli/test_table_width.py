"""Tables fit the terminal (issue 19, item 14): laid out to COLUMNS, the terminal's width, or
100 columns on a pipe; a table wider than that wraps its cells."""

from __future__ import annotations

from rich.table import Table

from dualarm.cli.output import PIPE_WIDTH, print_table, table_width
from dualarm.study.outputs import _table


def _wide() -> Table:
    row = {"scenario": "realistic", "trajectory": "quintic"}
    row |= {f"a long column name {i}": f"{1.234567 * i:.6f} s (GA)" for i in range(10)}
    return _table([row, row], "A table much wider than the terminal")


def test_a_wide_table_fits_100_columns(capsys, monkeypatch):
    monkeypatch.setenv("COLUMNS", "100")
    assert table_width() == 100
    print_table(_wide())
    lines = capsys.readouterr().out.splitlines()
    assert lines and max(len(s) for s in lines) <= 100
    assert any("realistic" in s for s in lines)


def test_a_pipe_gets_the_pipe_width(monkeypatch):
    monkeypatch.delenv("COLUMNS", raising=False)
    assert table_width() == PIPE_WIDTH == 100  # pytest's stdout is not a terminal
