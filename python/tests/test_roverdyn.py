"""The Python package against the CLI: the same documents, python-control on the exported
state space, errors with the CLI's messages, shards that make the whole sweep.

Run after ``pip install "./python[test]"`` (README): ``python -m pytest python/tests``. The CLI
binary is ``$ROVERDYN_BIN``, else ``target/debug/roverdyn`` (built by ``cargo test``), else
built here by Cargo.
"""

import json
import os
import pathlib
import subprocess
import threading

import numpy as np
import pytest

import roverdyn

ROOT = pathlib.Path(__file__).resolve().parents[2]
PAPER = ROOT / "examples" / "paper.toml"
TOWER = ROOT / "examples" / "tower.toml"


def cli_binary():
    given = os.environ.get("ROVERDYN_BIN")
    if given:
        return given
    built = ROOT / "target" / "debug" / "roverdyn"
    if not built.exists():
        subprocess.run(["cargo", "build", "-q", "-p", "roverdyn-cli"], cwd=ROOT, check=True)
    return str(built)


def cli(*args):
    out = subprocess.run([cli_binary(), *map(str, args)], cwd=ROOT, capture_output=True,
                         text=True)
    return out.returncode, out.stdout, out.stderr


def as_lists(node):
    if isinstance(node, np.ndarray):
        return node.tolist()
    if isinstance(node, dict):
        return {k: as_lists(v) for k, v in node.items()}
    if isinstance(node, list):
        return [as_lists(v) for v in node]
    return node


@pytest.mark.parametrize("model", [PAPER, TOWER])
def test_modal_is_the_cli_document(model):
    code, stdout, _ = cli("modal", model, "--format", "json")
    assert code == 0
    ours = roverdyn.Model.from_toml(model).modal()
    assert isinstance(ours["static_equilibrium"], np.ndarray)
    assert as_lists(ours) == json.loads(stdout)


def test_angles_are_the_cli_flags():
    code, stdout, _ = cli("modal", TOWER, "--format", "json", "--azimuth", "30", "--elevation",
                          "20")
    assert code == 0
    ours = roverdyn.Model.from_toml(TOWER).modal(azimuth_deg=30, elevation_deg=20)
    assert as_lists(ours) == json.loads(stdout)


def test_simulate_is_the_cli_csv():
    code, stdout, _ = cli("simulate", PAPER, "--duration", "0.5", "--dt", "0.001", "--road",
                          "harmonic", "--amplitude", "0.01", "--omega", "30", "--method", "rk4")
    assert code == 0
    names, data = roverdyn.Model.from_toml(PAPER).simulate(
        0.5, 0.001, method="rk4", road="harmonic", amplitude=0.01, omega=30)
    lines = stdout.splitlines()
    assert names == lines[0].split(",")
    expected = np.array([[float(v) for v in line.split(",")] for line in lines[1:]])
    assert data.shape == expected.shape == (501, len(names))
    assert np.array_equal(data, expected)


def test_initial_conditions_and_frf():
    model = roverdyn.Model.from_toml(PAPER)
    names, data = model.simulate(0.01, 0.001, initial={"y": 0.02}, initial_velocity={"phi": 0.1})
    assert data[0, names.index("y")] == 0.02
    assert data[0, names.index("phi_dot")] == 0.1
    code, stdout, _ = cli("frf", PAPER, "--points", "50")
    assert code == 0
    names, data = model.frf(points=50)
    assert names == stdout.splitlines()[0].split(",")
    assert data.shape == (50, len(names))


def test_comfort_is_the_cli_document():
    code, stdout, _ = cli("comfort", TOWER, "--class", "C", "--speed", "2", "--format", "json")
    assert code == 0
    ours = roverdyn.Model.from_toml(TOWER).comfort("C", 2)
    assert isinstance(ours["spectrum"]["frequency_hz"], np.ndarray)
    assert as_lists(ours) == json.loads(stdout)


@pytest.mark.parametrize("model", [PAPER, TOWER])
def test_python_control_reproduces_the_damped_eigenvalues(model):
    control = pytest.importorskip("control")
    m = roverdyn.Model.from_toml(model)
    ss = m.state_space()
    system = control.ss(ss["A"], ss["B"], ss["C"], ss["D"])
    poles = np.asarray(system.poles())
    for entry in m.modal()["damped"]:
        s = complex(entry["re"], entry["im"])
        assert np.min(np.abs(poles - s)) <= 1e-9 * abs(s)
    assert len(ss["states"]) == ss["A"].shape[0]
    assert len(ss["inputs"]) == ss["B"].shape[1] == ss["D"].shape[1]
    assert len(ss["outputs"]) == ss["C"].shape[0]


def paper_tables():
    tomllib = pytest.importorskip("tomllib")
    with open(PAPER, "rb") as f:
        return tomllib.load(f)


def test_from_dict_is_the_file():
    assert as_lists(roverdyn.Model.from_dict(paper_tables()).modal()) == as_lists(
        roverdyn.Model.from_toml(PAPER).modal())


def test_an_error_arrives_with_the_cli_message(tmp_path):
    tables = paper_tables()
    tables["suspension"][2]["stiffness"] = -5000.0
    with pytest.raises(roverdyn.RoverdynError) as caught:
        roverdyn.Model.from_dict(tables)
    assert isinstance(caught.value, ValueError)
    message = str(caught.value)
    assert "suspension 3" in message and "`stiffness` must be > 0, got -5000 N/m" in message
    assert "the model dict" in message
    # The same message as the CLI's for the same file.
    bad = tmp_path / "bad.toml"
    bad.write_text(PAPER.read_text().replace("stiffness = 50000.0", "stiffness = -5000.0", 1))
    code, stdout, stderr = cli("modal", bad)
    with pytest.raises(roverdyn.RoverdynError) as from_file:
        roverdyn.Model.from_toml(bad).modal()
    assert code == 2 and stdout == ""
    assert stderr.strip() == "error: " + str(from_file.value)
    with pytest.raises(roverdyn.RoverdynError, match="duration"):
        roverdyn.Model.from_toml(PAPER).simulate(-1, 0.001)
    with pytest.raises(roverdyn.RoverdynError, match="matches no parameter"):
        roverdyn.sweep(PAPER, {"suspension.*.dampng": (1, 2, 1)})


def test_sweep_shards_make_the_whole_design():
    vary = {"suspension.*.damping": (200, 800, 100), "body.mass": (100, 200, 10)}
    whole = roverdyn.sweep(PAPER, vary)
    code, stdout, _ = cli("sweep", PAPER, "--vary", "suspension.*.damping=200:800:100",
                          "--vary", "body.mass=100:200:10")
    assert code == 0
    assert len(whole["variant"]) == len(stdout.splitlines()) - 1 == 77
    assert np.array_equal(whole["variant"], np.arange(77))
    shards = [roverdyn.sweep(PAPER, vary, shard=(k, 3), jobs=1) for k in (1, 2, 3)]
    for key, column in whole.items():
        joined = np.concatenate([s[key] for s in shards])
        order = np.argsort(np.concatenate([s["variant"] for s in shards]))
        if column.dtype == object:
            assert list(joined[order]) == list(column)
        else:
            assert np.array_equal(joined[order], column)


def test_an_invalid_variant_is_a_nan_row_with_its_error():
    out = roverdyn.sweep(PAPER, {"suspension.1.stiffness": (-1000, 1000, 1000)})
    assert np.isnan(out["omega_1"][0]) and "`stiffness` must be > 0" in out["error"][0]
    assert np.isfinite(out["omega_1"][2]) and out["error"][2] == ""


def test_calls_run_in_parallel_threads():
    model = roverdyn.Model.from_toml(TOWER)
    expected = as_lists(model.modal())
    results = []

    def work():
        results.append(as_lists(model.modal()))

    threads = [threading.Thread(target=work) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert results == [expected] * 4


def test_check_and_comfort_sweeps():
    vary = {"suspension.*.damping": (100, 900, 400)}
    checks = roverdyn.sweep(PAPER, vary, what="check", limits=str(ROOT / "examples" / "limits.toml"))
    assert checks["pass"].dtype == bool and len(checks["pass"]) == 3
    assert np.all(np.diff(checks["damping"]) > 0)
    ride = roverdyn.sweep(PAPER, vary, what="comfort", road_class="C", speed=2)
    assert np.all(np.diff(ride["weighted_rms_total"]) < 0)
