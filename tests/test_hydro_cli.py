import json
from pathlib import Path

import numpy as np
import pytest

from deltagas.cli import main

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"

CONFIG = """
[model]
alpha = 0.9
dim = 2

[domain]
cells = [16]
length = [32.0]

[[initial.waves]]
kind = "shear"
mode = [1]
amplitude = 1e-3

[time]
t_end = 12.0
output_every = 4.0

[output]
dir = "{out}"
checkpoint_every = 5
"""


def run(capsys, *argv):
    rc = main(list(argv))
    out, err = capsys.readouterr()
    return rc, out, err


def test_modes_json(capsys):
    rc, out, _ = run(capsys, "modes", "--alpha", "0.9", "--json", "--nk", "40", "--k", "0.1")
    assert rc == 0
    d = json.loads(out)
    assert d["verdict"]["stable"] and d["reference"]["alpha"] == 0.9
    assert set(d["eigenvalues"]) == {"shear", "sound+", "sound-", "heat"}
    assert len(d["k"]) == 41
    lam = d["requested"]["0.1"]["shear"]
    assert lam[0] == pytest.approx(-d["reference"]["nu_s"] * 0.01, rel=1e-12)


def test_modes_table_plot_and_scan(capsys, tmp_path):
    rc, out, _ = run(capsys, "modes", "--alpha", "0.8", "--dim", "3", "--nk", "30", "--plot", str(tmp_path / "d.png"))
    assert rc == 0 and "linearly STABLE" in out and (tmp_path / "d.png").exists()
    rc, out, _ = run(capsys, "modes", "--scan", "--alpha", "0.7", "--nk", "30", "--json")
    rows = json.loads(out)
    assert rc == 0 and len(rows) == 1 and rows[0]["stable"] is True


@pytest.mark.parametrize("argv,name", [
    (["modes", "--alpha", "0"], "alpha"),
    (["modes"], "--alpha"),
    (["modes", "--alpha", "0.9", "--dim", "4"], "dim"),
    (["modes", "--alpha", "0.9", "--k", "-1"], "k"),
])
def test_modes_bad_input(capsys, argv, name):
    rc, out, err = run(capsys, *argv)
    assert rc == 2 and name in err and len(err.strip().splitlines()) == 1 and out == ""


def test_hydro_run_resume_and_check(capsys, tmp_path):
    out = tmp_path / "run"
    cfg = tmp_path / "c.toml"
    cfg.write_text(CONFIG.format(out=out))
    rc, o, _ = run(capsys, "hydro", "run", str(cfg), "--quiet", "--max-steps", "8")
    assert rc == 0 and o.startswith("stopped")
    rc, o, _ = run(capsys, "hydro", "run", str(cfg), "--quiet", "--resume", "--json")
    assert rc == 0
    d = json.loads(o)
    assert d["summary"]["completed"] and abs(d["summary"]["probes"][0]["modes"]["shear"]["rel_err_rate"]) < 0.05
    # the command prints the solver's own numbers: the same run through the Python API
    from deltagas.hydro import run_config

    direct = run_config(str(cfg), out_dir=tmp_path / "direct", progress=False)
    mine = direct.summary["probes"][0]["modes"]["shear"]
    theirs = d["summary"]["probes"][0]["modes"]["shear"]
    assert theirs["fit"]["rate"] == pytest.approx(mine["fit"]["rate"], rel=1e-12)  # resumed = uninterrupted
    assert theirs["linear"]["rate"] == mine["linear"]["rate"]
    assert theirs["rel_err_rate"] == pytest.approx(mine["rel_err_rate"], rel=1e-9, abs=1e-15)
    ref = tmp_path / "ref"
    rc, o, _ = run(capsys, "hydro", "run", str(cfg), "--quiet", "--out", str(ref))
    assert rc == 0 and "shear" in o and "rel. diff" in o
    a, b = np.load(out / "fields_00003.npz"), np.load(ref / "fields_00003.npz")
    assert np.array_equal(a["uy"], b["uy"]) and np.array_equal(a["T"], b["T"])
    rc, o, _ = run(capsys, "hydro", "check", str(cfg), "--json")
    info = json.loads(o)
    assert rc == 0 and info["steady_reference"] and info["dt"] < info["dt_limit"]


@pytest.mark.parametrize("patch,name", [
    (("density = 1.0", ""), None),
    (("alpha = 0.9", "alpha = 0.9\nalpah = 1"), "model.alpah"),
    (("cells = [16]", "cells = [16]\nlength2 = 3"), "domain.length2"),
    (("t_end = 12.0", "t_end = 12.0\ndt = 100.0"), "time.dt"),
    (("amplitude = 1e-3", "amplitude = -1e-3"), "initial.waves[0].amplitude"),
])
def test_hydro_run_bad_config_exits_2_naming_the_key(capsys, tmp_path, patch, name):
    if name is None:
        text = CONFIG.format(out=tmp_path / "o") + "\n[state]\ndensity = -2.0\n"
        name = "state.density"
    else:
        text = CONFIG.format(out=tmp_path / "o").replace(*patch)
    cfg = tmp_path / "bad.toml"
    cfg.write_text(text)
    rc, out, err = run(capsys, "hydro", "run", str(cfg), "--quiet")
    assert rc == 2 and name in err and len(err.strip().splitlines()) == 1
    rc, out, err = run(capsys, "hydro", "run", str(tmp_path / "missing.toml"))
    assert rc == 2 and "does not exist" in err


def test_examples_are_valid(capsys):
    from deltagas.hydro import HydroSolver, load_config

    for name in ("hydro_shear_wave", "hydro_density_wave", "hydro_2d_noise", "hydro_dense_sound"):
        rc, out, err = run(capsys, "hydro", "check", str(EXAMPLES / f"{name}.toml"), "--json")
        assert rc == 0, err
        info = json.loads(out)
        s = HydroSolver(load_config(EXAMPLES / f"{name}.toml"))  # the solver's own numbers
        _, prim = s.rhs(s.U, 0.0)
        assert info["dt_limit"] == pytest.approx(s.stability_limit(prim)[0], rel=1e-12)
        assert info["grid"]["cells"] == list(s.shape) and 0 < info["dt"] <= info["dt_limit"]
