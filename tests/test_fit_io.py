"""betaverify fit: strict loaders (CSV, JSON, .npy) and the command end to end."""

from __future__ import annotations

import argparse
import json

import numpy as np
import pytest

from betaverify.fit import FitError, load_params, load_points
from betaverify.fit.command import add_parser, run
from tests.test_fit import N_SAMPLES, N_VERTICES, synthetic


def parser():
    top = argparse.ArgumentParser(prog="betaverify")
    sub = top.add_subparsers(dest="command")
    returned = add_parser(sub)
    assert returned.prog.endswith("fit")
    return top


def test_loaders_read_csv_with_header_json_forms_and_npy(tmp_path):
    pts = np.array([[0.0, 1.0], [2.5, -3.0], [4.0, 5.0]])
    (tmp_path / "a.csv").write_text("x, y\n# comment\n0, 1\n2.5,-3\n\n4,5\n")
    (tmp_path / "b.json").write_text(json.dumps(pts.tolist()))
    (tmp_path / "c.json").write_text(json.dumps({"samples": pts.tolist()}))
    np.save(tmp_path / "d.npy", pts)
    for name in ("a.csv", "b.json", "c.json", "d.npy"):
        np.testing.assert_array_equal(load_points(tmp_path / name), pts)
    (tmp_path / "t.json").write_text("[0, 0.5, 1]")
    np.testing.assert_array_equal(load_params(tmp_path / "t.json", 3), [0, 0.5, 1])


@pytest.mark.parametrize(
    "name,content,message",
    [
        ("e.csv", "", "no data rows"),
        ("f.csv", "1,2\n3\n", "different numbers of columns"),
        ("g.csv", "1,2\n3,abc\n", "g.csv:2: not a row of numbers: 'abc' is not a number"),
        ("h.csv", "1,2\nnan,3\n", "not finite"),
        ("i.csv", b"\x89PNG\r\n\x1a\n\x00\x00\xff\xfe", "not a text CSV"),
        ("j.json", "{[1, 2]", "malformed JSON"),
        ("k.json", '{"foo": [1]}', "none of the keys"),
        ("l.json", '[[1, 2], [3, "x"]]', r"entry \(1, 1\) is \"x\", not a number"),
        ("m.json", "[[1, 2], [3, NaN]]", "not finite"),
        ("n.npy", b"garbage bytes, not numpy", "not a valid .npy"),
        ("o.xyz", "1,2", "unknown format"),
        ("p.json", "[[], [], []]", "non-empty list"),
        ("q.csv", "x\n# a header, no rows\n", "q.csv: no points found"),
    ],
)
def test_loaders_reject_bad_files_naming_file_and_problem(tmp_path, name, content, message):
    path = tmp_path / name
    path.write_bytes(content if isinstance(content, bytes) else content.encode())
    with pytest.raises(FitError, match=message) as info:
        load_points(path)
    assert name in str(info.value) and "\n" not in str(info.value)


def test_one_column_tables_load_as_1d_points_and_zero_column_tables_are_refused(tmp_path):
    """1-D (functional) splines take one coordinate per point: a one-column table loads."""
    (tmp_path / "p.csv").write_text("1\n2.5\n-3\n")
    np.testing.assert_array_equal(load_points(tmp_path / "p.csv"), [[1.0], [2.5], [-3.0]])
    np.testing.assert_array_equal(load_points(tmp_path / "p.csv", dim=1), [[1.0], [2.5], [-3.0]])
    with pytest.raises(FitError, match="dimension 1, expected 2"):
        load_points(tmp_path / "p.csv", dim=2)
    np.save(tmp_path / "z.npy", np.zeros((3, 0)))
    with pytest.raises(FitError, match=r"z.npy: expected a non-empty array of points, got shape \(3, 0\)"):
        load_points(tmp_path / "z.npy")


def test_loader_rejects_missing_file_and_mismatched_dimension(tmp_path):
    with pytest.raises(FitError, match="no such file"):
        load_points(tmp_path / "missing.csv")
    np.save(tmp_path / "p3.npy", np.zeros((4, 3)))
    with pytest.raises(FitError, match="dimension 3, expected 2"):
        load_points(tmp_path / "p3.npy", dim=2)
    np.save(tmp_path / "t.npy", np.zeros(5))
    with pytest.raises(FitError, match="5 params for 7 samples"):
        load_params(tmp_path / "t.npy", 7)


def test_params_from_a_fit_result_file_are_its_params(tmp_path):
    """A ``fit --out`` file has both "vertices" and "params": parameters come from "params"."""
    path = tmp_path / "fit.json"
    path.write_text(json.dumps({"vertices": [[0, 0], [1, 1], [2, 0], [3, 1]], "params": [0.0, 0.5, 1.0]}))
    np.testing.assert_array_equal(load_params(path, 3), [0.0, 0.5, 1.0])
    np.testing.assert_array_equal(load_points(path), [[0, 0], [1, 1], [2, 0], [3, 1]])


def test_fit_command_writes_json_and_png(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("BETAVERIFY_JAX_CACHE", "off")
    v, p, t, a1, a2 = synthetic(0)  # same shape as tests/test_fit.py: reuses its compile
    np.save(tmp_path / "v.npy", v)
    np.savetxt(tmp_path / "p.csv", p, delimiter=",", header="x,y", comments="")
    (tmp_path / "t.json").write_text(json.dumps(t.tolist()))
    out, png = tmp_path / "fit.json", tmp_path / "fit.png"
    args = parser().parse_args(
        ["fit", str(tmp_path / "p.csv"), "--vertices", str(tmp_path / "v.npy"), "--params", str(tmp_path / "t.json"),
         "--out", str(out), "--plot", str(png)]
    )
    assert args.run(args) == 0
    data = json.loads(out.read_text())
    np.testing.assert_allclose(data["alpha1"], a1, atol=1e-8)
    assert data["converged"] and data["mode"] == "continuous" and len(data["params"]) == N_SAMPLES
    assert set(data) >= {"alpha2", "vertices", "rms", "max_residual", "iterations", "status", "standard_errors"}
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    printed = capsys.readouterr()
    assert "converged" in printed.out and printed.err == ""  # no progress when not a TTY
    assert printed.out.count("joint ") == N_VERTICES - 2


def test_fit_command_bad_input_raises_value_error(tmp_path):
    (tmp_path / "v.csv").write_text("0,0\n1,0\n2,1\n3,1\n4,0\n")
    (tmp_path / "p.csv").write_text("0,0,0\n1,1,1\n")
    args = parser().parse_args(["fit", str(tmp_path / "p.csv"), "--vertices", str(tmp_path / "v.csv")])
    with pytest.raises(ValueError, match="p.csv: samples have dimension 3, expected 2"):
        run(args)
    args = parser().parse_args(["fit", str(tmp_path / "v.csv"), "--vertices", str(tmp_path / "v.csv"), "--smooth", "-1"])
    with pytest.raises(ValueError, match="--smooth"):
        run(args)
