"""The package's layout as docs/architecture.md describes it: a few shared modules at the top of
src/autocharge/, the rest in concern subpackages; modules and functions a reader can take in;
each class, constant and type name defined once (an import brings a name, it never copies it)."""
import ast
import os

import pytest

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
SRC = os.path.join(ROOT, "src", "autocharge")
MAX_TOP_MODULES = 8      # modules directly in src/autocharge/ (besides __init__.py)
MAX_MODULE_LINES = 450   # [lines] of one module
MAX_FUNCTION_LINES = 60  # [lines] of one function or method, docstring included
SUBPACKAGES = ("analysis", "base", "bench", "docking", "perception", "ros", "rosserial", "sim",
               "testing")


def modules():
    """(path relative to src/autocharge, parsed tree, line count) of every module."""
    for root, _, files in sorted(os.walk(SRC)):
        for name in sorted(f for f in files if f.endswith(".py")):
            path = os.path.join(root, name)
            with open(path, encoding="utf-8") as f:
                text = f.read()
            yield os.path.relpath(path, SRC), ast.parse(text), text.count("\n")


def definitions(tree):
    """Names a module defines: its classes (nested ones too) and its module-level constants
    (UPPER_CASE assignments)."""
    for node in ast.walk(tree):
        if isinstance(node, ast.ClassDef):
            yield node.name
    for node in tree.body:
        targets = node.targets if isinstance(node, ast.Assign) else (
            [node.target] if isinstance(node, ast.AnnAssign) else [])
        for target in targets:
            for t in (target.elts if isinstance(target, ast.Tuple) else [target]):
                if isinstance(t, ast.Name) and t.id.isupper():
                    yield t.id


def test_few_modules_at_the_top():
    top = [m for m, _, _ in modules() if os.sep not in m and m != "__init__.py"]
    assert len(top) <= MAX_TOP_MODULES, top


def test_every_subpackage_is_installed():
    with open(os.path.join(ROOT, "setup.py")) as f:
        setup = f.read()
    found = sorted(d for d in os.listdir(SRC)
                   if os.path.isfile(os.path.join(SRC, d, "__init__.py")))
    assert found == sorted(SUBPACKAGES)
    for pkg in found:
        assert '"%s"' % pkg in setup, "setup.py does not install autocharge.%s" % pkg


def test_no_name_defined_twice():
    where = {}
    for path, tree, _ in modules():
        for name in set(definitions(tree)):
            where.setdefault(name, []).append(path)
    twice = {n: p for n, p in where.items() if len(p) > 1}
    assert twice == {}


@pytest.mark.parametrize("path, tree, lines", list(modules()), ids=lambda v: str(v)[:40])
def test_module_and_function_size(path, tree, lines):
    assert lines <= MAX_MODULE_LINES, "%s: %d lines" % (path, lines)
    long = ["%s %d lines" % (node.name, node.end_lineno - node.lineno + 1)
            for node in ast.walk(tree)
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef))
            and node.end_lineno - node.lineno + 1 > MAX_FUNCTION_LINES]
    assert long == [], path
