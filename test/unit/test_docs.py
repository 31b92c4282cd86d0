"""Nothing of the reference is lost: every key of config/*.yaml is documented (as `key`) in the
README or in docs/*.md, and every node script is named in the README's map."""
import pathlib

import pytest
import yaml

REPO = pathlib.Path(__file__).resolve().parents[2]
DOCS = [REPO / "README.md"] + sorted((REPO / "docs").glob("*.md"))


def documented():
    return "\n".join(p.read_text() for p in DOCS)


def keys(data):
    """Every key of a parsed YAML file; a dock database's root and dock ids aside (they are
    names, not parameters)."""
    out = set()
    if isinstance(data, dict) and isinstance(data.get("docks"), dict):
        for values in data["docks"].values():
            out |= set(values or {})
        return out
    stack = [data]
    while stack:
        d = stack.pop()
        if isinstance(d, dict):
            out |= set(d)
            stack.extend(d.values())
    return out


@pytest.mark.parametrize("path", sorted((REPO / "config").glob("*.yaml")), ids=lambda p: p.name)
def test_every_config_key_is_documented(path):
    text = documented()
    missing = sorted(k for k in keys(yaml.safe_load(path.read_text()) or {})
                     if "`%s`" % k not in text)
    assert not missing, "%s: undocumented keys %s" % (path.name, missing)


def test_the_readme_names_every_node():
    readme = (REPO / "README.md").read_text()
    for script in sorted((REPO / "scripts").iterdir()):
        assert "`%s`" % script.name in readme, script.name
