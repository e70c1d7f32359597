"""The store of exported fit programs (betaverify.fit.programs): the same fit through it, read
back by a later process without tracing, keys that change with what shapes the program."""

from __future__ import annotations

import json

import jax
import numpy as np
import pytest

from betaverify.fit import FitOptions, fit_shape, programs
from tests.test_fit import synthetic


@pytest.fixture
def store(tmp_path, monkeypatch):
    monkeypatch.setattr(programs, "_LOADED", {})
    folder = programs.enable(tmp_path / "programs")
    yield folder
    programs.enable(None)


def fields(r):
    return (r.alpha1, r.alpha2, r.params, r.rms, r.cost, r.iterations, r.termination)


def same(a, b):
    return all(np.array_equal(x, y) for x, y in zip(fields(a), fields(b)))


def test_a_fit_through_the_store_is_the_fit_without_it_and_a_new_process_reads_it_back(store, monkeypatch):
    v, p, t, _, _ = synthetic(0)
    direct = fit_shape(v, p, t)
    stored = fit_shape(v, p, t)  # store enabled by the fixture: exported, written, called
    assert same(direct, stored)
    files = sorted(store.glob("*.jaxexport"))
    assert len(files) >= 3, files  # a chunk of steps, the bound test, the final statistics
    # A later process: nothing loaded yet, and tracing a program for export would fail.
    monkeypatch.setattr(programs, "_LOADED", {})

    def no_export(*args, **kwargs):
        raise AssertionError("a stored program was traced again")

    monkeypatch.setattr(jax.export, "export", no_export)
    again = fit_shape(v, p, t)
    assert same(direct, again)


def test_a_damaged_program_file_is_replaced(store, monkeypatch):
    v, p, t, _, _ = synthetic(0)
    first = fit_shape(v, p, t)
    for file in store.glob("*.jaxexport"):
        file.write_bytes(b"not a program")
    monkeypatch.setattr(programs, "_LOADED", {})
    second = fit_shape(v, p, t)
    assert same(first, second)
    assert all(file.stat().st_size > 1000 for file in store.glob("*.jaxexport"))


def test_keys_change_with_static_choices_shapes_and_source(monkeypatch):
    x = np.zeros(3)
    base = programs.program_key("solve", ("a", 1), (x,))
    assert programs.program_key("solve", ("a", 1), (x,)) == base
    assert programs.program_key("solve", ("a", 2), (x,)) != base
    assert programs.program_key("finish", ("a", 1), (x,)) != base
    assert programs.program_key("solve", ("a", 1), (np.zeros(4),)) != base
    assert programs.program_key("solve", ("a", 1), (np.zeros(3, dtype=np.float32),)) != base
    monkeypatch.setattr(programs, "_SOURCE_DIGEST", "another version of the code")
    assert programs.program_key("solve", ("a", 1), (x,)) != base


#: What a warm ``betaverify fit`` process must not import: the programs come from the store,
#: so neither the solver (optimistix, lineax) nor the exact side (SymPy) is needed.
NOT_IN_A_WARM_FIT = ("optimistix", "lineax", "sympy")

_FIT_AND_LIST_IMPORTS = """
import json, sys
import numpy as np
from betaverify.cli import main
code = main(sys.argv[1:])
# The same problem twice through fit_batch, on the store the command enabled (a library caller
# of fit_batch after enable_compilation_cache): its vmapped programs come from the store too.
from betaverify.fit import FitOptions, fit_batch
v, p, t = (np.loadtxt(sys.argv[i], delimiter=",") for i in ({vertices}, {samples}, {params}))
batch = fit_batch(np.stack([v, v]), np.stack([p, p]), np.stack([t, t]), options=FitOptions())
print(json.dumps([name for name in {names!r} if name in sys.modules]))
sys.exit(code)
"""


def test_a_warm_fit_process_imports_neither_the_solver_nor_sympy(tmp_path):
    """The first process traces and stores the programs (and imports optimistix to do so); a
    second one runs the same fit from the store alone. That is what makes a warm fit fast."""
    import os
    import subprocess
    import sys

    v, p, t, _, _ = synthetic(0)
    files = {"samples": tmp_path / "samples.csv", "vertices": tmp_path / "vertices.csv", "params": tmp_path / "t.txt"}
    np.savetxt(files["samples"], p, delimiter=",")
    np.savetxt(files["vertices"], v, delimiter=",")
    np.savetxt(files["params"], t)
    env = dict(os.environ, BETAVERIFY_JAX_CACHE=str(tmp_path / "cache"))
    code = _FIT_AND_LIST_IMPORTS.format(names=NOT_IN_A_WARM_FIT, samples=2, vertices=4, params=6)  # sys.argv positions below
    imported = []
    for run in range(2):
        out = tmp_path / f"fit{run}.json"
        done = subprocess.run([sys.executable, "-c", code, "fit", str(files["samples"]), "--vertices",
                               str(files["vertices"]), "--params", str(files["params"]), "--out", str(out)],
                              capture_output=True, text=True, env=env, timeout=600)
        assert done.returncode == 0, done.stderr
        imported.append(json.loads(done.stdout.strip().splitlines()[-1]))
    assert "optimistix" in imported[0]  # the cold process traced the solver: the test can see an import
    assert imported[1] == []
    assert (tmp_path / "fit0.json").read_text() == (tmp_path / "fit1.json").read_text()
