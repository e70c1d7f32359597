"""Collecting claims by path, the way pytest collects tests.

Every ``*.py`` file under the claim folders (``derivations/`` and ``proofs/``
of the project, plus any folder given) whose name does not start with ``_`` is
imported, and every module-level :class:`~betaverify.claims.model.Claim` in it,
or in a module-level list ``CLAIMS``, is registered. Two claims with one id is
an error naming both files.
"""

from __future__ import annotations

import dataclasses
import importlib.util
import re
import sys
from collections.abc import Iterable, Sequence
from pathlib import Path

from .model import Claim

__all__ = ["CLAIM_FOLDERS", "INSTALLED_ROOT", "RegistryError", "claim_module", "collect", "find_project_root", "natural_key"]

CLAIM_FOLDERS = ("derivations", "proofs")


class RegistryError(ValueError):
    """A claim module cannot be collected, or two claims share an id."""


def find_project_root(start: Path | None = None) -> Path:
    """The betaverify project folder: the first of ``start`` (default: the working
    directory) and its parents holding ``papers/`` and ``derivations/``, else the
    checkout the package was installed from (an editable install), else the installed
    copy's own folders (:data:`INSTALLED_ROOT`, in a wheel).

    Raises:
        RegistryError: if no such folder exists.
    """
    here = (start or Path.cwd()).resolve()
    candidates = [here, *here.parents, Path(__file__).resolve().parents[2], INSTALLED_ROOT]
    for folder in candidates:
        if (folder / "papers").is_dir() and (folder / "derivations").is_dir():
            return folder
    raise RegistryError(
        f"no betaverify project (a folder with papers/ and derivations/) at or above {here}; use --root"
    )


#: The project folders a wheel ships inside the package (papers/, derivations/, proofs/,
#: experiments/, reports/claims.json; pyproject.toml maps them there): the root of an
#: installed copy used outside a checkout. It lies in site-packages, so nothing is written
#: there (``report`` needs ``--out``). A checkout has no such folder.
INSTALLED_ROOT = Path(__file__).resolve().parents[1] / "_project"


def _module_name(path: Path, root: Path) -> str:
    try:
        rel = path.resolve().relative_to(root.resolve())
    except ValueError:
        rel = Path(path.name)
    parts = [p.replace("-", "_") for p in rel.with_suffix("").parts]
    return "betaverify_claims." + ".".join(parts)


def _import(path: Path, root: Path):
    name = _module_name(path, root)
    if name in sys.modules and getattr(sys.modules[name], "__file__", None) == str(path):
        return sys.modules[name]
    spec = importlib.util.spec_from_file_location(name, path)
    if spec is None or spec.loader is None:
        raise RegistryError(f"{path}: cannot be imported")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    try:
        spec.loader.exec_module(module)
    except Exception as exc:  # a broken claim module must name itself, not crash the CLI
        del sys.modules[name]
        raise RegistryError(f"{path}: failed to import ({type(exc).__name__}: {exc})") from exc
    return module


def claim_module(path: Path, root: Path):
    """The claim module at ``path`` as :func:`collect` imports it (the same module object, so
    code that reuses a claim's derivations, such as a figure, shares its caches).

    Raises:
        RegistryError: if the module cannot be imported.
    """
    return _import(Path(path), Path(root))


def _claims_in(module) -> Iterable[Claim]:
    seen: set[int] = set()
    for value in vars(module).values():
        if isinstance(value, Claim) and id(value) not in seen:
            seen.add(id(value))
            yield value
    for value in getattr(module, "CLAIMS", ()):
        if not isinstance(value, Claim):
            raise RegistryError(f"{module.__file__}: CLAIMS holds {value!r}, not a Claim")
        if id(value) not in seen:
            seen.add(id(value))
            yield value


def claims_in_file(path: Path, root: Path) -> list[Claim]:
    """The claims one module registers, each naming ``path`` as its module.

    Raises:
        RegistryError: if the module cannot be imported.
    """
    return [dataclasses.replace(item, module=str(path)) for item in _claims_in(_import(Path(path), Path(root)))]


def collect(root: Path, folders: Sequence[str | Path] = CLAIM_FOLDERS) -> list[Claim]:
    """Import the claim modules under ``root/<folder>`` and return their claims by id.

    Raises:
        RegistryError: on an import failure or a duplicate claim id.
    """
    root = Path(root)
    by_id: dict[str, Claim] = {}
    for folder in folders:
        base = root / folder
        if not base.is_dir():
            continue
        for path in sorted(base.rglob("*.py")):
            if any(part.startswith(("_", ".")) for part in path.relative_to(base).parts):
                continue
            for item in claims_in_file(path, root):
                if item.id in by_id:
                    raise RegistryError(
                        f"claim {item.id} is registered twice: in {by_id[item.id].module} and in {path}"
                    )
                by_id[item.id] = item
    return [by_id[k] for k in sorted(by_id, key=natural_key)]


def natural_key(claim_id: str) -> tuple:
    """Sort ids as people read them: ``BB83:E7`` before ``BB83:E17``."""
    return tuple(int(part) if part.isdigit() else part.lower() for part in re.split(r"(\d+)", claim_id))
