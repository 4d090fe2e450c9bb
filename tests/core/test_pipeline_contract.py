"""Every registered pipeline honours the contract, and every case's geometry exports."""

import json
from pathlib import Path

import numpy as np
import pytest

from origami_core.cli import main
from origami_core.pipeline import Pipeline
from origami_core.runner import pipelines

ROOT = Path(__file__).resolve().parents[2]
CASES = sorted((ROOT / "cases").glob("*.toml"))


@pytest.mark.parametrize("name", sorted(pipelines()))
def test_registered_pipelines_implement_the_contract(name):
    cls = pipelines()[name]
    assert not isinstance(cls, Exception), cls
    assert issubclass(cls, Pipeline)
    assert cls.name == name
    assert cls.description


def test_contract_rejects_a_pipeline_without_params():
    with pytest.raises(TypeError, match="Params"):
        class NoParams(Pipeline):  # noqa: F841 - defining it is the test
            name = "x"
            description = "y"

            def stack(self, p):
                return None

            def run(self, p, ctx):
                return None


@pytest.mark.parametrize("case", CASES, ids=[c.stem for c in CASES])
def test_every_case_exports_fold(case, tmp_path, capsys):
    out = tmp_path / f"{case.stem}.fold"
    assert main(["export", str(case), "--format", "fold", "--theta-deg", "20",
                 "--frames", "2", "-o", str(out)]) == 0
    doc = json.loads(out.read_text())
    pts = np.asarray(doc["vertices_coords"])
    assert pts.ndim == 2 and pts.shape[1] == 3 and np.isfinite(pts).all()
    faces = np.concatenate(doc["faces_vertices"])  # triangles, quads and link polygons
    assert faces.min() >= 0 and faces.max() < len(pts)
    assert len(doc["file_frames"]) == 2
    # a fold angle of 20 deg folds something: not every interior edge is flat
    assigned = set(doc["edges_assignment"])
    assert {"M", "V"} & assigned
