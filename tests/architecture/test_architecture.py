"""The shape of the source tree (issue 19's targets): no import cycles between files, no
module-level mutable state in the keeper's modules, no file on the keeper's path over 500
lines. Static scans; the scanners are tested on small made-up trees first."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

from tests.architecture import scan

KEEPER_PACKAGES = ("behavior", "modeling", "perception", "motion")
KEEPER_PATH = (*KEEPER_PACKAGES, "agent.py")
MAX_LINES = 500


def test_cycle_finder_finds_a_cycle_and_only_it():
    g = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}, "e": set()}
    assert scan.cycles(g) == [["a", "b", "c"]]
    assert scan.cycles({"a": {"b"}, "b": set()}) == []


def test_import_scan_sees_lazy_imports_but_not_type_checking_ones(tmp_path):
    tree = ast.parse(
        "from typing import TYPE_CHECKING\n"
        "import goalie.x\n"
        "from goalie.pkg import sub, name\n"
        "if TYPE_CHECKING:\n    from goalie.typed import T\n"
        "def f():\n    from goalie.lazy import g\n"
    )
    got = scan._imports(tree, "goalie.me", False)
    mods = [m for m, _ in got]
    assert "goalie.x" in mods and "goalie.lazy" in mods and "goalie.pkg" in mods
    assert "goalie.typed" not in mods


def test_no_import_cycles_between_files():
    found = scan.cycles(scan.import_graph())
    assert found == [], "import cycles: " + "; ".join(" <-> ".join(c) for c in found)


def test_mutable_state_scan_flags_containers_and_globals(tmp_path):
    p = tmp_path / "m.py"
    p.write_text(
        "from types import MappingProxyType\n"
        "A = [1]\nB: dict[str, int] = {}\nC = set()\n"
        "OK = (1, 2)\nOK2 = MappingProxyType({'a': 1})\nOK3 = frozenset({1})\n"
        "__all__ = ['A']\n"
        "def f():\n    global A\n    A = []\n    local = {}\n"
    )
    found = scan.module_mutable_state(p)
    assert [f.split(" ", 1)[0] for f in found] == ["m.py:2", "m.py:3", "m.py:4", "m.py:10"]


@pytest.mark.parametrize("package", KEEPER_PACKAGES)
def test_no_module_level_mutable_state(package):
    found = [
        f"{path.relative_to(scan.SRC)}: {what}"
        for path in scan.source_files(f"goalie.{package}").values()
        for what in scan.module_mutable_state(path)
    ]
    assert found == []


def _keeper_path_files() -> list[Path]:
    root = scan.SRC / "goalie"
    out: list[Path] = []
    for part in KEEPER_PATH:
        p = root / part
        out += sorted(p.rglob("*.py")) if p.is_dir() else [p]
    return out


def test_no_file_on_the_keepers_path_over_500_lines():
    files = _keeper_path_files()
    assert len(files) > 50  # the scan found the tree
    long = {
        str(p.relative_to(scan.SRC)): n
        for p in files
        if (n := len(p.read_text().splitlines())) > MAX_LINES
    }
    assert long == {}
