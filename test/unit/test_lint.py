"""pyflakes over the package's Python: src/, the Python scripts of scripts/ (no .py suffix:
found by their shebang), test/ and tools/. Any message fails: unused and undefined names,
redefinitions, names used only in type comments (pyflakes 3 and later no longer read those:
annotate instead)."""
import io
import pathlib

from pyflakes import api, reporter

ROOT = pathlib.Path(__file__).resolve().parents[2]
TREES = ("src", "test", "tools")  # every *.py below these
SCRIPTS = ROOT / "scripts"        # every file here whose first line names python


def python_files():
    files = sorted(p for tree in TREES for p in (ROOT / tree).rglob("*.py"))
    for p in sorted(SCRIPTS.iterdir()):
        if p.is_file() and b"python" in p.read_bytes().split(b"\n", 1)[0]:
            files.append(p)
    return files


def test_the_file_selection_covers_the_scripts_and_the_trees():
    files = python_files()
    assert any(p.parent == SCRIPTS for p in files)
    for tree in TREES:
        assert any(ROOT / tree in p.parents for p in files), tree
    assert pathlib.Path(__file__).resolve() in files


def test_pyflakes_finds_nothing():
    out, err = io.StringIO(), io.StringIO()
    report = reporter.Reporter(out, err)
    count = sum(api.checkPath(str(p), report) for p in python_files())
    messages = (out.getvalue() + err.getvalue()).replace(str(ROOT) + "/", "")
    assert count == 0 and not messages.strip(), "pyflakes:\n" + messages
