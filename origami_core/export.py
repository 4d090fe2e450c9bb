"""Export of stack geometry: FOLD (Origami Simulator, Rabbit Ear) and VTK (meshio).

FOLD follows the FOLD 1.1 specification (github.com/edemaine/fold, doc/spec.md):
``vertices_coords``, ``faces_vertices``, ``edges_vertices``, ``edges_faces``,
``edges_assignment`` (M, V, B, F) and ``edges_foldAngle`` in degrees (valley
positive), with one animation frame per fold angle in ``file_frames``
(``vertices_coords`` and ``edges_foldAngle`` per frame).

Links and sheets share vertices and edges (:func:`fold_mesh`): every panel that holds
a link hinge is triangulated with the hinge segment as an edge (the new facet edges
are "F", fold angle 0), and the link face uses the same vertices.  A hinge edge is
the one non-manifold place of the file: it belongs to three faces, the two sheet
facets on either side and the link.  ``edges_faces`` lists all three;
``edges_assignment`` and ``edges_foldAngle`` give the link's fold against the sheet
facet it meets with consistent orientation (the facet that runs the edge the other
way round), which is the rotation a simulator folds about.  Where links on both sides
of a middle sheet sit on the same hinge line (the acoustic stacks), the two links share
that hinge: four faces, the fold angle of the first (lower) link; the upper link's own
copies of those two corners stay in ``vertices_coords`` unused (at the same place).
:func:`check_fold` checks a document against these rules.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .runner import write_atomic
from .stack import Stack, StackState

__all__ = ["stack_mesh", "fold_mesh", "FoldMesh", "fold_document", "check_fold", "write_fold",
           "write_vtk"]


def stack_mesh(state: StackState) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """All sheet and link quads of a state: (points (n, 3), quads (m, 4), layer id per quad;
    links carry layer id -1)."""
    pts, quads, layer, base = [], [], [], 0
    for k, (v, q) in enumerate(zip(state.sheet_vertices, state.sheet_panels, strict=True)):
        pts.append(v)
        quads.append(q + base)
        layer.append(np.full(len(q), k))
        base += len(v)
    lv = state.link_vertices
    if len(lv):
        pts.append(lv.reshape(-1, 3))
        quads.append(base + np.arange(4 * len(lv)).reshape(-1, 4))
        layer.append(np.full(len(lv), -1))
    return np.vstack(pts), np.vstack(quads), np.concatenate(layer)


@dataclass(frozen=True)
class FoldMesh:
    """The shared-vertex mesh of a stack (topology fixed over the fold, see module doc).

    ``faces``: vertex lists (sheet triangles or quads, link polygons); ``face_layer``:
    the layer of each face (-1 for a link); ``facet_edges``: sorted vertex pairs of the
    edges added inside a panel; ``splits``: (vertex, a, b, f) rows of extra hinge
    vertices at ``(1 - f) a + f b``; ``n_sheet`` sheet vertices come first, then the four
    corners of every link.
    """

    faces: list[list[int]]
    face_layer: np.ndarray
    facet_edges: frozenset[tuple[int, int]]
    splits: np.ndarray
    n_sheet: int

    def points(self, state: StackState) -> np.ndarray:
        """Vertex coordinates of this topology in ``state`` [m]."""
        pts = [np.vstack(state.sheet_vertices)]
        lv = state.link_vertices
        if len(lv):
            pts.append(lv.reshape(-1, 3))
        p = np.vstack(pts)
        if len(self.splits):
            v, a, b = (self.splits[:, k].astype(int) for k in range(3))
            f = self.splits[:, 3][:, None]
            extra = (1 - f) * p[a] + f * p[b]
            p = np.vstack([p, np.zeros((int(v.max()) + 1 - len(p), 3))])
            p[v] = extra
        return p


def _panel_frame(corners: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Origin, orthonormal in-plane axes (2, 3) and unit normal of a planar quad."""
    e1 = corners[1] - corners[0]
    e2 = corners[3] - corners[0]
    n = np.cross(e1, e2)
    n /= np.linalg.norm(n)
    x = e1 / np.linalg.norm(e1)
    return corners[0], np.stack([x, np.cross(n, x)]), n


def _inside(corners2: np.ndarray, pt2: np.ndarray, tol: float) -> bool:
    """Whether a 2-D point lies strictly inside a convex counter-clockwise polygon."""
    edge = np.roll(corners2, -1, axis=0) - corners2
    rel = pt2 - corners2
    cross = edge[:, 0] * rel[:, 1] - edge[:, 1] * rel[:, 0]
    return bool(np.all(cross > tol) or np.all(cross < -tol))


def _triangulate(pts2: np.ndarray, segments: list[tuple[int, int]]):
    """Delaunay triangles of ``pts2`` (local indices) or None when a segment is missing."""
    from scipy.spatial import Delaunay

    tri = Delaunay(pts2).simplices
    have = {tuple(sorted((int(t[i]), int(t[(i + 1) % 3])))) for t in tri for i in range(3)}
    if all(tuple(sorted(seg)) in have for seg in segments):
        return tri
    return None


def fold_mesh(state: StackState, max_splits: int = 6) -> FoldMesh:
    """Sheets and links of a state as one mesh whose links share vertices and edges with
    the sheets: each panel holding link hinges (the lower hinge o-p of a link on its lower
    panel, the upper one q-r on its upper panel) is Delaunay-triangulated with its corners
    and the hinge ends; a hinge that is not an edge of the triangulation is halved (both
    the sheet and the link get the midpoint) until it is, at most ``max_splits`` times."""
    sheet_pts = state.sheet_vertices
    base, n_sheet = [], 0
    for v in sheet_pts:
        base.append(n_sheet)
        n_sheet += len(v)
    lv = state.link_vertices
    n_links = len(lv)
    all_pts = np.vstack([*sheet_pts, lv.reshape(-1, 3)]) if n_links else np.vstack(sheet_pts)
    scale = float(np.ptp(all_pts, axis=0).max()) or 1.0
    tol = 1e-9 * scale
    # the hinge segments (global vertex ids), each with the layer whose panel holds it
    hinges = []  # (a, b, layer, link index, which: 0 lower o-p, 1 upper r-q)
    gaps = [site.gap for site in state.link_sites]
    for k in range(n_links):
        o, p_, q, r = (n_sheet + 4 * k + m for m in range(4))
        hinges.append((o, p_, gaps[k], k, 0))
        hinges.append((r, q, gaps[k] + 1, k, 1))
    faces: list[list[int]] = []
    face_layer: list[int] = []
    facet: set[tuple[int, int]] = set()
    splits: list[tuple[int, int, int, float]] = []
    next_id = n_sheet + 4 * n_links
    chains: dict[tuple[int, int], list[int]] = {}  # (link, which) -> hinge vertices in order
    aliases: list[tuple[int, int, int, int, bool]] = []  # hinge -> the coincident one
    for layer, quads in enumerate(state.sheet_panels):
        for quad in quads:
            ids = [base[layer] + int(c) for c in quad]
            corners = all_pts[ids]
            origin, axes, normal = _panel_frame(corners)
            c2 = (corners - origin) @ axes.T
            mine = []
            for a, b, lay, k, which in hinges:
                if lay != layer or (k, which) in chains:
                    continue
                ends = all_pts[[a, b]]
                if np.abs((ends - origin) @ normal).max() > tol:
                    continue
                e2 = (ends - origin) @ axes.T
                if not (_inside(c2, e2[0], tol) and _inside(c2, e2[1], tol)):
                    continue
                # links on both sides of a sheet at the same place: one shared hinge
                same = next(((m, flip) for m, (*_, f2) in enumerate(mine)
                             for flip in (False, True)
                             if np.abs((e2[::-1] if flip else e2) - f2).max() <= tol), None)
                if same is not None:
                    aliases.append((k, which, mine[same[0]][2], mine[same[0]][3], same[1]))
                    continue
                mine.append((a, b, k, which, e2))
            if not mine:
                faces.append(ids)
                face_layer.append(layer)
                continue
            for level in range(max_splits + 1):
                n = 2**level  # pieces per hinge
                pts2 = [c2]
                local = list(ids)
                segs, chain_ids = [], []
                for a, b, k, which, e2 in mine:
                    f = np.linspace(0, 1, n + 1)
                    pts2.append(e2[0] + f[:, None] * (e2[1] - e2[0]))
                    start = len(local)
                    chain = [a] + [next_id + m for m in range(n - 1)] + [b]
                    local += chain
                    segs += [(start + m, start + m + 1) for m in range(n)]
                    chain_ids.append((k, which, a, b, chain, f))
                tri = _triangulate(np.vstack(pts2), segs)
                if tri is not None:
                    break
            else:
                raise ValueError(f"a link hinge in a panel of layer {layer} could not be "
                                 f"made an edge of the panel's triangulation")
            for k, which, a, b, chain, f in chain_ids:
                for m, vid in enumerate(chain[1:-1], start=1):
                    splits.append((vid, a, b, float(f[m])))
                next_id += len(chain) - 2
                chains[(k, which)] = chain
            pts_all2 = np.vstack(pts2)
            for t in tri:
                t = [int(x) for x in t]
                # counter-clockwise in the panel frame, as the quads are
                d1, d2 = pts_all2[t[1]] - pts_all2[t[0]], pts_all2[t[2]] - pts_all2[t[0]]
                if d1[0] * d2[1] - d1[1] * d2[0] < 0:
                    t = [t[0], t[2], t[1]]
                g = [local[x] for x in t]
                faces.append(g)
                face_layer.append(layer)
            corner_edges = {tuple(sorted((ids[m], ids[(m + 1) % 4]))) for m in range(4)}
            hinge_edges = {tuple(sorted((c[m], c[m + 1]))) for *_, c, _f in chain_ids
                           for m in range(len(c) - 1)}
            for g in faces[-len(tri):]:
                for m in range(3):
                    e = tuple(sorted((g[m], g[(m + 1) % 3])))
                    if e not in corner_edges and e not in hinge_edges:
                        facet.add(e)
    for k, which, k2, which2, flip in aliases:
        chain = chains[(k2, which2)]
        chains[(k, which)] = chain[::-1] if flip else list(chain)
    for k in range(n_links):
        o, p_, q, r = (n_sheet + 4 * k + m for m in range(4))
        lower = chains.get((k, 0), [o, p_])  # o ... p
        upper = chains.get((k, 1), [r, q])  # r ... q
        faces.append(lower + upper[::-1])  # o ... p, q ... r
        face_layer.append(-1)
    return FoldMesh(faces, np.array(face_layer), frozenset(facet),
                    np.array(splits, dtype=float).reshape(-1, 4), n_sheet)


def _face_normals(points: np.ndarray, faces: list[list[int]]) -> np.ndarray:
    """Unit normals of planar polygons (Newell's method)."""
    out = np.zeros((len(faces), 3))
    for i, f in enumerate(faces):
        p = points[f]
        q = np.roll(p, -1, axis=0)
        n = np.array([np.sum((p[:, 1] - q[:, 1]) * (p[:, 2] + q[:, 2])),
                      np.sum((p[:, 2] - q[:, 2]) * (p[:, 0] + q[:, 0])),
                      np.sum((p[:, 0] - q[:, 0]) * (p[:, 1] + q[:, 1]))])
        out[i] = n / np.linalg.norm(n)
    return out


def _edges(faces: list[list[int]]) -> tuple[np.ndarray, list[list[int]], list[list[bool]]]:
    """Unique edges (e, 2; smaller vertex first), the faces using each edge and, per face,
    whether it runs the edge from the smaller vertex to the larger."""
    index: dict[tuple[int, int], int] = {}
    users: list[list[int]] = []
    forward: list[list[bool]] = []
    for fi, f in enumerate(faces):
        for m in range(len(f)):
            a, b = int(f[m]), int(f[(m + 1) % len(f)])
            key = (min(a, b), max(a, b))
            if key not in index:
                index[key] = len(users)
                users.append([])
                forward.append([])
            users[index[key]].append(fi)
            forward[index[key]].append(a < b)
    return np.array(list(index), dtype=int).reshape(-1, 2), users, forward


def _pairs(users: list[list[int]], forward: list[list[bool]], face_layer: np.ndarray
           ) -> np.ndarray:
    """For each edge the two faces whose dihedral is its fold angle (-1: boundary): the two
    faces of a manifold edge; at a link-sheet junction the link and the sheet facet that
    runs the edge the other way round."""
    out = np.full((len(users), 2), -1)
    for e, (us, fw) in enumerate(zip(users, forward, strict=True)):
        if len(us) == 2:
            out[e] = us
        elif len(us) == 1:
            out[e, 0] = us[0]
        else:
            link = [u for u in us if face_layer[u] < 0]
            if link:
                lf = fw[us.index(link[0])]
                sheet = [u for u, f in zip(us, fw, strict=True)
                         if face_layer[u] >= 0 and f != lf]
                out[e] = [sheet[0] if sheet else us[0], link[0]]
            else:
                out[e] = us[:2]
    return out


def _fold_angles(points: np.ndarray, faces: list[list[int]], edges: np.ndarray,
                 pairs: np.ndarray) -> np.ndarray:
    """Signed dihedral fold angle [deg] of each edge between its pair of faces (valley > 0),
    0 on boundaries."""
    n = _face_normals(points, faces)
    out = np.zeros(len(edges))
    for e, (f1, f2) in enumerate(pairs):
        if f2 < 0:
            continue
        a, b = edges[e]
        f = faces[f1]
        i = f.index(int(a))
        runs = f[(i + 1) % len(f)] == b  # the edge runs a -> b in face 1
        axis = points[b] - points[a] if runs else points[a] - points[b]
        c = float(np.clip(n[f1] @ n[f2], -1.0, 1.0))
        ang = np.degrees(np.arccos(c))
        out[e] = ang if np.cross(n[f1], n[f2]) @ axis >= 0 else -ang
    return out


def fold_document(stack: Stack, theta: float, frames: int = 10) -> dict:
    """A FOLD dictionary of the stack at ``theta`` [rad] with ``frames`` frames from 0
    (shared-vertex mesh, see the module doc)."""
    thetas = np.linspace(0.0, theta, max(frames, 1) + 1)[1:] if frames > 1 else [theta]
    states = [stack.state(t) for t in thetas]
    mesh = fold_mesh(states[-1])
    pts = mesh.points(states[-1])
    edges, users, forward = _edges(mesh.faces)
    pairs = _pairs(users, forward, mesh.face_layer)
    facet = np.array([tuple(e) in mesh.facet_edges for e in edges.tolist()], dtype=bool)

    def angles(p: np.ndarray) -> np.ndarray:
        ang = _fold_angles(p, mesh.faces, edges, pairs)
        ang[facet] = 0.0
        return ang

    angle = angles(pts)
    boundary = np.array([len(u) == 1 for u in users])
    assign = np.where(boundary, "B", np.where(facet, "F", np.where(
        angle > 1e-9, "V", np.where(angle < -1e-9, "M", "F"))))
    doc = {
        "file_spec": 1.1,
        "file_creator": "spaced-origami",
        "file_classes": ["singleModel", "animation"],
        "frame_title": f"spaced Miura stack, theta = {np.degrees(theta):.2f} deg",
        "frame_classes": ["foldedForm"],
        "frame_attributes": ["3D", "nonManifold"],
        "frame_unit": "m",
        "vertices_coords": pts.tolist(),
        "faces_vertices": mesh.faces,
        "faces_layer": mesh.face_layer.tolist(),  # custom field: -1 = link
        "edges_vertices": edges.tolist(),
        "edges_faces": users,
        "edges_assignment": assign.tolist(),
        "edges_foldAngle": angle.tolist(),
        "file_frames": [],
    }
    for t, st in zip(thetas, states, strict=True):
        p = mesh.points(st)
        doc["file_frames"].append({
            "frame_classes": ["foldedForm"],
            "frame_inherit": True,
            "frame_parent": 0,
            "frame_title": f"theta = {np.degrees(t):.2f} deg",
            "vertices_coords": p.tolist(),
            "edges_foldAngle": angles(p).tolist(),
        })
    return doc


def check_fold(doc: dict, planar_tol: float = 1e-9) -> list[str]:
    """Problems of a FOLD document under the rules this export promises (empty: none).

    Every face has >= 3 valid, distinct vertices; ``edges_vertices`` lists each face edge
    exactly once; ``edges_assignment`` (M, V, B, F) and ``edges_foldAngle`` have one entry
    per edge (B exactly on one-face edges, F with angle 0); every edge belongs to at most
    two faces except a link-sheet junction (two sheet faces and one link); every link face
    shares each of its hinge vertices with a sheet face; every frame has one coordinate
    per vertex and one fold angle per edge, and its faces are planar.
    """
    bad: list[str] = []
    nv = len(doc["vertices_coords"])
    faces = doc["faces_vertices"]
    layer = doc.get("faces_layer", [0] * len(faces))
    for i, f in enumerate(faces):
        if len(f) < 3 or len(set(f)) != len(f) or not all(0 <= v < nv for v in f):
            bad.append(f"face {i} {f} is not a polygon of valid vertices")
    edges, users, _ = _edges(faces)
    listed = [tuple(sorted(e)) for e in doc["edges_vertices"]]
    if len(set(listed)) != len(listed):
        bad.append("edges_vertices lists an edge twice")
    if set(listed) != {tuple(e) for e in edges.tolist()}:
        bad.append("edges_vertices differs from the edges of faces_vertices")
    ne = len(listed)
    for key in ("edges_assignment", "edges_foldAngle"):
        if len(doc.get(key, [])) != ne:
            bad.append(f"{key} has {len(doc.get(key, []))} entries for {ne} edges")
    by_key = {tuple(e): u for e, u in zip(edges.tolist(), users, strict=True)}
    for e, (key, a, ang) in enumerate(zip(listed, doc["edges_assignment"],
                                          doc["edges_foldAngle"], strict=False)):
        us = by_key.get(key, [])
        if a not in ("M", "V", "B", "F"):
            bad.append(f"edge {e}: assignment {a!r}")
        if (a == "B") != (len(us) == 1):
            bad.append(f"edge {e}: assignment {a} on an edge of {len(us)} faces")
        if a == "F" and ang != 0:
            bad.append(f"edge {e}: flat edge with fold angle {ang}")
        if len(us) > 2 and (sum(layer[u] >= 0 for u in us) != 2
                            or not 1 <= sum(layer[u] < 0 for u in us) <= 2):
            bad.append(f"edge {e} is used by {len(us)} faces and is no link-sheet junction")
    sheet_vertices = {v for f, lay in zip(faces, layer, strict=True) if lay >= 0 for v in f}
    for i, (f, lay) in enumerate(zip(faces, layer, strict=True)):
        if lay < 0 and sum(v in sheet_vertices for v in f) < 4:
            bad.append(f"link face {i} shares fewer than its 4 hinge ends with the sheets")
    for k, fr in enumerate(doc.get("file_frames", [])):
        p = np.asarray(fr["vertices_coords"])
        if p.shape != (nv, 3):
            bad.append(f"frame {k}: {p.shape} coordinates for {nv} vertices")
            continue
        if len(fr.get("edges_foldAngle", [])) != ne:
            bad.append(f"frame {k}: edges_foldAngle has the wrong length")
        normals = _face_normals(p, faces)
        scale = float(np.ptp(p, axis=0).max()) or 1.0
        for i, f in enumerate(faces):
            dev = np.abs((p[f] - p[f[0]]) @ normals[i]).max()
            if dev > planar_tol * scale:
                bad.append(f"frame {k}: face {i} is not planar ({dev:.2e} m)")
                break
    return bad


def write_fold(path: str | Path, stack: Stack, theta: float, frames: int = 10) -> None:
    """Write a FOLD file atomically."""
    doc = fold_document(stack, theta, frames)
    write_atomic(Path(path), lambda p: p.write_text(json.dumps(doc)))


def write_vtk(path: str | Path, state: StackState) -> None:
    """Write the state's sheets and links as VTK quads (cell data: layer, -1 = link)."""
    import meshio

    pts, quads, layer = stack_mesh(state)
    mesh = meshio.Mesh(pts, [("quad", quads)], cell_data={"layer": [layer]})
    path = Path(path)

    def write(tmp: Path) -> None:
        meshio.write(str(tmp), mesh, file_format="vtk")

    write_atomic(path, write)
