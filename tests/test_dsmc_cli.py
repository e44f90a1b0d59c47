"""``deltagas dsmc ...``: JSON output, one-line errors, checkpoint/resume through the command line."""

import json

import pytest

from deltagas.cli import main


def run(capsys, *argv):
    rc = main(["dsmc", *argv])
    out, err = capsys.readouterr()
    return rc, out, err


STEADY = ["steady", "--alpha", "0.8", "--n", "2000", "--t-equil", "10", "--t-run", "64", "--quiet", "--json"]


def test_steady_json_has_the_promised_keys(capsys, tmp_path):
    rc, out, _ = run(capsys, *STEADY, "--out", str(tmp_path / "r.json"))
    assert rc == 0
    d = json.loads(out)
    for key in ("delta_star", "a2", "T"):
        assert set(d[key]) >= {"mean", "err"} and d[key]["err"] > 0
    assert d["collisions"] > 0 and d["wall_s"] > 0
    assert d["parameters"]["alpha"] == 0.8 and d["parameters"]["n"] == 2000 and d["parameters"]["seed"] == 0
    assert d["alpha"] == 0.8 and d["seed"] == 0 and d["version"]
    rec = json.loads((tmp_path / "r.json").read_text())
    assert rec["command"] == "dsmc steady" and rec["version"] and rec["parameters"]["seed"] == 0
    assert rec["result"]["delta_star"] == d["delta_star"]


@pytest.mark.parametrize("argv,name", [
    (["steady", "--alpha", "0"], "alpha"),
    (["steady", "--alpha", "0.9", "--n", "10"], "n"),
    (["steady", "--alpha", "0.9", "--dim", "5"], "dim"),
    (["steady", "--alpha", "0.9", "--dtau", "9"], "dtau"),
    (["steady", "--alpha", "0.9", "--delta", "-1"], "delta"),
    (["relax", "--alpha", "0.9", "--t0-ratio", "-2"], "t0_ratio"),
    (["viscosity", "--alpha", "0.9", "--dt", "5"], "dt"),
    (["viscosity", "--alpha", "0.9", "--cell", "9"], "cell"),
    (["cool", "--alpha", "1"], "alpha"),
    (["steady", "--alpha", "0.9", "--resume"], "checkpoint"),
])
def test_bad_input_exits_2_with_one_line_naming_the_parameter(capsys, argv, name):
    rc, out, err = run(capsys, *argv, "--quiet")
    assert rc == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("deltagas: error:") and name in lines[0]


def test_interrupted_run_resumes_to_the_same_answer(capsys, tmp_path):
    rc, out, _ = run(capsys, *STEADY, "--chunk-steps", "50")
    ref = json.loads(out)
    ck = tmp_path / "ck.npz"
    rc, out, err = run(capsys, *STEADY, "--chunk-steps", "50", "--checkpoint", str(ck), "--max-chunks", "2")
    assert rc == 0 and not json.loads(out)["complete"] and "resume" in err
    rc, out, _ = run(capsys, *STEADY, "--chunk-steps", "70", "--checkpoint", str(ck), "--resume")
    got = json.loads(out)
    assert got["complete"]
    for key in ("delta_star", "a2", "a3", "T", "zeta_bar", "collisions"):
        assert got[key] == ref[key]
    # a checkpoint of another run is refused, naming the parameter
    rc, _, err = run(capsys, *["--alpha" if a == "--alpha" else a for a in STEADY[:2]], "0.7", *STEADY[3:],
                     "--checkpoint", str(ck), "--resume")
    assert rc == 2 and "alpha" in err


def test_relax_cool_viscosity_and_figure(capsys, tmp_path):
    rc, out, _ = run(capsys, "relax", "--alpha", "0.8", "--t0-ratio", "10", "--n", "2000", "--replicas", "2",
                     "--t-max", "20", "--transient", "5", "--out-dir", str(tmp_path), "--quiet", "--json")
    d = json.loads(out)
    assert rc == 0 and d["t0_ratio"] == 10 and len(d["a2"]) == len(d["s"])
    assert list(tmp_path.glob("relax_alpha0.8_T010_maxwell.csv"))
    rec = json.loads((tmp_path / "relax_alpha0.8_T010_maxwell.json").read_text())
    assert rec["version"] and rec["parameters"]["seed"] == 0 and rec["result"]["t0_ratio"] == 10
    rc, out, _ = run(capsys, "relax", "--alpha", "0.8", "--t0-ratio", "10", "0.1", "--n", "2000", "--replicas", "3",
                     "--t-max", "20", "--transient", "5", "--out-dir", str(tmp_path), "--quiet", "--json")
    d = json.loads(out)
    assert rc == 0 and len(d["runs"]) == 2 and "collapse_chi2" in d and d["bins"]
    assert (tmp_path / "dsmc_relax_collapse_alpha0.8.png").exists()
    assert json.loads((tmp_path / "dsmc_relax_collapse_alpha0.8.json").read_text())["result"]["collapse_dof"] >= 0
    rc, out, _ = run(capsys, "cool", "--alpha", "0.8", "--n", "2000", "--t-max", "40", "--transient", "10", "--quiet",
                     "--json")
    assert rc == 0 and "a2_sonine" in json.loads(out)
    rc, out, _ = run(capsys, "viscosity", "--alpha", "1", "--k-l", "0.5", "--replicas", "4", "--kicks", "1",
                     "--per-cell", "10", "--quiet", "--json")
    d = json.loads(out)
    assert rc == 0 and set(d["eta_bar"]) >= {"mean", "err"} and d["parameters"]["k_l"] == 0.5
    steady_json = tmp_path / "s.json"
    rc, out, _ = run(capsys, *STEADY, "--out", str(steady_json))
    src = tmp_path / "fig.json"
    src.write_text(json.dumps({"steady": [json.loads(steady_json.read_text())["result"]],
                               "viscosity": [{"alpha": 1.0, "eta_bar": d["eta_bar"], "label": "test"}]}))
    rc, out, _ = run(capsys, "figure", "--from", str(src), "--out-dir", str(tmp_path), "--formats", "png", "--json")
    assert rc == 0 and (tmp_path / "dsmc_vs_theory.png").exists() and (tmp_path / "dsmc_vs_theory.csv").exists()


def test_ctrl_c_writes_a_checkpoint_and_resume_gives_the_uninterrupted_answer(tmp_path):
    """A real SIGINT to a running `deltagas dsmc steady`: exit status 130, a checkpoint, and --resume ends with
    the same numbers as the uninterrupted run."""
    import signal
    import subprocess
    import sys
    import time

    import threading

    argv = [sys.executable, "-m", "deltagas", "dsmc", "steady", "--alpha", "0.8", "--n", "20000", "--t-equil", "10",
            "--t-run", "300", "--json", "--chunk-steps", "20", "--threads", "1"]
    ck = tmp_path / "ck.npz"
    proc = subprocess.Popen(argv + ["--checkpoint", str(ck)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    err_chunks = []

    def read_err():
        while True:
            c = proc.stderr.read(1)
            if not c:
                break
            err_chunks.append(c)

    reader = threading.Thread(target=read_err, daemon=True)
    reader.start()
    t0 = time.time()
    while "step/s" not in "".join(err_chunks) and proc.poll() is None and time.time() - t0 < 120:
        time.sleep(0.05)  # wait until the progress bar shows that chunks are being run
    proc.send_signal(signal.SIGINT)
    proc.stdout.read()  # drain the pipe
    proc.wait(timeout=120)
    reader.join(timeout=10)
    err = "".join(err_chunks)
    if proc.returncode == 0:
        pytest.skip("the run finished before the interrupt")
    assert proc.returncode == 130 and ck.exists() and "interrupted at step" in err
    argv.append("--quiet")
    resumed = subprocess.run(argv + ["--checkpoint", str(ck), "--resume"], capture_output=True, text=True, timeout=300)
    assert resumed.returncode == 0, resumed.stderr
    ref = subprocess.run(argv, capture_output=True, text=True, timeout=300)
    a, b = json.loads(resumed.stdout), json.loads(ref.stdout)
    for key in ("delta_star", "a2", "T", "collisions"):
        assert a[key] == b[key]
