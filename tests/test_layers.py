"""The package's layers (docs/architecture.md, "Layers"): which package may import which, and
that the physics writes no files. Imports inside functions count."""

import ast
import re
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "src" / "endoforce"

#: The flat modules every layer may import: parameters, registries, result vocabulary, the
#: disk integrals, JSON-ready values, the generic cache and the damped Newton.
BASE = {"endoforce", "endoforce.params", "endoforce.choices", "endoforce.results",
        "endoforce.disk", "endoforce.jsonio", "endoforce.cache", "endoforce.newton"}

#: layer -> the layers it may import besides BASE and itself.
ALLOWED = {
    "endoforce.forces": set(),
    "endoforce.shapes": {"endoforce.forces"},
    "endoforce.actin": set(),
    "endoforce.inverse": {"endoforce.actin"},
    "endoforce.study": {"endoforce.forces", "endoforce.shapes", "endoforce.actin",
                        "endoforce.inverse"},
    "endoforce.app": {"endoforce.forces", "endoforce.shapes", "endoforce.actin",
                      "endoforce.inverse", "endoforce.study"},
}
#: The flat modules outside the layers, and what they may import (the console entry runs the
#: application).
FLAT = {"endoforce.entry": {"endoforce.app"}}

#: Calls that write files; none of them may appear in the physics layers.
WRITES = re.compile(r"\.(write_text|write_bytes|savetxt|savefig|mkdir|to_csv|to_netcdf)\(|"
                    r"\bnp\.save|\bwrite_json|open\([^)]*[\"'][wax]")
PHYSICS = ("forces", "shapes", "actin", "inverse")


def _module(path: Path) -> str:
    rel = path.relative_to(PACKAGE.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _imported(path: Path) -> set[str]:
    names = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module)
            names.update(f"{node.module}.{a.name}" for a in node.names)
    return {n for n in names if n == "endoforce" or n.startswith("endoforce.")}


def _layer(name: str) -> str | None:
    for layer in ALLOWED:
        if name == layer or name.startswith(layer + "."):
            return layer
    return None


def _modules() -> list[Path]:
    return sorted(PACKAGE.rglob("*.py"))


def _known(name: str) -> bool:
    """Whether ``name`` is a module or package of endoforce (not a name inside one)."""
    rel = Path(*name.split("."))
    return (PACKAGE.parent / rel).with_suffix(".py").exists() or (PACKAGE.parent / rel).is_dir()


@pytest.mark.parametrize("path", _modules(), ids=lambda p: _module(p))
def test_each_module_imports_only_the_layers_below_it(path):
    me = _module(path)
    layer = _layer(me)
    allowed = BASE | ({layer} | ALLOWED[layer] if layer else FLAT.get(me, set()))
    bad = sorted(n for n in _imported(path) if _known(n) and n not in BASE
                 and not any(n == a or n.startswith(a + ".") for a in allowed))
    assert not bad, f"{me} ({layer or 'flat'}) imports {bad}"


def test_every_flat_module_is_a_base_or_declared_one():
    flat = {_module(p) for p in PACKAGE.glob("*.py")}
    assert flat <= BASE | set(FLAT), sorted(flat - BASE - set(FLAT))
    assert len(flat) <= 12


@pytest.mark.parametrize("layer", PHYSICS)
def test_the_physics_writes_no_files(layer):
    writers = {_module(p): m.group(0) for p in (PACKAGE / layer).rglob("*.py")
               if (m := WRITES.search(p.read_text()))}
    assert not writers, f"physics modules that write files: {writers}"


def test_the_rules_catch_a_forbidden_import(tmp_path):
    fake = tmp_path / "x.py"
    fake.write_text("def f():\n    from endoforce.app.plots import forces_figure\n")
    assert "endoforce.app.plots" in _imported(fake)
    assert WRITES.search("np.savetxt(path, a)") and WRITES.search("open(p, 'w')")
