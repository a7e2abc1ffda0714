"""Small modules with one job each: no module over 400 lines and no function
over 80 lines in the product (companion/, sim/), except the documented hot
paths, whose docstrings say "Hot path" and why they are one function."""

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MAX_MODULE_LINES = 400
MAX_FUNCTION_LINES = 80
GENERATED = {ROOT / "companion" / "mavlink" / "dialect.py"}


def product_modules():
    for package in ("companion", "sim"):
        for path in sorted((ROOT / package).rglob("*.py")):
            if path not in GENERATED:
                yield path


def test_no_module_is_over_400_lines():
    long = {str(p.relative_to(ROOT)): n for p in product_modules()
            if (n := len(p.read_text().splitlines())) > MAX_MODULE_LINES}
    assert not long, f"split these modules by job: {long}"


def test_no_function_is_over_80_lines_but_documented_hot_paths():
    long = {}
    for path in product_modules():
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                lines = node.end_lineno - node.lineno + 1
                hot = "Hot path" in (ast.get_docstring(node) or "")
                if lines > MAX_FUNCTION_LINES and not hot:
                    long[f"{path.relative_to(ROOT)}:{node.lineno} {node.name}"] = lines
    assert not long, f"split these functions: {long}"
