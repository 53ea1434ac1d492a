"""The layout's rules, read from the source (the README's "Layout and data flow" states them):

- no import cycle between modules;
- ``bowarrow`` (the shared problem) imports nothing of the suite above it;
- a solver package (``fd_model.arrow``, ``fd_model.pekalski``, ``fd_model.bow``,
  ``multibody.arrow``, ``multibody.bow``, ``multibody.mujoco``) imports no other solver package and nothing of
  ``comparisons``; ``multibody.engine`` and ``multibody.ancf`` are the Exudyn helpers both
  Exudyn models share; ``multibody.shot`` (the whole shot in one Exudyn system) is the one
  composite: it builds the bow's and the arrow's Exudyn items into one system, so it may import
  ``multibody.bow`` and ``multibody.arrow`` (and they not it);
- ``comparisons.studies`` (compute) imports nothing of ``comparisons.report`` or the CLI;
- no module imports a private name (``_x``) of another module;
- the CLI module loads neither matplotlib, Exudyn nor a solver (``paradox --help`` is fast).

Imports are read with :mod:`ast`, inside functions too (a deferred import is still a dependency).
"""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PACKAGES = ("bowarrow", "fd_model", "multibody", "comparisons")
SOLVER_PACKAGES = ("fd_model.arrow", "fd_model.pekalski", "fd_model.bow", "multibody.arrow",
                   "multibody.bow", "multibody.mujoco", "multibody.shot")
#: Solver packages that compose others of the same engine: package -> what it may import.
COMPOSITES = {"multibody.shot": ("multibody.arrow", "multibody.bow")}


def module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def modules() -> dict[str, Path]:
    return {module_name(p): p for package in PACKAGES for p in (ROOT / package).rglob("*.py")}


MODULES = modules()


def resolve(name: str) -> str | None:
    """The suite's module that an imported dotted name lands in (a module or a package)."""
    while name:
        if name in MODULES:
            return name
        name = name.rpartition(".")[0]
    return None


def imports(module: str) -> list[tuple[str, str | None, int]]:
    """(imported module, imported name or None, line) of every import of the suite's modules."""
    tree = ast.parse(MODULES[module].read_text(), str(MODULES[module]))
    package = module if MODULES[module].name == "__init__.py" else module.rpartition(".")[0]
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out += [(a.name, None, node.lineno) for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                base = ".".join(package.split(".")[:len(package.split(".")) - node.level + 1]
                                + ([base] if base else []))
            for alias in node.names:
                full = f"{base}.{alias.name}"
                if resolve(full) == full:             # "from package import module"
                    out.append((full, None, node.lineno))
                else:
                    out.append((base, alias.name, node.lineno))
    return [(m, n, line) for m, n, line in out if m.split(".")[0] in PACKAGES]


def graph() -> dict[str, set[str]]:
    edges = {}
    for module in MODULES:
        targets = {resolve(m) for m, _, _ in imports(module)} - {None, module}
        # a package's own __init__ is run by importing any module in it: not an edge to follow
        edges[module] = {t for t in targets if not module.startswith(t + ".")}
    return edges


def test_the_import_graph_has_no_cycle():
    edges, state, path = graph(), {}, []

    def visit(node):
        state[node] = "open"
        path.append(node)
        for target in sorted(edges.get(node, ())):
            if state.get(target) == "open":
                cycle = path[path.index(target):] + [target]
                pytest.fail("import cycle: " + " -> ".join(cycle))
            if target not in state:
                visit(target)
        path.pop()
        state[node] = "done"

    for module in sorted(edges):
        if module not in state:
            visit(module)


def layer(module: str) -> str:
    for package in SOLVER_PACKAGES:
        if module == package or module.startswith(package + "."):
            return package
    return module


def violations(rule) -> list[str]:
    found = []
    for module, targets in graph().items():
        for target in targets:
            why = rule(module, target)
            if why:
                found.append(f"{module} imports {target}: {why}")
    return sorted(found)


def test_bowarrow_imports_nothing_above_it():
    def rule(module, target):
        if module.startswith("bowarrow") and not target.startswith("bowarrow"):
            return "bowarrow is the shared problem; it may import only itself"
    assert violations(rule) == []


def test_no_solver_package_imports_another_or_the_comparisons():
    def rule(module, target):
        mine, theirs = layer(module), layer(target)
        if mine in SOLVER_PACKAGES:
            if theirs in SOLVER_PACKAGES and theirs != mine \
                    and theirs not in COMPOSITES.get(mine, ()):
                return "a solver package imports another solver package"
            if target.startswith("comparisons"):
                return "a solver imports the comparisons"
            if target.startswith(("fd_model", "multibody")) and theirs not in SOLVER_PACKAGES \
                    and target not in ("multibody.engine", "multibody.ancf"):
                return "only the shared Exudyn helpers are outside a solver package"
    assert violations(rule) == []


def test_studies_compute_without_the_report_or_the_cli():
    def rule(module, target):
        if module.startswith("comparisons.studies") and (
                target.startswith("comparisons.report") or target == "comparisons.cli"):
            return "a study imports rendering or the command line"
    assert violations(rule) == []


def test_no_module_imports_a_private_name_of_another():
    found = [f"{module} line {line}: {name} from {target}"
             for module in MODULES for target, name, line in imports(module)
             if name and name.startswith("_") and not name.startswith("__")
             and resolve(target) != module]
    assert found == []


def test_the_rules_can_fail(monkeypatch):
    """The checks see an edge that breaks them (a rule that sees nothing proves nothing)."""
    fake = dict(graph())
    fake["bowarrow.case"] = set(fake["bowarrow.case"]) | {"fd_model.arrow.solver"}
    fake["fd_model.arrow.solver"] = set(fake["fd_model.arrow.solver"]) | {"multibody.arrow"}
    monkeypatch.setattr(sys.modules[__name__], "graph", lambda: fake)
    assert any("bowarrow.case imports fd_model" in v for v in violations(
        lambda m, t: "x" if m.startswith("bowarrow") and not t.startswith("bowarrow") else None))
    with pytest.raises(pytest.fail.Exception, match="import cycle"):
        test_the_import_graph_has_no_cycle()


def test_the_cli_starts_without_matplotlib_exudyn_or_a_solver():
    code = ("import sys, comparisons.cli as cli\n"
            "try:\n    cli.build_parser().parse_args(['--help'])\nexcept SystemExit:\n    pass\n"
            "heavy = [m for m in sys.modules if m.split('.')[0] in ('matplotlib', 'exudyn')\n"
            "         or m.startswith(('fd_model.', 'multibody.', 'comparisons.studies',\n"
            "                          'comparisons.report'))]\n"
            "print('loaded:', ','.join(sorted(heavy)))\n")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT,
                          check=True)
    assert proc.stdout.strip().splitlines()[-1] == "loaded:"


def test_paradox_cases_loads_no_solver_or_plotting():
    code = ("import sys, contextlib, io, comparisons.cli as cli\n"
            "with contextlib.redirect_stdout(io.StringIO()):\n    assert cli.main(['cases']) == 0\n"
            "print(','.join(sorted(m for m in sys.modules if m.split('.')[0] in\n"
            "      ('matplotlib', 'exudyn', 'fd_model', 'multibody'))))\n")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT,
                          check=True)
    assert proc.stdout.strip() == ""
