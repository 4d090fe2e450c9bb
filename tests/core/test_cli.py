"""CLI: one line and exit 2 on bad input; run/list/export; no overwrite without --force."""

import json
from pathlib import Path

import pytest
import xarray as xr

from origami_core.cli import main

ROOT = Path(__file__).resolve().parents[2]
CASE = ROOT / "cases" / "basic_assembly.toml"


def _bad_case(tmp_path, body):
    p = tmp_path / "bad.toml"
    p.write_text('[case]\nname = "bad"\npipeline = "kinematics"\n' + body)
    return str(p)


@pytest.mark.parametrize("body, message", [
    ("[params]\ngama_deg = 60\n", "unknown key 'gama_deg' in [params]; did you mean 'gamma_deg'?"),
    ("[params]\na = 'four'\n", "[params] a must be a number, got str 'four'"),
    ("[params]\ngamma_deg = 95\n",
     "[params] gamma_deg = 95 deg is outside the allowed range (0, 90) deg"),
    ("[params]\nn_theta = 2.5\n", "[params] n_theta must be an integer"),
    ("[parms]\na = 1\n", "unknown key 'parms'"),
])
def test_bad_case_file_one_line_exit_2(tmp_path, capsys, body, message):
    assert main(["run", _bad_case(tmp_path, body), "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1 and "Traceback" not in err


def test_missing_file_and_unknown_pipeline(tmp_path, capsys):
    assert main(["run", str(tmp_path / "nope.toml")]) == 2
    assert "does not exist" in capsys.readouterr().err
    p = tmp_path / "x.toml"
    p.write_text('[case]\npipeline = "kinematic"\n')
    assert main(["run", str(p)]) == 2
    assert "did you mean 'kinematics'" in capsys.readouterr().err


def test_run_writes_outputs_and_protects_them(tmp_path, capsys):
    assert main(["run", str(CASE), "--out", str(tmp_path), "--quick", "--quiet"]) == 0
    run = tmp_path / "basic_assembly"
    summary = json.loads((run / "summary.json").read_text())
    assert summary["classification"] == "flat-foldable" and summary["n_links"] == 8
    ds = xr.open_dataset(run / "result.nc")
    assert ds["beta_path"].attrs["units"] == "deg" and ds.attrs["case"] == "basic_assembly"
    assert {p.name for p in (run / "figures").iterdir()} >= {
        "beta_vs_theta.png", "classification_map.png", "packing_ratio_map.png",
        "design_space.png"}
    out = capsys.readouterr().out.splitlines()
    assert out[0] == str(run)  # the path first, then the headline numbers and the time
    printed = {line.split()[0]: line.split()[-1] for line in out[1:]}
    assert float(printed["locking_angle_deg"]) == pytest.approx(summary["locking_angle_deg"],
                                                                rel=1e-5)
    assert "n_links" in printed and "elapsed" in printed and len(out) <= 1 + 8 + 1
    assert not any("wall" in k or "time" in k for k in printed)
    before = (run / "summary.json").stat().st_mtime_ns
    assert main(["run", str(CASE), "--out", str(tmp_path), "--quick"]) == 2
    assert "--force" in capsys.readouterr().err
    assert (run / "summary.json").stat().st_mtime_ns == before
    assert main(["run", str(CASE), "--out", str(tmp_path), "--quick", "--force"]) == 0


def test_list_and_export(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(ROOT)
    assert main(["list"]) == 0
    out = capsys.readouterr().out
    assert "kinematics" in out and "basic_assembly.toml" in out
    fold = tmp_path / "b.fold"
    assert main(["export", str(CASE), "--format", "fold", "-o", str(fold)]) == 0
    doc = json.loads(fold.read_text())
    assert len(doc["vertices_coords"]) == 24 + 32 and len(doc["file_frames"]) == 10
    assert any(len(u) == 3 for u in doc["edges_faces"])  # links meet the sheets
    assert set(doc["edges_assignment"]) <= {"M", "V", "B", "F"}
    vtk = tmp_path / "b.vtk"
    assert main(["export", str(CASE), "--format", "vtk", "-o", str(vtk)]) == 0
    import meshio

    mesh = meshio.read(vtk)
    assert mesh.points.shape == (56, 3) and mesh.cells[0].data.shape == (20, 4)
    assert main(["export", str(CASE), "--format", "vtk", "-o", str(vtk)]) == 2


def test_show_lists_every_parameter_of_every_pipeline_with_a_unit(capsys):
    """`show PIPELINE`: one row per case-file key of its Params (angles as *_deg) with a
    unit, the default, the allowed range and the meaning."""
    from origami_core.cases import case_keys
    from origami_core.cli import parameter_rows
    from origami_core.runner import pipelines

    found = {n: c for n, c in pipelines().items() if not isinstance(c, Exception)}
    assert len(found) >= 10
    for name, cls in found.items():
        assert main(["show", name]) == 0
        lines = capsys.readouterr().out.splitlines()
        header = next(i for i, line in enumerate(lines) if line.split()[:2] == ["key", "unit"])
        table = {line.split()[0]: line.split()[1] for line in lines[header + 1:]}
        keys = case_keys(cls.Params)
        assert set(table) == set(keys), name
        rows = {r["key"]: r for r in parameter_rows(cls)}
        for key, f in keys.items():
            assert table[key] == rows[key]["unit"] != "", (name, key)
            if f.metadata.get("angle"):
                assert table[key] == "deg" and key.endswith("_deg")
            elif f.metadata.get("unit"):
                assert table[key] == f.metadata["unit"]
            assert rows[key]["range"] and rows[key]["default"], (name, key)
    assert main(["show", "kinematic"]) == 2
    assert "did you mean 'kinematics'" in capsys.readouterr().err


def test_show_default_and_range_in_case_units(capsys):
    assert main(["show", "kinematics"]) == 0
    row = next(line for line in capsys.readouterr().out.splitlines()
               if line.split()[:1] == ["gamma_deg"])
    assert row.split()[1:4] == ["deg", "60", "(0,"] and "sector angle" in row


def test_list_and_run_by_name_from_another_folder(tmp_path, capsys, monkeypatch):
    """Outside the repository `list` finds the package's example cases, and `run NAME`
    runs one of them; with no cases folder anywhere it says where it looked."""
    from origami_core import cli

    monkeypatch.chdir(tmp_path)
    assert main(["list"]) == 0
    out = capsys.readouterr().out
    assert "basic_assembly.toml" in out and str(cli.PACKAGE_CASES) in out
    assert main(["show", "heat_shield"]) == 0
    capsys.readouterr()
    assert main(["export", "basic_assembly", "-o", str(tmp_path / "b.fold")]) == 0
    assert (tmp_path / "b.fold").is_file()
    monkeypatch.setattr(cli, "PACKAGE_CASES", tmp_path / "nowhere")
    assert main(["list"]) == 2
    err = capsys.readouterr().err
    assert "no cases folder found; looked in" in err and str(tmp_path / "cases") in err


def test_stage_bar_on_stderr_and_off_when_quiet(capsys, monkeypatch):
    """RunContext.stage: a tqdm bar of the stages on stderr (shown after
    STAGE_BAR_DELAY_S), nothing at all with progress=False."""
    from origami_core import pipeline
    from origami_core.pipeline import RunContext

    monkeypatch.setattr(pipeline, "STAGE_BAR_DELAY_S", 0.0)
    ctx = RunContext(label="demo")
    ctx.stage("first", total=2)
    ctx.stage("second")
    ctx.stage("writing outputs")  # one more than announced: the total grows
    assert ctx._bar.total == 3
    ctx.close()
    err = capsys.readouterr().err
    assert "demo" in err and "stages done" in err and "second" in err
    quiet = RunContext(progress=False)
    quiet.stage("first", total=2)
    quiet.close()
    assert capsys.readouterr().err == ""


def test_angles_that_look_like_radians_warn_and_run_on(tmp_path, capsys):
    from origami_core.cases import load_case
    from origami_core.cli import radians_warning

    p = tmp_path / "r.toml"
    p.write_text('[case]\npipeline = "kinematics"\n[params]\ngamma_deg = 1.047\n'
                 "eta_deg = 0.785\n[sweep]\neta_deg = [0.0, 0.5]\n")
    assert "below 2 pi" in radians_warning(load_case(p))
    q = tmp_path / "d.toml"
    q.write_text('[case]\npipeline = "kinematics"\n[params]\ngamma_deg = 60.0\n'
                 "eta_deg = 0.785\n")
    assert radians_warning(load_case(q)) is None
    assert radians_warning(load_case(CASE)) is None
