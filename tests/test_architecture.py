"""The architecture holds (DESIGN.md, 'Functional core, imperative shell').

Imports: the contracts in pyproject.toml ([tool.importlinter], what each
package's docstring says it may import) are checked by import-linter, which
sees function-level imports too. `make test` runs `lint-imports` first; this
test runs the same check so a plain pytest run catches a broken contract.

Calls: import-linter cannot see a call, so a small AST walk checks that the
pure packages (companion.core, companion.animals) call no file, OS, clock or
socket function: no open(), no pathlib file access, nothing of os / shutil /
tempfile / io / glob, nothing of time or socket.
"""

from __future__ import annotations

import ast
import logging
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest
from importlinter.cli import lint_imports

ROOT = Path(__file__).resolve().parents[1]
PURE_PACKAGES = ("core", "animals")
PURE_MODULES = sorted(path.relative_to(ROOT).as_posix() for pkg in PURE_PACKAGES
                      for path in (ROOT / "companion" / pkg).glob("*.py"))

IO_BUILTINS = {"open", "input"}
# Anything called through these modules touches files, the OS, the clock or the network.
IO_MODULES = {"os", "shutil", "tempfile", "io", "glob", "pathlib", "time", "socket", "subprocess",
              "select", "selectors", "signal", "threading", "asyncio"}
# pathlib.Path methods that touch the file system (a method of that name on
# anything counts: the pure core has no business with such a name either).
PATH_METHODS = {"open", "read_text", "write_text", "read_bytes", "write_bytes", "exists", "is_file", "is_dir",
                "iterdir", "glob", "rglob", "stat", "lstat", "mkdir", "rmdir", "unlink", "touch", "rename",
                "chmod", "resolve", "samefile", "expanduser", "home", "cwd", "symlink_to", "readlink",
                "hardlink_to", "absolute"}


def _root_name(node: ast.expr) -> str | None:
    while isinstance(node, ast.Attribute):
        node = node.value
    return node.id if isinstance(node, ast.Name) else None


def io_calls(source: str, filename: str = "<source>") -> list[str]:
    """'line: call' for every call in `source` that does I/O or reads the clock."""
    found = []
    for node in ast.walk(ast.parse(source, filename)):
        if not isinstance(node, ast.Call):
            continue
        func = node.func
        if isinstance(func, ast.Name) and func.id in IO_BUILTINS:
            found.append((node.lineno, f"{func.id}()"))
        elif isinstance(func, ast.Attribute):
            if _root_name(func) in IO_MODULES:
                found.append((node.lineno, f"{ast.unparse(func)}()"))
            elif func.attr in PATH_METHODS:
                found.append((node.lineno, f".{func.attr}()"))
    return [f"{line}: {call}" for line, call in sorted(found)]


def test_the_import_contracts_hold():
    with logging_left_as_it_was():
        result = lint_imports(config_filename=str(ROOT / "pyproject.toml"), no_cache=True, no_logo=True)
    assert result == 0, "an import breaks a contract of pyproject.toml [tool.importlinter] (see the report above)"


@contextmanager
def logging_left_as_it_was() -> Iterator[None]:
    """import-linter's CLI configures logging (logging.config: every logger
    that exists is disabled, the root's level raised), and the tests that run
    after this one in the same process read the companion's log records."""
    root_level, root_handlers = logging.root.level, list(logging.root.handlers)
    loggers = [lg for lg in logging.root.manager.loggerDict.values() if isinstance(lg, logging.Logger)]
    disabled = [lg.disabled for lg in loggers]
    try:
        yield
    finally:
        logging.root.setLevel(root_level)
        logging.root.handlers[:] = root_handlers
        for lg, was in zip(loggers, disabled):
            lg.disabled = was


@pytest.mark.parametrize("module", PURE_MODULES)
def test_pure_module_calls_no_file_os_clock_or_socket_function(module):
    path = ROOT / module
    assert io_calls(path.read_text(encoding="utf-8"), str(path)) == []


def test_the_call_check_sees_each_kind_of_io():
    source = """
def shell(path, now):
    open(path)
    path.read_text()
    Path(path).exists()
    os.path.join("a", "b")
    os.listdir(".")
    time.monotonic()
    socket.socket()
    shutil.copy(path, path)
    return max(now, 0.0), "a.b".replace(".", "_"), dataclasses.replace(now)
"""
    assert [line.split(": ", 1)[1] for line in io_calls(source)] == [
        "open()", ".read_text()", ".exists()", "os.path.join()", "os.listdir()", "time.monotonic()",
        "socket.socket()", "shutil.copy()"]


def test_the_pure_packages_are_all_checked():
    assert "companion/core/node.py" in PURE_MODULES and "companion/core/config.py" in PURE_MODULES
    assert any(m.startswith("companion/animals/") for m in PURE_MODULES)
