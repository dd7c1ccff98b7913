"""The layering of docs/architecture.md, the package list and the installed namespace."""

from __future__ import annotations

import ast
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
TOPS = ("models", "ocp", "studies")

#: Per top-level package, its subpackages from left to right: a group imports only groups to
#: its left (and itself). "base" is the modules directly in the package folder. Groups that
#: share a rank (a tuple) never import each other.
LAYERS: dict[str, list[tuple[str, ...]]] = {
    "models": [("base",), ("evaluation",), ("robot",), ("parts",), ("paths",), ("paint",)],
    "ocp": [("base",), ("nlp",), ("control",), ("robot",), ("paint",), ("coat",)],
    "studies": [("base",), ("robot", "paths", "control", "ocp", "coating"), ("jobs",),
                ("sweep",), ("bench",), ("report",), ("cli",)],
}


def _module_name(path: Path) -> str:
    rel = path.relative_to(ROOT).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts.pop()
    return "spraybench." + ".".join(parts)


def _imports(path: Path) -> set[str]:
    """Every spraybench module a file imports, at any depth (function-level imports too)."""
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            found.add(node.module)
        elif isinstance(node, ast.Import):
            found.update(a.name for a in node.names)
    return {m for m in found if m.split(".")[0] in ("spraybench", *TOPS)}


def _sources() -> dict[str, Path]:
    return {_module_name(p): p for top in TOPS for p in sorted((ROOT / top).rglob("*.py"))}


def _group(module: str) -> tuple[str, str]:
    """(top-level package, group) of a spraybench module."""
    parts = module.split(".")[1:]
    top = parts[0]
    if len(parts) == 1 or not (ROOT / top / parts[1]).is_dir():
        return top, "base"
    return top, parts[1]


def _rank(top: str, group: str) -> int:
    for k, groups in enumerate(LAYERS[top]):
        if group in groups:
            return k
    raise AssertionError(f"{top}.{group} is not in LAYERS: add it to docs/architecture.md "
                         "and to this test")


def test_imports_use_the_installed_namespace() -> None:
    bare = [(name, imp) for name, path in _sources().items() for imp in _imports(path)
            if not imp.startswith("spraybench.")]
    assert not bare, f"import spraybench.<package>, not the folder name: {bare[:5]}"


def test_imports_follow_the_layers() -> None:
    order = {"models": 0, "ocp": 1, "studies": 2}
    bad = []
    for name, path in _sources().items():
        top, group = _group(name)
        if name == f"spraybench.{top}":
            continue  # a top-level package's facade re-exports from its own subpackages
        for imp in _imports(path):
            itop, igroup = _group(imp)
            if order[itop] > order[top]:
                bad.append(f"{name} imports {imp}: {top} must not import {itop}")
            elif itop == top and igroup != group:
                r, ir = _rank(top, group), _rank(itop, igroup)
                if ir >= r:
                    bad.append(f"{name} imports {imp}: {top}.{group} may import only the "
                               f"groups to its left in LAYERS")
    assert not bad, "\n".join(bad)


def test_no_import_cycle() -> None:
    sources = _sources()
    graph = {name: {i for i in _imports(path) if i in sources and i != name}
             for name, path in sources.items()}
    # a package's __init__ importing its own modules is not a cycle of ideas: drop the edges
    # from a module to the packages that contain it
    for name, deps in graph.items():
        graph[name] = {d for d in deps if not name.startswith(d + ".")}
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(node: str) -> None:
        state[node] = 1
        stack.append(node)
        for dep in sorted(graph[node]):
            if state.get(dep) == 1:
                cycle = [*stack[stack.index(dep):], dep]
                pytest.fail("import cycle: " + " -> ".join(cycle))
            if dep not in state:
                visit(dep)
        stack.pop()
        state[node] = 2

    for node in sorted(graph):
        if node not in state:
            visit(node)


def test_the_package_list_names_every_package_folder() -> None:
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())
    listed = set(config["tool"]["setuptools"]["packages"])
    folders = {_module_name(p) for top in TOPS for p in (ROOT / top).rglob("__init__.py")}
    folders.add("spraybench.models.data")  # the shipped robot files and knots, no code
    assert listed == folders, f"pyproject.toml packages: missing {sorted(folders - listed)}, " \
                              f"stale {sorted(listed - folders)}"


def test_the_wheel_installs_only_the_spraybench_namespace(tmp_path: Path) -> None:
    """``pip install .`` puts no top-level models, ocp or studies into site-packages."""
    wheel_dir, src = tmp_path / "wheel", tmp_path / "src"
    for name in (*TOPS, "pyproject.toml", "README.md"):  # build from a copy: no build/ here
        copy = shutil.copytree if (ROOT / name).is_dir() else shutil.copy2
        copy(ROOT / name, src / name, **({"ignore": shutil.ignore_patterns("__pycache__")}
                                        if (ROOT / name).is_dir() else {}))
    proc = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps",
                           "--no-build-isolation", "-q", "-w", str(wheel_dir), str(src)],
                          capture_output=True, text=True, check=False)
    if proc.returncode != 0 and "No module named" in proc.stderr:
        pytest.skip(f"cannot build a wheel here: {proc.stderr.strip().splitlines()[-1]}")
    assert proc.returncode == 0, proc.stderr
    import zipfile

    (wheel,) = wheel_dir.glob("spraybench-*.whl")
    names = zipfile.ZipFile(wheel).namelist()
    tops = {n.split("/")[0] for n in names if not n.split("/")[0].endswith(".dist-info")}
    assert tops == {"spraybench"}, tops
    assert "spraybench/models/data/paint6r.toml" in names
    sources = {f"spraybench/{p.relative_to(ROOT).as_posix()}" for top in TOPS
               for p in (ROOT / top).rglob("*.py")}
    assert sources <= set(names), sorted(sources - set(names))[:5]
    assert not any(n.startswith("spraybench/__init__") for n in names)


#: The sizes the house keeps (docs/architecture.md): a module holds one idea.
MAX_MODULE_LINES = 450
MAX_FUNCTION_LINES = 80
MAX_MODULES_PER_FOLDER = 10


def test_modules_and_functions_stay_small() -> None:
    long_modules, long_functions = [], []
    for name, path in _sources().items():
        text = path.read_text()
        n = text.count("\n")
        if n > MAX_MODULE_LINES:
            long_modules.append(f"{name}: {n} lines")
        for node in ast.walk(ast.parse(text)):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                length = (node.end_lineno or node.lineno) - node.lineno + 1
                if length > MAX_FUNCTION_LINES:
                    long_functions.append(f"{name}.{node.name}: {length} lines")
    assert not long_modules and not long_functions, "\n".join(long_modules + long_functions)


def test_package_folders_stay_small() -> None:
    crowded = []
    for top in TOPS:
        for folder in [ROOT / top, *(p.parent for p in (ROOT / top).rglob("*/__init__.py"))]:
            modules = [p for p in folder.glob("*.py") if p.name != "__init__.py"]
            if len(modules) > MAX_MODULES_PER_FOLDER:
                crowded.append(f"{folder.relative_to(ROOT)}: {len(modules)} modules")
    assert not crowded, "\n".join(crowded)
