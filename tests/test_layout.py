"""The house keeps its layout: the harness's wings import only downward, and each says what it owns.

The rule (docs/architecture.md): ``run`` imports nothing of the other wings; ``report`` imports
``run``; ``trajectory`` may use ``run`` and ``report``; ``bench`` uses ``run``; ``cli`` wires them
all. ``problems`` and ``optimizers`` never import ``harness``. Imports are read from the source
(every ``import`` and ``from ... import`` statement, at any depth), so a lazy import inside a
function counts as much as one at the top.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
HARNESS = ROOT / "harness"
WINGS = ("run", "report", "trajectory", "bench")
#: What each part of the harness may import of the harness (besides itself).
ALLOWED = {
    "run": set(),
    "report": {"run"},
    "trajectory": {"run", "report"},
    "bench": {"run"},
    "cli": {"run", "report", "trajectory", "bench", "__init__"},
    "__init__": {"run", "trajectory"},
}


def package_of(path: Path) -> str:
    rel = path.relative_to(ROOT).with_suffix("")
    return ".".join(rel.parts if rel.name == "__init__" else rel.parts[:-1]).removesuffix(".__init__")


def imported_modules(source: str, package: str) -> set[str]:
    """Absolute names of what ``source`` (a module of ``package``) imports; ``from M import N`` gives
    ``M`` and ``M.N`` (N may be a submodule), ``from harness import N`` only ``harness.N``."""
    tree = ast.parse(source)
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                parts = package.split(".")
                module = ".".join(parts[: len(parts) - node.level + 1] + ([node.module] if node.module else []))
            else:
                module = node.module
            if module != "harness":
                out.add(module)
            out.update(f"{module}.{alias.name}" for alias in node.names)  # from harness import report
    return out


def part_of(module: str) -> str | None:
    """The part of the harness a module name belongs to: a wing, ``cli`` or ``__init__``; None outside."""
    parts = module.split(".")
    if parts[0] != "harness":
        return None
    if len(parts) == 1:
        return "__init__"
    return parts[1] if parts[1] in WINGS or parts[1] == "cli" else "__init__"


def harness_files():
    return sorted(p for p in HARNESS.rglob("*.py") if "__pycache__" not in p.parts)


def test_the_top_level_holds_only_the_wings_the_package_and_the_cli():
    entries = {p.name for p in HARNESS.iterdir() if p.name != "__pycache__"}
    assert entries == {"__init__.py", "cli.py", *WINGS}
    for wing in WINGS:
        assert (HARNESS / wing / "__init__.py").is_file()


@pytest.mark.parametrize("wing", WINGS)
def test_each_wing_says_what_it_owns_and_what_it_may_import(wing):
    doc = ast.get_docstring(ast.parse((HARNESS / wing / "__init__.py").read_text()))
    assert doc and "May import" in doc and "Never" in doc
    for path in (HARNESS / wing).glob("*.py"):
        assert ast.get_docstring(ast.parse(path.read_text())), f"{path.relative_to(ROOT)} has no module docstring"
        assert not path.stem.startswith(wing + "_"), f"{path.relative_to(ROOT)} repeats its wing's name"


def test_arrows_point_only_downward():
    wrong = []
    for path in harness_files():
        rel = path.relative_to(ROOT)
        here = "cli" if rel.parts[1] == "cli.py" else "__init__" if rel.parts[1] == "__init__.py" else rel.parts[1]
        for module in imported_modules(path.read_text(), package_of(path)):
            there = part_of(module)
            if there is not None and there != here and there not in ALLOWED[here]:
                wrong.append(f"{rel} imports {module} ({here} -> {there})")
    assert not wrong, "imports against the layout:\n" + "\n".join(wrong)


@pytest.mark.parametrize("floor", ["problems", "optimizers"])
def test_the_lower_floors_never_import_the_harness(floor):
    wrong = [f"{p.relative_to(ROOT)} imports {m}" for p in sorted((ROOT / floor).rglob("*.py"))
             for m in imported_modules(p.read_text(), package_of(p)) if m.split(".")[0] == "harness"]
    assert not wrong, "\n".join(wrong)


def test_the_reader_sees_every_kind_of_import():
    """The check itself can fail: each way of writing an import is read, lazy ones included."""
    source = ("from harness.trajectory import loop\nimport harness.bench\nfrom . import stats\n"
              "from ..run.store import Store\ndef later():\n    from harness import cli, minimize\n")
    names = imported_modules(source, "harness.report")
    assert names == {"harness.trajectory", "harness.trajectory.loop", "harness.bench", "harness.report",
                     "harness.report.stats", "harness.run.store", "harness.run.store.Store", "harness.cli",
                     "harness.minimize"}
    assert [part_of(m) for m in ("harness.trajectory.loop", "harness.cli", "harness.minimize", "numpy")] == [
        "trajectory", "cli", "__init__", None]
    assert package_of(HARNESS / "report" / "canonical.py") == "harness.report"
    assert package_of(HARNESS / "report" / "__init__.py") == "harness.report"
