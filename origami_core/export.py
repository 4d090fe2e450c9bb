"""Export of stack geometry: FOLD (Origami Simulator, Rabbit Ear) and VTK (meshio).

FOLD follows the FOLD 1.1 specification (github.com/edemaine/fold, doc/spec.md):
``vertices_coords``, ``faces_vertices``, ``edges_vertices``,
``edges_assignment`` (M, V, B, U) and ``edges_foldAngle`` in degrees (valley
positive), with one animation frame per fold angle in ``file_frames``.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from .runner import _atomic
from .stack import Stack, StackState

__all__ = ["stack_mesh", "fold_document", "write_fold", "write_vtk"]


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


def _edges(quads: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unique edges (e, 2) and for each edge the (up to two) faces using it (e, 2; -1 = none)."""
    e = np.stack([quads, np.roll(quads, -1, axis=1)], axis=-1).reshape(-1, 2)
    face = np.repeat(np.arange(len(quads)), 4)
    key = np.sort(e, axis=1)
    uniq, inv = np.unique(key, axis=0, return_inverse=True)
    faces = np.full((len(uniq), 2), -1)
    order = np.argsort(inv, kind="stable")
    first = np.r_[True, np.diff(inv[order]) != 0]
    faces[inv[order][first], 0] = face[order][first]
    second = ~first
    faces[inv[order][second], 1] = face[order][second]
    return uniq, faces


def _fold_angles(points: np.ndarray, quads: np.ndarray, edges: np.ndarray,
                 faces: np.ndarray) -> np.ndarray:
    """Signed dihedral fold angle [deg] of interior edges (valley > 0), 0 on boundaries."""
    p = points[quads]
    n = np.cross(p[:, 1] - p[:, 0], p[:, 3] - p[:, 0])
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    inner = faces[:, 1] >= 0
    f1, f2 = faces[inner, 0], faces[inner, 1]
    n1, n2 = n[f1], n[f2]
    axis = points[edges[inner, 1]] - points[edges[inner, 0]]
    # orient the edge as it runs in face 1 (counter-clockwise winding)
    runs = (quads[f1] == edges[inner, 0][:, None]) & (
        np.roll(quads[f1], -1, axis=1) == edges[inner, 1][:, None])
    axis = np.where(runs.any(axis=1)[:, None], axis, -axis)
    s = np.einsum("ij,ij->i", np.cross(n1, n2), axis)
    ang = np.degrees(np.arccos(np.clip(np.einsum("ij,ij->i", n1, n2), -1.0, 1.0)))
    out = np.zeros(len(edges))
    out[inner] = np.where(s >= 0, ang, -ang)
    return out


def fold_document(stack: Stack, theta: float, frames: int = 10) -> dict:
    """A FOLD dictionary of the stack at ``theta`` [rad] with ``frames`` frames from 0."""
    thetas = np.linspace(0.0, theta, max(frames, 1) + 1)[1:] if frames > 1 else [theta]
    states = [stack.state(t) for t in thetas]
    pts, quads, layer = stack_mesh(states[-1])
    edges, faces = _edges(quads)
    angle = _fold_angles(pts, quads, edges, faces)
    assign = np.where(faces[:, 1] < 0, "B", np.where(angle > 1e-9, "V",
                                                     np.where(angle < -1e-9, "M", "F")))
    doc = {
        "file_spec": 1.1,
        "file_creator": "spaced-origami",
        "file_classes": ["singleModel", "animation"],
        "frame_title": f"spaced Miura stack, theta = {np.degrees(theta):.2f} deg",
        "frame_classes": ["foldedForm"],
        "frame_attributes": ["3D"],
        "frame_unit": "m",
        "vertices_coords": pts.tolist(),
        "faces_vertices": quads.tolist(),
        "faces_layer": layer.tolist(),  # custom field: -1 = link
        "edges_vertices": edges.tolist(),
        "edges_assignment": assign.tolist(),
        "edges_foldAngle": angle.tolist(),
        "file_frames": [],
    }
    for t, s in zip(thetas, states, strict=True):
        p, q, _ = stack_mesh(s)
        doc["file_frames"].append({
            "frame_classes": ["foldedForm"],
            "frame_inherit": True,
            "frame_parent": 0,
            "frame_title": f"theta = {np.degrees(t):.2f} deg",
            "vertices_coords": p.tolist(),
            "edges_foldAngle": _fold_angles(p, q, edges, faces).tolist(),
        })
    return doc


def write_fold(path: str | Path, stack: Stack, theta: float, frames: int = 10) -> None:
    """Write a FOLD file atomically."""
    doc = fold_document(stack, theta, frames)
    _atomic(Path(path), lambda p: p.write_text(json.dumps(doc)))


def write_vtk(path: str | Path, state: StackState) -> None:
    """Write the state's sheets and links as VTK quads (cell data: layer, -1 = link)."""
    import meshio

    pts, quads, layer = stack_mesh(state)
    mesh = meshio.Mesh(pts, [("quad", quads)], cell_data={"layer": [layer]})
    path = Path(path)

    def write(tmp: Path) -> None:
        meshio.write(str(tmp), mesh, file_format="vtk")

    _atomic(path, write)
