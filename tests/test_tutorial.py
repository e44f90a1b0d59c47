"""examples/tutorial.py runs (its quick version) and finds what the tutorial page says it finds."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_tutorial_runs_and_sets_the_theory_beside_the_particles(tmp_path):
    env = {**os.environ, "MPLBACKEND": "Agg", "PYTHONPATH": os.pathsep.join(
        [str(ROOT), *filter(None, [os.environ.get("PYTHONPATH")])])}
    proc = subprocess.run([sys.executable, str(ROOT / "examples" / "tutorial.py"), "--quick", "--out", str(tmp_path)],
                          capture_output=True, text=True, env=env, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert (tmp_path / "tutorial.png").stat().st_size > 10_000
    res = json.loads((tmp_path / "tutorial.json").read_text())
    assert res["quick"] and res["record"]["parameters"]["alpha"] == 0.8
    ds, a2, eta = res["delta_star"], res["a2"], res["eta_bar"]
    # the DSMC steady Delta* within 1 % of the theory (the long runs: -0.2 %), with a real error bar
    assert 0 < ds["err"] < 1e-3 and abs(ds["dsmc"] / ds["theory"] - 1) < 0.01
    # a2 negative and more negative than first Sonine (the long runs: by ~15 %), by more than its error
    assert a2["dsmc"] < a2["theory_normal"] < 0 and a2["theory_normal"] - a2["dsmc"] > a2["err"]
    # the relaxation follows the path the theory predicts, to 1 % of Delta*_st at every sample
    assert res["relax_delta_star_deviation_max"] < 0.01 * ds["theory"]
    # one shear-wave viscosity: within 3 error bars + 10 % of the first-Sonine eta_bar_st (4.2)
    assert abs(eta["dsmc_k_l_0.2"] - eta["theory"]) < 3 * eta["err"] + 0.1 * eta["theory"]


def test_the_manual_shows_the_figure_of_the_full_run():
    data = json.loads((ROOT / "docs" / "figures" / "tutorial.json").read_text())
    assert not data["quick"] and data["n"] == 100_000
    assert (ROOT / "docs" / "figures" / "tutorial.png").exists()
    page = (ROOT / "docs" / "tutorial.md").read_text()
    # the table of the page quotes the committed run
    assert f"{data['delta_star']['dsmc']:.6f}" in page and f"{data['eta_bar']['dsmc_k_l_0.2']:.3f}" in page
