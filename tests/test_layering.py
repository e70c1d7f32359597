"""The package's import layering (DESIGN.md): every import of one part of ``betaverify`` by
another goes down the layers, never up or across; exact mathematics knows nothing of verdicts."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "betaverify"

#: Each top-level module or subpackage and its layer; an import must name a lower layer.
LAYERS = {
    "files": 0, "tables": 0, "svgpath": 0, "interrupt": 0, "progress": 0,
    "claims": 1, "symbolic": 1,
    "report": 2, "checks": 2, "numeric": 2,
    "render": 3, "fit": 3,
    "cli": 4,
    "launch": 5,
    "__main__": 6,
}


def imported_parts(path: Path, package: Path = PACKAGE) -> set[str]:
    """The top-level parts of the package that the module at ``path`` imports, lazily or not."""
    rel = path.relative_to(package)
    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom) and node.level:
            base = list(rel.parts[:-1])[: len(rel.parts) - node.level] if node.level > 1 else list(rel.parts[:-1])
            parts = base + (node.module.split(".") if node.module else [])
            found |= {parts[0]} if parts else {alias.name for alias in node.names}
        elif isinstance(node, ast.ImportFrom) and (node.module or "").startswith("betaverify."):
            found.add(node.module.split(".")[1])
        elif isinstance(node, ast.Import):
            found |= {a.name.split(".")[1] for a in node.names if a.name.startswith("betaverify.")}
    return {part.removesuffix(".py") for part in found}


def check_layers(path: Path, package: Path = PACKAGE) -> None:
    own = path.relative_to(package).parts[0].removesuffix(".py")
    assert own in LAYERS, f"{own}: give this new part of the package a layer in LAYERS"
    for part in imported_parts(path, package) - {own}:
        assert part in LAYERS, part
        assert LAYERS[part] < LAYERS[own], f"{path.relative_to(package)} imports {part} (layer {LAYERS[part]} >= {LAYERS[own]})"


@pytest.mark.parametrize("path", sorted(PACKAGE.rglob("*.py")), ids=lambda p: str(p.relative_to(PACKAGE)))
def test_imports_go_down_the_layers(path):
    if path == PACKAGE / "__init__.py":
        assert imported_parts(path) == set()  # the package itself imports none of its parts
        return
    check_layers(path)


def test_the_layering_test_sees_an_upward_import(tmp_path):
    # The check can fail: an exact-math module that imports the claim model is caught.
    module = tmp_path / "betaverify" / "symbolic" / "identity.py"
    module.parent.mkdir(parents=True)
    module.write_text("from ..claims.model import Outcome\nimport betaverify.report\n")
    assert imported_parts(module, tmp_path / "betaverify") == {"claims", "report"}
    with pytest.raises(AssertionError, match="imports (claims|report)"):
        check_layers(module, tmp_path / "betaverify")
