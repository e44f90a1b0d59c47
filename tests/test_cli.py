import csv
import json
import subprocess
import sys

import pytest

from deltagas.cli import main

KEYS = {"alpha", "dim", "delta_star", "a2", "zeta0", "nu_eta", "nu_kappa", "eta", "kappa", "mu", "zeta1",
        "b2", "method", "formulas"}


def run(capsys, *argv):
    rc = main(list(argv))
    out, err = capsys.readouterr()
    return rc, out, err


@pytest.mark.parametrize(
    "argv,name",
    [
        (["steady", "--alpha", "0"], "alpha"),
        (["steady", "--alpha", "1.2"], "alpha"),
        (["coefficients", "--alpha", "0.9", "--delta-star", "-1"], "delta_star"),
        (["steady", "--alpha", "0.9", "--dim", "1"], "dim"),
        (["coefficients", "--alpha", "0.9", "--delta-star", "0.1", "--dim", "1"], "dim"),
        (["coefficients", "--alpha", "0.9", "--delta-star", "20"], "delta_star"),
    ],
)
def test_bad_input_exits_2_with_one_line_naming_the_parameter(capsys, argv, name):
    rc, out, err = run(capsys, *argv)
    assert rc == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and name in lines[0] and lines[0].startswith("deltagas: error:")
    assert out == ""


def test_argparse_errors_are_one_line_too():
    p = subprocess.run([sys.executable, "-m", "deltagas.cli", "steady"], capture_output=True, text=True)
    assert p.returncode == 2
    assert len(p.stderr.strip().splitlines()) == 1 and "--alpha" in p.stderr


def test_steady_json(capsys):
    rc, out, _ = run(capsys, "steady", "--alpha", "0.9", "--json")
    d = json.loads(out)
    assert rc == 0 and KEYS <= set(d)
    assert d["method"] == "closed" and d["formulas"] == "verified" and d["delta_star"] > 0
    rc, out, _ = run(capsys, "steady", "--alpha", "0.9", "--method", "normal", "--formulas", "seed", "--json")
    d2 = json.loads(out)
    assert d2["method"] == "normal" and d2["formulas"] == "seed" and d2["kappa"] != d["kappa"]


def test_coefficients_json_has_uncertainty_for_every_coefficient(capsys):
    rc, out, _ = run(capsys, "coefficients", "--alpha", "0.8", "--delta-star", "0.1", "--json")
    d = json.loads(out)
    assert rc == 0 and KEYS <= set(d)
    assert set(d["uncertainty"]) == {"a2", "zeta0", "nu_eta", "nu_kappa", "eta", "kappa", "mu", "zeta1", "b2"}
    assert all(v >= 0 for v in d["uncertainty"].values())


def test_readable_tables(capsys):
    rc, out, _ = run(capsys, "coefficients", "--alpha", "0.8", "--delta-star", "0.1")
    assert rc == 0 and "eta" in out and "+-" in out and "{" not in out
    rc, out, _ = run(capsys, "steady", "--alpha", "0.8", "--dim", "3")
    assert rc == 0 and "kappa" in out


def test_reproduce_writes_figures_data_and_summary(tmp_path, capsys):
    rc, out, _ = run(capsys, "reproduce", "--out", str(tmp_path), "--quiet", "--formats", "png")
    assert rc == 0 and "wrote" in out
    for i in range(1, 10):
        assert (tmp_path / f"fig{i}.png").stat().st_size > 10_000
        rows = list(csv.DictReader(open(tmp_path / f"fig{i}.csv")))
        assert rows and set(rows[0]) == {"panel", "series", "x", "y", "uncertainty"}
    md = (tmp_path / "steady_summary.md").read_text()
    assert sum(line.startswith(("| 0.8 | closed", "| 0.8 | normal")) for line in md.splitlines()) == 4
    run_json = json.loads((tmp_path / "run.json").read_text())
    assert run_json["version"] and run_json["differing_figures"] == ["fig1", "fig4", "fig5", "fig6", "fig8", "fig9"]
    assert "fails" in (tmp_path / "claims.md").read_text()


def test_verify_seed_json_flags_the_two_printed_forms(capsys):
    rc, out, _ = run(capsys, "verify-seed", "--dims", "2", "--json")
    d = json.loads(out)
    assert rc == 0
    assert d["disagreeing"] == ["nu_kappa", "chi"] and d["all_verified_agree"] is True
    rc, out, _ = run(capsys, "verify-seed", "--dims", "2")
    assert "DISAGREES" in out and "Printed forms that disagree: nu_kappa, chi" in out
