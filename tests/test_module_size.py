"""No function of the package is longer than MAX_LINES, numba kernels aside."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "src" / "rliac"

MAX_LINES = 120
"""Longest function, ``def`` line to last line (docstring included)."""

NUMBA_DECORATORS = {"njit", "jit", "numba.njit", "numba.jit"}
"""Decorators of numba kernels, which stay whole so that numba compiles one loop nest."""

ALLOWED: set[str] = set()
"""``module.py:function`` of longer functions still to be split (none now): an entry
must name a function over the limit (the test fails on a stale entry)."""


def _decorator_name(node: ast.expr) -> str:
    if isinstance(node, ast.Call):
        node = node.func
    return ast.unparse(node)


def _functions(tree: ast.Module):
    """(qualified name, lines, is a numba kernel) of every function and method."""
    stack: list[tuple[ast.AST, str]] = [(n, "") for n in tree.body]
    while stack:
        node, prefix = stack.pop()
        if isinstance(node, ast.ClassDef):
            stack += [(n, f"{prefix}{node.name}.") for n in node.body]
        elif isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
            numba = any(_decorator_name(d) in NUMBA_DECORATORS for d in node.decorator_list)
            yield f"{prefix}{node.name}", node.end_lineno - node.lineno + 1, numba
            stack += [(n, f"{prefix}{node.name}.") for n in node.body]
        else:
            stack += [(n, prefix) for n in ast.iter_child_nodes(node)]


def _long_functions() -> dict[str, int]:
    out = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
        for name, lines, numba in _functions(tree):
            if lines > MAX_LINES and not numba:
                out[f"{path.relative_to(PACKAGE).as_posix()}:{name}"] = lines
    return out


def test_no_function_is_longer_than_the_limit():
    too_long = {k: n for k, n in _long_functions().items() if k not in ALLOWED}
    assert not too_long, f"functions over {MAX_LINES} lines (split them): {too_long}"


def test_the_allow_list_holds_only_long_functions():
    stale = sorted(ALLOWED - set(_long_functions()))
    assert not stale, f"no longer over {MAX_LINES} lines, remove from ALLOWED: {stale}"


@pytest.mark.parametrize(
    ("source", "found"),
    [
        ("def f():\n" + "    x = 1\n" * MAX_LINES, {"f": MAX_LINES + 1}),
        ("def f():\n" + "    x = 1\n" * (MAX_LINES - 1), {}),
        ("class C:\n    def m(self):\n" + "        x = 1\n" * MAX_LINES, {"C.m": MAX_LINES + 1}),
        ("@numba.njit(cache=True)\ndef k():\n" + "    x = 1\n" * MAX_LINES, {}),
        ("@njit\ndef k():\n" + "    x = 1\n" * MAX_LINES, {}),
        ("@functools.cache\ndef g():\n" + "    x = 1\n" * MAX_LINES, {"g": MAX_LINES + 1}),
        ("if True:\n    def h():\n" + "        x = 1\n" * MAX_LINES, {"h": MAX_LINES + 1}),
    ],
)
def test_long_functions_are_found(source, found):
    funcs = {n: lines for n, lines, numba in _functions(ast.parse(source)) if not numba}
    assert {n: lines for n, lines in funcs.items() if lines > MAX_LINES} == found
