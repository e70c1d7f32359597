"""The fit's compiled programs, traced once per machine: a store of exported programs.

JAX's persistent compilation cache keeps the *compiled* programs on disk, but every new
process still traces and lowers each jitted function before it can look the compiled one
up: for one small fit that was 5 s of tracing and 2.4 s of lowering out of a 10.8 s warm
run (``cProfile`` of ``betaverify fit``, measured while writing this). With a store
folder set (:func:`enable`, which ``betaverify fit`` does next to the compilation cache),
each program of the fit's solver loop (a chunk of solver steps, the bound test, foot
points, the final statistics) is exported with :mod:`jax.export` the first time its key
is met and serialised to ``<folder>/<key>.jaxexport``; later processes deserialise it
(milliseconds) and call it, so only the compilation remains, which the persistent cache
then serves.

The key is a SHA-256 of the program's name, its static choices (the problem's mode,
sizes and flags, the solver's options, the chunk length), the shapes and dtypes of its
arguments, the versions of JAX and jaxlib and a digest of the source of the
``betaverify`` package: a change to any of them is a new program, never a stale one. A
file that cannot be read or deserialised is replaced. Without a folder (a library user
who did not call :func:`enable`) the jitted functions are called directly, as before.
Export needs ``flatbuffers``; without it, or for a program that cannot be exported, the
jitted function is called directly too (the store is a speed-up, never a requirement).
"""

from __future__ import annotations

import hashlib
import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

import jax
import numpy as np

from ..files import write_atomic
from .problem import Data

__all__ = ["call", "enable", "folder", "program_key"]

_FOLDER: Path | None = None
#: key -> the callable serving it in this process (exported and deserialised, or jitted).
_LOADED: dict[str, Callable] = {}
_SOURCE_DIGEST: str | None = None

jax.export.register_namedtuple_serialization(Data, serialized_name="betaverify.fit.problem.Data")


def enable(path: str | os.PathLike | None) -> Path | None:
    """Store exported programs in ``path`` (created if missing); ``None`` turns the store off.

    Returns:
        The folder in use, or ``None`` (off, or the folder cannot be made).
    """
    global _FOLDER
    if path is None:
        _FOLDER = None
        return None
    try:
        Path(path).mkdir(parents=True, exist_ok=True)
    except OSError:
        _FOLDER = None
        return None
    _FOLDER = Path(path)
    return _FOLDER


def folder() -> Path | None:
    """The store's folder, or ``None`` when it is off."""
    return _FOLDER


def _source_digest() -> str:
    global _SOURCE_DIGEST
    if _SOURCE_DIGEST is None:
        package = Path(__file__).resolve().parents[1]
        digest = hashlib.sha256()
        for file in sorted(package.rglob("*.py")):
            digest.update(file.relative_to(package).as_posix().encode())
            digest.update(file.read_bytes())
        import jaxlib

        digest.update(f"jax {jax.__version__} jaxlib {jaxlib.__version__}".encode())
        _SOURCE_DIGEST = digest.hexdigest()
    return _SOURCE_DIGEST


def _specs(args) -> Any:
    return jax.tree.map(lambda a: jax.ShapeDtypeStruct(a.shape, a.dtype), args)


def program_key(name: str, static: Any, args) -> str:
    """The store key of program ``name`` with static choices ``static`` (its ``repr`` is
    hashed) on arguments shaped like ``args`` (see the module docstring)."""
    specs = _specs(args)
    text = f"{name}\n{static!r}\n{jax.tree.structure(specs)}\n{jax.tree.leaves(specs)}\n{_source_digest()}"
    return hashlib.sha256(text.encode()).hexdigest()[:32]


def _exported(key: str, fn: Callable, args) -> Callable:
    """The exported program of ``key``: read from the store, or traced, exported and written."""
    path = _FOLDER / f"{key}.jaxexport"
    exported = None
    try:
        exported = jax.export.deserialize(bytearray(path.read_bytes()))
    except Exception:  # missing, truncated or foreign: export again and (re)write it
        pass
    if exported is None:
        exported = jax.export.export(jax.jit(fn))(*_specs(args))
        try:
            write_atomic(path, bytes(exported.serialize()))
        except OSError:
            pass  # a read-only store still serves this process
    # Jitted: Exported.call lowers (and looks up the compiled program) on every call.
    return jax.jit(exported.call)


def call(name: str, static: Any, fn: Callable, *args):
    """``fn(*args)``, through the store when it is enabled.

    Args:
        name: the program's name (part of the key).
        static: everything ``fn`` closes over that shapes the program (part of the key).
        fn: a function of arrays (pytrees of arrays, :class:`~betaverify.fit.problem.Data`)
            returning arrays.
        args: its arguments.
    """
    # Host arrays: a result of the previous program (a committed device array) and a NumPy
    # array of the same shape are different jit cache entries, i.e. a second compile.
    args = jax.tree.map(np.asarray, args)
    if _FOLDER is None:
        return fn(*args)
    key = program_key(name, static, args)
    program = _LOADED.get(key)
    if program is None:
        try:
            program = _exported(key, fn, args)
        except Exception:  # no flatbuffers, or a program export cannot serialise: trace it here
            program = jax.jit(fn)
        _LOADED[key] = program
    return program(*args)
