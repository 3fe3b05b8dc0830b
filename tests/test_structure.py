"""The house rules of the layout: the layers of docs/design.md (no import from a higher
layer), no import cycle (in-function imports included), no module over 500 lines, no function
over 80 lines apart from the numba-compiled kernels."""

import ast
import re
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "src" / "navbench"
MODULES = sorted(PACKAGE.rglob("*.py"))


def module_name(path: Path, package: Path = PACKAGE) -> str:
    parts = list(path.relative_to(package.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imported_modules(path: Path, known: set[str]) -> set[str]:
    """The package's modules that ``path`` imports anywhere in its body, functions included
    (``from a import b`` counts ``a.b`` when that is a module, else ``a``)."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module:
            base = node.module
            names = [
                f"{base}.{a.name}" if f"{base}.{a.name}" in known else base for a in node.names
            ]
        else:
            continue
        found.update(n for n in names if n in known)
    return found


def cycles(package: Path = PACKAGE) -> list[list[str]]:
    """The import cycles among the modules of ``package``, each as its sorted modules."""
    modules = sorted(package.rglob("*.py"))
    known = {module_name(p, package) for p in modules}
    graph = {module_name(p, package): imported_modules(p, known) for p in modules}
    found, index, low, stack, on_stack = [], {}, {}, [], set()

    def visit(node: str) -> None:  # Tarjan's strongly connected components
        index[node] = low[node] = len(index)
        stack.append(node)
        on_stack.add(node)
        for target in graph[node]:
            if target not in index:
                visit(target)
                low[node] = min(low[node], low[target])
            elif target in on_stack:
                low[node] = min(low[node], index[target])
        if low[node] == index[node]:
            component = []
            while True:
                member = stack.pop()
                on_stack.discard(member)
                component.append(member)
                if member == node:
                    break
            if len(component) > 1 or node in graph[node]:
                found.append(sorted(component))

    for node in graph:
        if node not in index:
            visit(node)
    return found


DESIGN = PACKAGE.parents[1] / "docs" / "design.md"


def layer_table(design: Path = DESIGN) -> list[tuple[str, list[str]]]:
    """The layers of the design document, top first: each layer's name and its entries
    (``cli/`` a package, ``registry.py`` a module, ``__init__.py`` the package itself)."""
    section = design.read_text(encoding="utf-8").split("## Layers")[1].split("\n## ")[0]
    rows = re.findall(r"^\| ([^|]+?) \| ([^|]+?) \|", section, flags=re.M)[1:]  # no header
    return [(name, re.findall(r"`([^`]+)`", entries)) for name, entries in rows]


def layer_of(module: str, table: list[tuple[str, list[str]]]) -> int | None:
    """The index in ``table`` of the layer that places ``module`` (a module entry before the
    package that holds it), or ``None``."""
    inside = module.split(".", 1)[1] if "." in module else ""
    by_package = None
    for index, (_, entries) in enumerate(table):
        for entry in entries:
            if entry.endswith(".py"):
                name = entry[: -len(".py")].replace("/", ".")
                if inside == ("" if name == "__init__" else name):
                    return index
            elif (inside + ".").startswith(entry.rstrip("/").replace("/", ".") + "."):
                by_package = index
    return by_package


def layer_violations(package: Path = PACKAGE, design: Path = DESIGN) -> list[str]:
    """Every module the table does not place, and every import of a higher layer."""
    table = layer_table(design)
    modules = sorted(package.rglob("*.py"))
    known = {module_name(p, package) for p in modules}
    found = []
    for path in modules:
        module = module_name(path, package)
        layer = layer_of(module, table)
        if layer is None:
            found.append(f"{module} is in no layer of {design.name}")
            continue
        for target in sorted(imported_modules(path, known)):
            above = layer_of(target, table)
            if above is not None and above < layer:
                found.append(f"{module} ({table[layer][0]}) imports {target} ({table[above][0]})")
    return found


def test_every_module_imports_only_from_its_layer_and_those_below():
    assert layer_violations() == []


def test_the_layer_check_sees_an_upward_import_and_an_unplaced_module(tmp_path):
    package = tmp_path / "src" / "navbench"
    (package / "plots").mkdir(parents=True)
    (tmp_path / "docs").mkdir()
    (package / "__init__.py").write_text("")
    (package / "plots" / "__init__.py").write_text("")
    (package / "plots" / "figure.py").write_text("def f():\n    from navbench.runner import r\n")
    (package / "runner.py").write_text("from navbench.plots.figure import f\n")
    (package / "stray.py").write_text("")
    design = tmp_path / "docs" / "design.md"
    design.write_text(
        "## Layers\n\n| layer | package or module | holds |\n|---|---|---|\n"
        "| runs | `runner.py` | runs |\n| figures | `plots/` | figures |\n"
        "| base | `__init__.py` | the package |\n"
    )
    assert layer_violations(package, design) == [
        "navbench.plots.figure (figures) imports navbench.runner (runs)",
        "navbench.stray is in no layer of design.md",
    ]


def test_no_import_cycle_even_through_function_level_imports():
    assert cycles() == []


def test_the_cycle_check_sees_a_cycle_through_a_function_level_import(tmp_path):
    package = tmp_path / "navbench"
    package.mkdir()
    (package / "__init__.py").write_text("")
    (package / "a.py").write_text("from navbench.b import thing\n")
    (package / "b.py").write_text("def thing():\n    from navbench.a import other\n")
    (package / "c.py").write_text("import navbench.a\n")
    assert cycles(package) == [["navbench.a", "navbench.b"]]


@pytest.mark.parametrize("path", MODULES, ids=lambda p: str(p.relative_to(PACKAGE)))
def test_modules_and_functions_stay_small(path):
    lines = path.read_text(encoding="utf-8").splitlines()
    assert len(lines) <= 500, f"{path.name} has {len(lines)} lines"
    for node in ast.walk(ast.parse("\n".join(lines))):
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
            # Compiled kernels (numba.njit, or navbench.compiled.kernel) are exempt.
            compiled = any(
                "njit" in ast.unparse(d) or ast.unparse(d) == "kernel" for d in node.decorator_list
            )
            length = node.end_lineno - node.lineno + 1
            assert compiled or length <= 80, f"{node.name} has {length} lines"


#: The modules that own the robot kinds (navbench.env.robot.kinds) and the named robots' presets.
ROBOT_MODULES = ("env/kinds.py", "env/robots.py")


def kind_comparisons(path: Path, root: Path = PACKAGE) -> list[str]:
    """Where ``path`` compares something with a robot kind's name (``== "unicycle"``,
    ``in ("primitives", ...)``): behaviour that belongs to the kind's object."""
    names = {"primitives", "unicycle"}
    found = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if not isinstance(node, ast.Compare):
            continue
        for operand in [node.left, *node.comparators]:
            values = (
                operand.elts if isinstance(operand, ast.Tuple | ast.List | ast.Set) else [operand]
            )
            if any(isinstance(v, ast.Constant) and v.value in names for v in values):
                found.append(f"{path.relative_to(root)}:{node.lineno}: {ast.unparse(node)}")
    return found


def test_no_code_outside_the_robot_modules_compares_with_a_kinds_name():
    outside = [p for p in MODULES if str(p.relative_to(PACKAGE)) not in ROBOT_MODULES]
    assert [hit for path in outside for hit in kind_comparisons(path)] == []


def test_the_kind_check_sees_a_comparison_in_any_spelling(tmp_path):
    probe = tmp_path / "probe.py"
    probe.write_text('a = x == "unicycle"\nb = "primitives" != y\nc = z in ("unicycle",)\n')
    assert len(kind_comparisons(probe, tmp_path)) == 3
