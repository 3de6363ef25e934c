"""Sweep heat maps say what they show: axis labels with the key's unit where it has one, and
each answered cell's T_f written in it (PNG and the HTML page's chart)."""

from __future__ import annotations

import itertools

from dualarm.report import sweep_figures as sf
from dualarm.report.axis_units import axis_label, unit_of
from dualarm.report.page_charts import sweep_charts


def test_units_of_sweep_columns():
    assert axis_label("object.mass") == "object.mass [kg]"
    assert axis_label("arms[0].torque_max") == "arms[0].torque_max [N m]"
    assert axis_label("arms.velocity_max[2]") == "arms.velocity_max[2] [rad/s]"
    assert unit_of("task.goal[1]") == "m" and unit_of("task.goal[2]") == "rad"
    assert unit_of("plant.initial_error") == "m, m, rad" and unit_of("controller.Ks") == "N m s/rad"
    assert unit_of("gravity") == "m/s²" and unit_of("plant.control_period") == "s"
    for none in ("plant.object_mass_scale", "uncertainty.samples", "optimizer.crossover", "x.y.z"):
        assert axis_label(none) == none


def _rows(masses, ks, kind="quintic"):
    rows = []
    for (i, m), (j, k) in itertools.product(enumerate(masses), enumerate(ks)):
        ok = (i, j) != (0, 0)
        rows.append(
            {
                "object.mass": m,
                "controller.Ks": k,
                "trajectory": kind,
                "status": "ok" if ok else "infeasible",
                "duration": 1.0 + 0.25 * i + 0.01 * j if ok else None,
            }
        )
    return rows


def test_a_heat_map_has_units_and_every_cell_value(tmp_path, monkeypatch):
    figs = []
    monkeypatch.setattr(sf, "save_figure", lambda fig, path, dpi: figs.append(fig) or str(path))
    rows = _rows([1.0, 2.0, 3.0], [100.0, 200.0])
    sf.sweep_figures(rows, ["object.mass", "controller.Ks"], ["quintic"], tmp_path)
    (ax,) = [a for a in figs[0].axes if a.get_title() == "quintic"]
    assert ax.get_xlabel() == "object.mass [kg]" and ax.get_ylabel() == "controller.Ks [N m s/rad]"
    texts = sorted(t.get_text() for t in ax.texts)
    want = sorted(f"{r['duration']:.4g}" for r in rows if r["status"] == "ok")
    assert texts == want  # five answered cells, the infeasible one left blank


def test_a_large_heat_map_is_not_annotated(tmp_path, monkeypatch):
    figs = []
    monkeypatch.setattr(sf, "save_figure", lambda fig, path, dpi: figs.append(fig) or str(path))
    n = sf.MAX_ANNOTATED + 1
    rows = _rows([1.0 + i for i in range(n)], [100.0, 200.0])
    sf.sweep_figures(rows, ["object.mass", "controller.Ks"], ["quintic"], tmp_path)
    assert not [a for a in figs[0].axes if a.texts]


def test_the_page_heat_map_has_units_and_cell_values():
    rows = _rows([1.0, 2.0], [100.0, 200.0])
    (fig,) = sweep_charts(rows, ["object.mass", "controller.Ks"], ["quintic"], "paper")
    assert fig.layout.xaxis.title.text == "object.mass [kg]"
    assert fig.layout.yaxis.title.text == "controller.Ks [N m s/rad]"
    assert fig.data[0].texttemplate == "%{z:.4g}"
    (line,) = sweep_charts(_rows([1.0, 2.0], [100.0]), ["object.mass"], ["quintic"], "paper")
    assert line.layout.xaxis.title.text == "object.mass [kg]"
