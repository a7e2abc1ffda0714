"""The planning core stays pure: neither it nor anything it imports from this
package touches I/O, the clock or pymavlink (DESIGN.md, 'Functional core,
imperative shell'); and companion never imports sim."""

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PURE_PACKAGES = ["core", "animals"]
CORE = sorted(f"{pkg}/{path.stem}" for pkg in PURE_PACKAGES
              for path in (ROOT / "companion" / pkg).glob("*.py") if path.stem != "__init__")
CORE += ["configfiles/mapping", "logs/trajectory", "replay/exposure"]
FORBIDDEN = {"pymavlink", "mavsdk", "socket", "asyncio", "yaml", "time", "threading",
             "subprocess", "sim", "select", "signal"}


def module_level(tree: ast.Module):
    """Statements that run at import, not inside functions or classes: a
    function that imports the YAML reader lazily is a shell entry point kept
    beside its dataclasses (config.load_config), and does not make importers impure."""
    todo = list(tree.body)
    while todo:
        node = todo.pop()
        yield node
        if isinstance(node, (ast.If, ast.Try, ast.With)):
            todo += [n for n in ast.iter_child_nodes(node) if isinstance(n, ast.stmt)]


def imports(path: Path) -> tuple[set[str], set[str]]:
    """(top-level packages imported, companion modules imported as paths)."""
    roots, ours = set(), set()
    for node in module_level(ast.parse(path.read_text(), str(path))):
        names = []
        if isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names = [node.module] + [f"{node.module}.{alias.name}" for alias in node.names]
        for name in names:
            roots.add(name.split(".")[0])
            if name.startswith("companion."):
                ours.add(name.removeprefix("companion.").replace(".", "/"))
    return roots, ours


def module_file(name: str) -> Path | None:
    for candidate in (ROOT / "companion" / f"{name}.py", ROOT / "companion" / name / "__init__.py"):
        if candidate.exists():
            return candidate
    return None


@pytest.mark.parametrize("module", CORE)
def test_core_module_and_what_it_imports_touch_no_io_clock_or_mavlink(module):
    seen, todo = set(), [module]
    while todo:
        name = todo.pop()
        path = module_file(name)
        if name in seen or path is None:
            continue          # `from companion.x import y` where y is a name, not a module
        seen.add(name)
        roots, ours = imports(path)
        assert not (roots & FORBIDDEN), f"companion/{name} (imported by {module}) imports {roots & FORBIDDEN}"
        todo += ours
    assert module in seen, f"companion/{module}.py is missing"


def test_companion_never_imports_sim_but_for_the_app_and_its_shells():
    for path in (ROOT / "companion").rglob("*.py"):
        if path.parent.name in ("app", "cli"):
            continue
        tree = ast.parse(path.read_text(), str(path))
        anywhere = {alias.name.split(".")[0] for node in ast.walk(tree) if isinstance(node, ast.Import)
                    for alias in node.names}
        anywhere |= {node.module.split(".")[0] for node in ast.walk(tree)
                     if isinstance(node, ast.ImportFrom) and node.module and node.level == 0}
        assert "sim" not in anywhere, path
