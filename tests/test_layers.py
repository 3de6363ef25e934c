"""The layer rules of docs/architecture.md, read from the imports of every module under src/.

Imports run one way: cli -> study -> {report, plan} -> sim -> control -> {model, trajectory}
-> scenario -> grasp_section (its [grasp] section) -> uncertainty (the schema of scenario's
[uncertainty] section) -> schema (the one validation mechanism: typed fields, TOML tables to
dataclasses) -> {errors, names (of the kinds, methods, loops), progress, version}. Peers in
braces do not import each other. Besides the order:
- nothing inside the package imports the package root (``dualarm/__init__.py``);
- outside ``sim`` no module imports the compiled kernels; ``plan`` imports ``dualarm.sim``
  itself (its public names), no submodule of it;
- ``report`` runs no simulation: it imports ``dualarm.sim`` only for type hints
  (under ``if TYPE_CHECKING:``);
- the GA (``plan/search/ga``) imports no other part of dualarm: it knows no robot;
- robust planning (``plan/robust``) imports nothing from the kinds (``plan/kinds``): the kinds'
  robust planners call it, never the other way round.
Function-level imports count like module-level ones.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src"

LAYERS = {
    "cli": 9,
    "__main__": 10,
    "study": 8,
    "report": 7,
    "plan": 7,
    "sim": 5,
    "control": 4,
    "model": 3,
    "trajectory": 3,
    "scenario": 2,
    "scenarios": 2,
    "grasp_section": 1.7,
    "uncertainty": 1.6,
    "schema": 1.5,
    "errors": 1,
    "names": 1,
    "progress": 1,
    "version": 1,
}

GA = "dualarm.plan.search.ga"
ROBUST = "dualarm.plan.robust"
KINDS = "dualarm.plan.kinds"


def _within(module: str, package: str) -> bool:
    return module == package or module.startswith(package + ".")


def _module_name(path: Path, root: Path) -> str:
    rel = path.relative_to(root).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _imports(tree: ast.Module, module: str, is_package: bool) -> list[tuple[str, int, bool]]:
    """(imported module, line, type-only) for every import in the module."""
    type_only_lines: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            for sub in node.body:
                for inner in ast.walk(sub):
                    if hasattr(inner, "lineno"):
                        type_only_lines.add(inner.lineno)
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out += [(a.name, node.lineno, node.lineno in type_only_lines) for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = module.split(".") if is_package else module.split(".")[:-1]
                base = base[: len(base) - node.level + 1]
                name = ".".join([*base, node.module] if node.module else base)
            else:
                name = node.module or ""
            out.append((name, node.lineno, node.lineno in type_only_lines))
            # `from dualarm import x`: x may be a submodule
            if name == "dualarm":
                out[-1:] = [
                    (f"dualarm.{a.name}", node.lineno, node.lineno in type_only_lines)
                    for a in node.names
                ]
    return out


def _layer_of(module: str) -> str | None:
    parts = module.split(".")
    if parts[0] != "dualarm" or len(parts) < 2:
        return None
    return parts[1]


def layer_violations(src: Path) -> list[str]:
    """Every import under ``src/dualarm`` that breaks a rule, as 'file:line: message'."""
    root = src
    problems = []
    for path in sorted((root / "dualarm").rglob("*.py")):
        module = _module_name(path, root)
        tree = ast.parse(path.read_text(encoding="utf-8"))
        own = _layer_of(module)
        where = f"{path.relative_to(root)}"
        for target, line, type_only in _imports(tree, module, path.name == "__init__.py"):
            if not (target == "dualarm" or target.startswith("dualarm.")):
                continue
            at = f"{where}:{line}"
            if own is None:  # the package root may import anything lazily
                continue
            if target == "dualarm":
                problems.append(f"{at}: imports the package root")
                continue
            dest = _layer_of(target)
            if dest == own:
                ga = _within(module, GA)
                if ga and not _within(target, GA):
                    problems.append(f"{at}: the GA imports {target}")
                if _within(module, ROBUST) and _within(target, KINDS):
                    problems.append(f"{at}: robust planning imports a kind ({target})")
                continue
            if dest not in LAYERS or own not in LAYERS:
                problems.append(f"{at}: {module} or {target} has no layer")
                continue
            if LAYERS[dest] >= LAYERS[own]:
                problems.append(f"{at}: {own} must not import {dest} ({target})")
                continue
            if target.startswith("dualarm.sim.kernels"):
                problems.append(f"{at}: only sim uses the compiled kernels ({target})")
            if _within(module, GA):
                problems.append(f"{at}: the GA imports {target}")
            if own == "plan" and dest == "sim" and target != "dualarm.sim":
                problems.append(f"{at}: plan uses only dualarm.sim's public names ({target})")
            if own == "report" and dest == "sim" and not type_only:
                problems.append(f"{at}: report runs no simulation ({target})")
    return problems


@pytest.mark.medium
def test_the_source_keeps_the_layer_rules() -> None:
    assert layer_violations(SRC) == []


def _tree(tmp_path: Path, files: dict[str, str]) -> Path:
    for name, text in files.items():
        p = tmp_path / "dualarm" / name
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(text)
    return tmp_path


def test_the_checker_finds_each_kind_of_violation(tmp_path: Path) -> None:
    root = _tree(
        tmp_path,
        {
            "__init__.py": "from dualarm.sim.simulate import simulate\n",
            "sim/__init__.py": "def f():\n    from dualarm.plan.optimize import optimize\n",
            "sim/kernels.py": "",
            "plan/__init__.py": "from dualarm.sim.kernels import x\nfrom dualarm import version\n",
            "plan/search/ga/__init__.py": (
                "from dualarm.plan.search.duration_problem import DurationProblem\n"
            ),
            "plan/robust/plants.py": (
                "from dualarm.plan.search import duration_search\n"
                "from dualarm.plan.kinds.registry import get_kind\n"
            ),
            "report/figures.py": (
                "from typing import TYPE_CHECKING\n"
                "if TYPE_CHECKING:\n    from dualarm.sim import Rollout\n"
                "from dualarm.sim import simulate\nfrom dualarm.plan import optimize\n"
            ),
            "model/arm.py": "from . import grasp\nfrom ..trajectory import polynomial\n",
            "plan/problem.py": "import dualarm\n",
            "widgets.py": "",
            "cli.py": "from dualarm.widgets import w\n",
        },
    )
    found = "\n".join(layer_violations(root))
    assert "sim/__init__.py:2: sim must not import plan" in found
    assert "plan/__init__.py:1: only sim uses the compiled kernels" in found
    assert "plan/__init__.py:1: plan uses only dualarm.sim's public names" in found
    assert (
        "plan/search/ga/__init__.py:1: the GA imports dualarm.plan.search.duration_problem" in found
    )
    assert "plan/robust/plants.py:2: robust planning imports a kind" in found
    assert "plan/robust/plants.py:1" not in found  # robust may use the searches
    assert "report/figures.py:4: report runs no simulation" in found
    assert "report/figures.py:3" not in found  # a type-only import is allowed
    assert "report/figures.py:5: report must not import plan" in found
    assert "model/arm.py:2: model must not import trajectory" in found
    assert "plan/problem.py:1: imports the package root" in found
    assert "cli.py:1: dualarm.cli or dualarm.widgets has no layer" in found
    assert "dualarm/__init__.py" not in found  # the root re-exports lazily by design
    assert "plan/__init__.py:2" not in found  # version is a module, not the root


def test_module_names_are_unique():
    """No two modules of the package share a file name (``__init__.py`` aside): a name says
    which module it is without its folder (docs/architecture.md)."""
    seen: dict[str, list[str]] = {}
    for path in sorted((SRC / "dualarm").rglob("*.py")):
        if path.name != "__init__.py":
            seen.setdefault(path.name, []).append(str(path.relative_to(SRC)))
    assert {n: p for n, p in seen.items() if len(p) > 1} == {}
