"""FOLD export: links share vertices and edges with the sheets; the file obeys the FOLD
rules (faces, edges_vertices, edges_assignment, edges_foldAngle per frame)."""

import copy
from collections import Counter
from pathlib import Path

import numpy as np
import pytest

from origami_core.cases import load_case, parse_params
from origami_core.export import check_fold, fold_document, fold_mesh
from origami_core.runner import get_pipeline

ROOT = Path(__file__).resolve().parents[2]
CASES = sorted((ROOT / "cases").glob("*.toml"))


def _stack(name: str):
    case = load_case(ROOT / "cases" / f"{name}.toml")
    pipe = get_pipeline(case.pipeline)
    return pipe.stack(parse_params(pipe.Params, case.params))


def test_basic_assembly_links_share_vertices_and_edges_with_the_sheets():
    stack = _stack("basic_assembly")
    doc = fold_document(stack, np.deg2rad(40), frames=4)
    assert check_fold(doc) == []
    faces, layer = doc["faces_vertices"], doc["faces_layer"]
    sheet_edges = {tuple(sorted((f[m], f[(m + 1) % len(f)])))
                   for f, k in zip(faces, layer, strict=True) if k >= 0 for m in range(len(f))}
    links = [f for f, k in zip(faces, layer, strict=True) if k < 0]
    assert len(links) == 8
    for f in links:  # o-p (lower hinge) and q-r (upper hinge) are sheet edges
        assert tuple(sorted((f[0], f[1]))) in sheet_edges
        assert tuple(sorted((f[-2], f[-1]))) in sheet_edges
    # 24 sheet vertices + 4 per link, none duplicated: the hinges are the link corners
    assert len(doc["vertices_coords"]) == 24 + 32
    uses = Counter(len(u) for u in doc["edges_faces"])
    assert uses[3] == 16  # every hinge: two sheet facets and its link
    assert set(doc["edges_assignment"]) == {"M", "V", "B", "F"}
    # the links fold against the sheets: the hinge angles change over the frames
    hinge = [e for e, u in enumerate(doc["edges_faces"]) if len(u) == 3]
    first = np.array(doc["file_frames"][0]["edges_foldAngle"])[hinge]
    last = np.array(doc["file_frames"][-1]["edges_foldAngle"])[hinge]
    assert np.all(np.abs(last - first) > 1.0)


def test_hinge_vertices_follow_the_links_in_every_frame():
    stack = _stack("basic_assembly")
    mesh = fold_mesh(stack.state(np.deg2rad(30)))
    for theta in np.deg2rad([5, 30, 60]):
        st = stack.state(theta)
        p = mesh.points(st)
        np.testing.assert_allclose(p[mesh.n_sheet:mesh.n_sheet + 32],
                                   st.link_vertices.reshape(-1, 3), atol=1e-14)
        np.testing.assert_allclose(p[:mesh.n_sheet], np.vstack(st.sheet_vertices), atol=1e-14)


@pytest.mark.slow  # 13 cases, up to 7 s each (the export itself runs in test_pipeline_contract)
@pytest.mark.parametrize("case", CASES, ids=[c.stem for c in CASES])
def test_every_case_exports_a_valid_shared_vertex_fold(case):
    doc = fold_document(_stack(case.stem), np.deg2rad(25), frames=2)
    assert check_fold(doc) == []


def test_check_fold_finds_broken_files():
    doc = fold_document(_stack("basic_assembly"), np.deg2rad(40), frames=2)
    detached = copy.deepcopy(doc)  # a link with its own vertices, as before
    nv = len(detached["vertices_coords"])
    k = detached["faces_layer"].index(-1)
    old = detached["faces_vertices"][k]
    detached["vertices_coords"] += [detached["vertices_coords"][v] for v in old]
    detached["faces_vertices"][k] = list(range(nv, nv + len(old)))
    assert any("shares fewer" in b for b in check_fold(detached))
    short = copy.deepcopy(doc)
    short["edges_foldAngle"] = short["edges_foldAngle"][:-1]
    assert any("edges_foldAngle has" in b for b in check_fold(short))
    flat = copy.deepcopy(doc)
    flat["edges_assignment"][flat["edges_assignment"].index("F")] = "U"
    assert check_fold(flat)
    bent = copy.deepcopy(doc)
    quad = next(f for f in bent["faces_vertices"] if len(f) >= 4)
    bent["file_frames"][0]["vertices_coords"][quad[2]][2] += 0.01
    assert any("not planar" in b for b in check_fold(bent))
