"""The exported surface mesh (OBJ/PLY, betaverify.render.export.weld) is a clean triangle mesh:
one vertex per point, no zero-area faces, consistently oriented, closed wherever the surface is.

The checks read the written OBJ text back, independently of the welding code. Before the weld
(issue #31) the README's goblet had 6732 vertices for 6657 distinct points, 8 zero-area
triangles and 206 open edges: the tests on it failed; so did the torus test, whose seams were
subdivided differently on their two sides and cracked even once welded.
"""

from __future__ import annotations

import argparse
import contextlib
import io
from collections import Counter

import numpy as np
import pytest
from scipy.spatial import cKDTree

from betaverify.render import Mesh, command, evaluate_surface, goblet, mesh_obj, mesh_ply, render_surface
from betaverify.render.export import WELD_TOLERANCE, weld

README_BETA2, README_EPS = 5.0, 0.01  # betaverify render --sample goblet --surface --beta2 5 --eps 0.01


def _read_obj(text: str):
    """``(positions, texcoords, faces, face_texcoords)`` of an OBJ of triangles ``f v/vt``."""
    v, vt, f = [], [], []
    for line in text.splitlines():
        head, *rest = line.split() or [""]
        if head == "v":
            v.append([float(x) for x in rest])
        elif head == "vt":
            vt.append([float(x) for x in rest])
        elif head == "f":
            assert len(rest) == 3, line
            f.append([[int(i) - 1 for i in corner.split("/")] for corner in rest])
    f = np.array(f, dtype=np.int64).reshape(-1, 3, 2)
    return np.array(v).reshape(-1, 3), np.array(vt).reshape(-1, 2), f[..., 0], f[..., 1]


def _directed_edges(faces) -> Counter:
    return Counter((a, b) for tri in faces.tolist() for a, b in zip(tri, tri[1:] + tri[:1]))


def _boundary_loops(faces) -> list[list[int]]:
    """The open edges (no face has their reverse) chained into loops of vertices."""
    directed = _directed_edges(faces)
    open_edges = [e for e in directed if (e[1], e[0]) not in directed]
    following = dict(open_edges)
    assert len(following) == len(open_edges), "a vertex starts two open edges: the boundary is not a set of loops"
    loops, seen = [], set()
    for start in sorted(following):
        if start in seen:
            continue
        loop, p = [], start
        while p not in seen:
            seen.add(p)
            loop.append(p)
            p = following[p]
        assert p == start, "an open edge leads into another loop"
        loops.append(loop)
    return loops


def _euler(faces) -> int:
    edges = {frozenset(e) for e in _directed_edges(faces)}
    return len(np.unique(faces)) - len(edges) + len(faces)


def _parse(argv):
    parser = argparse.ArgumentParser(prog="betaverify")
    command.add_parser(parser.add_subparsers(dest="command"))
    return parser.parse_args(["render", *argv])


@pytest.fixture(scope="module")
def readme_goblet(tmp_path_factory):
    """The README's goblet: the written OBJ read back, and the mesh it was made from."""
    out = tmp_path_factory.mktemp("goblet") / "goblet.obj"
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        assert command.run(_parse(["--sample", "goblet", "--surface", "--beta2", str(README_BETA2),
                                   "--eps", str(README_EPS), "--out", str(out)])) == 0
    obj = _read_obj(out.read_text())
    # the summary line counts what the file holds
    assert f": {len(obj[2])} triangles, {len(obj[0])} vertices," in printed.getvalue()
    return obj, render_surface(goblet(), README_BETA2, README_EPS)


def test_the_goblet_obj_has_one_vertex_per_point_and_no_zero_area_faces(readme_goblet):
    (positions, _, faces, _), mesh = readme_goblet
    size = np.linalg.norm(np.ptp(positions, axis=0))
    nearest = cKDTree(positions).query(positions, 2)[0][:, 1]
    assert nearest.min() > 1e-6 * size  # no two vertices alike: no exact copies, none near the weld distance
    # the points are the mesh's points, each once; the faces its faces less the zero-area ones
    assert len(positions) == len(np.unique(mesh.vertices, axis=0)) < len(mesh.vertices)
    t = mesh.vertices[mesh.triangles]
    flat = np.linalg.norm(np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]), axis=1) == 0
    assert flat.any() and len(faces) == len(mesh.triangles) - flat.sum()
    assert np.all(faces != np.roll(faces, 1, axis=1))  # three distinct corners
    t = positions[faces]
    twice_area = np.linalg.norm(np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]), axis=1)
    longest = np.linalg.norm(t - np.roll(t, 1, axis=1), axis=2).max(axis=1)
    assert np.all(twice_area / longest > WELD_TOLERANCE * size)  # every height above the weld distance


def test_the_goblet_obj_is_closed_but_for_its_rim_and_consistently_oriented(readme_goblet):
    # Open by construction at the rim u = n - 3 only: the seam v = 0 ~ v = m - 3 is glued and the
    # foot u = 0 (a triple control vertex on the axis) is one point, the apex of a fan.
    (positions, texcoords, faces, face_tex), _ = readme_goblet
    rim_u = len(goblet()) - 3
    directed = _directed_edges(faces)
    assert max(directed.values()) == 1  # each directed edge once: neighbours agree on orientation
    undirected = Counter(frozenset(e) for e in directed)
    assert max(undirected.values()) <= 2  # manifold
    loops = _boundary_loops(faces)
    assert len(loops) == 1
    rim = {int(p) for p, t in zip(faces.ravel(), face_tex.ravel()) if texcoords[t, 0] == rim_u}
    assert set(loops[0]) == rim and len(loops[0]) == len(rim)
    assert np.ptp(positions[loops[0], 2]) <= 1e-12 and positions[loops[0], 2].min() > 2.5  # a circle up at the rim
    assert _euler(faces) == 1  # a disk: the cup is one sheet with one boundary loop
    pole = np.flatnonzero(np.all(positions == 0, axis=1))
    assert len(pole) == 1 and pole[0] not in rim  # the foot is an interior vertex
    seam = {int(p) for p, t in zip(faces.ravel(), face_tex.ravel()) if texcoords[t, 1] == 0}
    assert len(seam - rim) == len(seam) - 1  # the seam is open only where it meets the rim


def test_the_obj_keeps_each_corners_parameters_on_the_surface(readme_goblet):
    # A seam point is one vertex with a texcoord per side; every corner is S(vt) up to rounding.
    (positions, texcoords, faces, face_tex), _ = readme_goblet
    truth = evaluate_surface(goblet(), README_BETA2, texcoords[face_tex.ravel(), 0], texcoords[face_tex.ravel(), 1])
    assert np.max(np.abs(positions[faces.ravel()] - truth)) <= 1e-12
    params_per_point = Counter(p for p, _ in set(zip(faces.ravel().tolist(), face_tex.ravel().tolist())))
    seam = {u for u, v in texcoords.tolist() if v == 0 and u > 0}
    assert sum(n > 1 for n in params_per_point.values()) == 1 + len(seam)  # the pole and the seam's points


def test_ply_writes_the_same_welded_mesh():
    mesh = render_surface(goblet(5), 10.0, 0.1)
    positions, texcoords, faces, face_tex = _read_obj(mesh_obj(mesh))
    ply = mesh_ply(mesh).splitlines()
    end = ply.index("end_header")
    assert f"element vertex {len(positions)}" in ply[:end] and f"element face {len(faces)}" in ply[:end]
    body = ply[end + 1:]
    xyz = np.array([[float(x) for x in line.split()[:3]] for line in body[:len(positions)]])
    assert np.array_equal(xyz, positions)
    rows = [line.split() for line in body[len(positions):]]
    assert np.array_equal(np.array([[int(x) for x in r[1:4]] for r in rows]), faces)
    assert all(r[0] == "3" and r[4] == "6" for r in rows)
    uv = np.array([[float(x) for x in r[5:]] for r in rows]).reshape(-1, 3, 2)
    assert np.array_equal(uv, texcoords[face_tex])


def _torus(k_u: int, k_v: int, big: float = 2.0, small: float = 0.7) -> np.ndarray:
    """Control graph closed in u and v, its wrap-around rows and columns recomputed from their
    angles (2 pi + x, not x), so they equal the first ones only up to rounding."""
    a = 2 * np.pi * np.arange(k_u + 3) / k_u
    b = 2 * np.pi * np.arange(k_v + 3) / k_v
    a, b = np.meshgrid(a, b, indexing="ij")
    r = big + small * np.cos(b)
    return np.stack([r * np.cos(a), r * np.sin(a), small * np.sin(b)], axis=-1)


def test_a_closed_surface_is_watertight():
    g, beta2, eps = _torus(3, 4), 20.0, 0.1
    assert 0 < np.max(np.abs(g[:, -3:] - g[:, :3])) <= 1e-15  # the seams meet up to rounding only
    mesh = render_surface(g, beta2, eps)
    top_v = g.shape[1] - 3
    # the two sides of the v seam are subdivided differently, ...
    side = lambda at: {tuple(p) for p in mesh.pieces[at][:, :2].tolist()}  # noqa: E731
    assert side(mesh.pieces[:, 2] == 0) != side(mesh.pieces[:, 3] == top_v)
    # ... so each side gets the other's piece corners (surface points) as T-vertices
    seam = lambda v: sorted(mesh.params[mesh.params[:, 1] == v, 0].tolist())  # noqa: E731
    assert seam(0) == seam(top_v)
    scale = float(np.max(np.abs(g)))
    truth = evaluate_surface(g, beta2, mesh.params[:, 0], mesh.params[:, 1])
    assert np.max(np.abs(mesh.vertices - truth)) <= 1e-12 * (1 + scale)

    positions, _, faces, _ = _read_obj(mesh_obj(mesh))
    directed = _directed_edges(faces)
    assert max(directed.values()) == 1
    assert all((b, a) in directed for a, b in directed)  # every edge in exactly two faces, opposite ways
    assert _euler(faces) == 0  # a torus
    assert len(np.unique(faces)) == len(positions)
    # Exact copies alone do not close it: the weld tolerance is what glues the seams.
    _, _, exact_faces, _ = _read_obj(mesh_obj(mesh, tolerance=0))
    assert _boundary_loops(exact_faces)


def _flat_mesh(points, triangles) -> Mesh:
    points = np.asarray(points, dtype=np.float64)
    return Mesh(vertices=points, params=points[:, :2].copy(), triangles=np.array(triangles, dtype=np.int64),
                pieces=np.zeros((1, 4)), piece_of_triangle=np.zeros(len(triangles), dtype=np.int64),
                bounds=np.zeros(1), beta2=0.0, eps=0.1, center="surface")


#: a (0,0), b (1,0), m (1/2,0) on the segment ab, c above it, d below it.
ABMCD = [[0, 0, 0], [1, 0, 0], [0.5, 0, 0], [0.5, 1, 0], [0.5, -1, 0]]
A, B, M, C, D = range(5)


@pytest.mark.parametrize("triangles, dropped", [
    pytest.param([(A, B, C), (M, A, D), (B, M, D)], 0, id="a T-vertex on an edge"),
    pytest.param([(A, B, C), (A, M, B), (M, A, D), (B, M, D)], 1, id="a zero-area face between the two sides"),
])
def test_a_t_junction_is_split_and_the_parameters_follow_the_edge(triangles, dropped):
    w = weld(_flat_mesh(ABMCD, triangles))
    assert (w.dropped, w.splits) == (dropped, 1)
    directed = _directed_edges(w.faces)
    assert max(directed.values()) == 1
    loops = _boundary_loops(w.faces)
    assert [sorted(loop) for loop in loops] == [[A, B, C, D]]  # the outline only: ab is interior now
    assert sorted(map(sorted, w.faces.tolist())) == [[A, M, C], [A, M, D], [B, M, C], [B, M, D]]
    corner = w.face_texcoords[w.faces == M]
    assert np.array_equal(np.unique(w.texcoords[corner], axis=0), [[0.5, 0.0]])


def test_near_copies_are_welded_within_the_tolerance_and_not_beyond():
    # Two triangles sharing an edge whose copies differ by 1e-12 of the size.
    points = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [1 + 1e-12, 0, 0], [1e-12, 1, 0], [1, 1, 0]]
    mesh = _flat_mesh(points, [(0, 1, 2), (3, 5, 4)])
    w = weld(mesh)
    assert len(w.positions) == 4 and w.shift == pytest.approx(1e-12) and not w.dropped
    assert max(_directed_edges(w.faces).values()) == 1 and len(_boundary_loops(w.faces)) == 1
    assert len(weld(mesh, tolerance=0).positions) == 6
    assert len(weld(mesh, tolerance=1e-13).positions) == 6


@pytest.mark.parametrize("tolerance", [-1e-9, 0.5, float("nan"), "1e-9"])
def test_a_bad_weld_tolerance_is_refused(tolerance):
    with pytest.raises(ValueError, match=r"weld tolerance must be a number in \[0, 2\*\*-20\]"):
        weld(_flat_mesh(ABMCD, [(A, B, C)]), tolerance)
