"""The packages are layered without import cycles: every import (at module level or inside a
function) goes to a lower layer or stays inside its own package, and no model family imports
another.  The layers, lowest first::

    errors, paths, _version, outputs, signals  <-  core  <-  solvers  <-  mpc  <-  spec, log, draw
        <-  families  <-  sim  <-  sweep  <-  view, schemas  <-  cli  <-  __main__, the package itself
"""

import ast
from pathlib import Path

import humoto_cli

ROOT = Path(humoto_cli.__file__).parent
LAYERS = [{"errors", "paths", "_version", "outputs", "signals"}, {"core", "blas"}, {"solvers"}, {"mpc"}, {"spec", "log", "draw"},
          {"families"}, {"sim"}, {"sweep"}, {"view", "schemas"}, {"cli"}, {"__main__", "__init__"}]
RANK = {name: i for i, group in enumerate(LAYERS) for name in group}


def module_name(path: Path) -> list[str]:
    parts = list(path.relative_to(ROOT.parent).with_suffix("").parts)
    return parts[:-1] if parts[-1] == "__init__" else parts


def imports(path: Path) -> set[tuple[str, ...]]:
    """Every humoto_cli module ``path`` imports, as a tuple of name parts."""
    here = module_name(path)
    package = here if path.name == "__init__.py" else here[:-1]
    out = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom):
            base = package[: len(package) - node.level + 1] if node.level else []
            target = base + (node.module.split(".") if node.module else [])
            if target and target[0] == "humoto_cli":
                where = ROOT.parent.joinpath(*target)
                modules = [a.name for a in node.names if (where / a.name).is_dir() or (where / f"{a.name}.py").is_file()]
                out.update(tuple(target + [m]) for m in modules)  # from . import signals: the module, not the package
                if len(modules) < len(node.names):
                    out.add(tuple(target))
        elif isinstance(node, ast.Import):
            out.update(tuple(a.name.split(".")) for a in node.names if a.name.startswith("humoto_cli"))
    return out


def top(parts) -> str:
    return parts[1] if len(parts) > 1 else "__init__"


def test_every_package_has_a_layer():
    packages = {top(module_name(p)) for p in ROOT.rglob("*.py")}
    assert packages <= set(RANK), packages - set(RANK)


def test_imports_go_down_the_layers():
    bad = []
    for path in ROOT.rglob("*.py"):
        src = top(module_name(path))
        for target in imports(path):
            dst = top(target)
            if dst != src and RANK[dst] >= RANK[src]:
                bad.append(f"{path.relative_to(ROOT)} imports {'.'.join(target)}")
    assert not bad, "\n".join(sorted(bad))


def test_no_family_reaches_into_another():
    bad = []
    for path in (ROOT / "families").rglob("*.py"):
        parts = module_name(path)
        if len(parts) < 3:
            continue  # the registry and the interface
        for target in imports(path):
            if len(target) > 2 and target[1] == "families" and target[2] not in (parts[2], "base"):
                bad.append(f"{path.relative_to(ROOT)} imports {'.'.join(target)}")
    assert not bad, "\n".join(bad)


def test_the_checker_sees_a_cycle(tmp_path, monkeypatch):
    """Relative imports resolve to the modules they name, so an upward one is found."""
    assert ("humoto_cli", "core", "hierarchy") in imports(ROOT / "mpc" / "shift.py")
    src = tmp_path / "humoto_cli" / "core"
    src.mkdir(parents=True)
    (src / "bad.py").write_text("from ..sim.loop import run\n")
    monkeypatch.setattr(__import__(__name__), "ROOT", tmp_path / "humoto_cli")
    assert imports(src / "bad.py") == {("humoto_cli", "sim", "loop")}
