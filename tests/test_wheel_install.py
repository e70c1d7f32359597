"""The wheel works on its own (#31): built from the project's sources, installed into a fresh
virtual environment and run from a folder outside the checkout, ``list`` and ``check`` find
the project folders the wheel ships inside the package (betaverify/_project, pyproject.toml)
and ``report`` will not write into site-packages; run from inside a checkout, the checkout
is still the root.

Fast and offline: the build runs on a copy of the sources (nothing is built in the checkout),
with this environment's setuptools when it can build the wheel (else pip builds it in an
isolated environment, as ``pip install .`` does), and the fresh environment gets no
dependencies: it sees this environment's site-packages through a ``.pth`` file, written after
the install (pip must not take this environment's editable betaverify for the one to install).
"""

from __future__ import annotations

import importlib.metadata
import json
import os
import shutil
import subprocess
import sys
import sysconfig
import tomllib
import zipfile
from pathlib import Path

from packaging.version import Version

from .conftest import ROOT

TIMEOUT = 600


def _copy_sources(target: Path) -> None:
    """What the build reads: pyproject.toml, the readme, the package and the folders
    pyproject.toml maps into it."""
    config = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))
    folders = {"betaverify", *config["tool"]["setuptools"]["package-dir"].values()}
    target.mkdir()
    for name in ("pyproject.toml", config["project"]["readme"]):
        shutil.copy2(ROOT / name, target / name)
    for folder in sorted(folders):
        shutil.copytree(ROOT / folder, target / folder, ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))


def _builds_here() -> bool:
    """Whether this environment can build the wheel without an isolated build environment:
    setuptools as recent as pyproject.toml asks, with a bdist_wheel (its own from 70.1, else
    the wheel package)."""
    try:
        setuptools = Version(importlib.metadata.version("setuptools"))
    except importlib.metadata.PackageNotFoundError:
        return False
    if setuptools < Version("68"):  # pyproject.toml: requires = ["setuptools>=68"]
        return False
    try:
        importlib.metadata.version("wheel")
    except importlib.metadata.PackageNotFoundError:
        return setuptools >= Version("70.1")
    return True


def _run(argv: list[str], cwd: Path, env: dict[str, str] | None = None) -> subprocess.CompletedProcess:
    return subprocess.run(argv, cwd=cwd, env=env, capture_output=True, text=True, timeout=TIMEOUT)


def _ok(done: subprocess.CompletedProcess) -> str:
    assert done.returncode == 0, f"{done.args}: exit {done.returncode}\n{done.stdout}\n{done.stderr}"
    return done.stdout


def test_the_installed_wheel_lists_and_checks_outside_a_checkout(tmp_path):
    src, dist, venv, elsewhere = tmp_path / "src", tmp_path / "dist", tmp_path / "venv", tmp_path / "elsewhere"
    _copy_sources(src)
    isolation = ["--no-build-isolation"] if _builds_here() else []
    _ok(_run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", *isolation, "-w", str(dist), str(src)], tmp_path))
    (wheel,) = dist.glob("betaverify-*.whl")

    # Everything the commands read is in the wheel: the package's modules (the package list in
    # pyproject.toml is written out; a subpackage left out of it would be missing here), py.typed,
    # and the project folders, laid out as in the checkout.
    names = set(zipfile.ZipFile(wheel).namelist())
    expected = {f"betaverify/{p.relative_to(ROOT / 'betaverify').as_posix()}"
                for p in (ROOT / "betaverify").rglob("*.py") if "__pycache__" not in p.parts}
    expected.add("betaverify/py.typed")
    for folder, pattern in (("papers", "*.toml"), ("derivations", "*.py"), ("proofs", "*.py"), ("experiments", "figures_*.py")):
        expected |= {f"betaverify/_project/{folder}/{p.relative_to(ROOT / folder).as_posix()}"
                     for p in (ROOT / folder).rglob(pattern) if "__pycache__" not in p.parts}
    expected |= {"betaverify/_project/experiments/mutation_survivors.toml", "betaverify/_project/reports/claims.json"}
    assert not expected - names, f"missing from {wheel.name}: {sorted(expected - names)}"

    _ok(_run([sys.executable, "-m", "venv", "--without-pip", str(venv)], tmp_path))
    python = venv / ("Scripts/python.exe" if os.name == "nt" else "bin/python")
    command = venv / ("Scripts/betaverify.exe" if os.name == "nt" else "bin/betaverify")
    _ok(_run([sys.executable, "-m", "pip", "--python", str(python), "install", "-q", "--no-deps", "--no-index", str(wheel)],
             tmp_path))
    site = Path(_ok(_run([str(python), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"], tmp_path)).strip())
    ours = dict.fromkeys([sysconfig.get_paths()["purelib"], sysconfig.get_paths()["platlib"]])
    (site / "_betaverify_test_dependencies.pth").write_text("".join(f"{path}\n" for path in ours))

    elsewhere.mkdir()
    assert ROOT not in elsewhere.resolve().parents
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME", "VIRTUAL_ENV")}
    env["PYTHONNOUSERSITE"] = "1"

    # The installed copy is what runs, and its folders are the root outside a checkout; inside
    # one, the checkout is.
    where = ("import json, betaverify; from betaverify.claims.registry import INSTALLED_ROOT, find_project_root; "
             "print(json.dumps([betaverify.__file__, str(INSTALLED_ROOT), str(find_project_root())]))")
    module, installed, root = json.loads(_ok(_run([str(python), "-c", where], elsewhere, env)))
    package = site.resolve() / "betaverify"
    assert Path(module).resolve() == package / "__init__.py"
    assert Path(installed) == Path(root) == package / "_project"
    assert (package / "py.typed").is_file()
    assert (package / "_project" / "papers" / "bd85.toml").is_file()
    *_, root_in_checkout = json.loads(_ok(_run([str(python), "-c", where], ROOT / "derivations", env)))
    assert Path(root_in_checkout) == ROOT

    listed = _ok(_run([str(command), "list"], elsewhere, env)).splitlines()
    bd85 = [line.split()[0] for line in listed if line.startswith("BD85:")]
    assert bd85 and any(line.startswith("BB83:") for line in listed), listed
    assert any(line.split()[1] != "unchecked" for line in listed), "the lock was not read"

    out = _ok(_run([str(command), "check", "--only", "BD85:*"], elsewhere, env))
    lock = package / "_project" / "reports" / "claims.json"
    assert f"{len(bd85)} claims checked" in out and f"all agree with {lock}" in out, out

    refused = _run([str(command), "report"], elsewhere, env)
    assert refused.returncode == 2, refused.stdout + refused.stderr
    assert "--out DIR" in refused.stderr and not refused.stdout
