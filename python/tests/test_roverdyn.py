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


def test_a_drop_with_contact_is_the_cli_csv():
    code, stdout, _ = cli("simulate", PAPER, "--duration", "0.5", "--initial", "y=0.03",
                          "--contact", "unilateral")
    assert code == 0
    names, data = roverdyn.Model.from_toml(PAPER).simulate(
        0.5, 0.001, initial={"y": 0.03}, contact="unilateral")
    lines = stdout.splitlines()
    assert names == lines[0].split(",")
    assert names[-6:] == [f"contact_{i}" for i in range(1, 7)]
    expected = np.array([[float(v) for v in line.split(",")] for line in lines[1:]])
    assert np.array_equal(data, expected)
    # In the air at the start, on the road later.
    assert set(data[:, -6:].ravel()) == {0.0, 1.0}
    with pytest.raises(roverdyn.RoverdynError, match="--method exact: the exact method needs"):
        roverdyn.Model.from_toml(PAPER).simulate(0.5, 0.001, method="exact", contact="unilateral")
    with pytest.raises(roverdyn.RoverdynError, match="contact"):
        roverdyn.Model.from_toml(PAPER).simulate(0.5, 0.001, contact="sticky")
    # What happened, as the CLI's --output summary says it.
    names2, data2, flights = roverdyn.Model.from_toml(PAPER).simulate(
        0.5, 0.001, initial={"y": 0.03}, contact="unilateral", flights=True)
    assert np.array_equal(data2, data)
    assert flights["summary"].startswith("contact: 1 lost the road ")
    assert [e["label"] for e in flights["elements"]] == [str(i) for i in range(1, 7)]
    assert all(e["lost"] >= 1 and 0 < e["longest"] <= e["airborne"] < 0.5
               for e in flights["elements"])
    assert flights["stops"] == []
    _, _, nothing = roverdyn.Model.from_toml(PAPER).simulate(0.1, 0.001, flights=True)
    assert nothing is None


def test_a_manoeuvre_is_the_cli_csv():
    code, stdout, _ = cli("simulate", TOWER, "--duration", "1", "--road", "bump", "--height",
                          "0.03", "--length", "0.3", "--start", "1.2", "--method", "dopri5",
                          "--energy", "--speed-profile", "0:2,0.3:2,1:0.6", "--curvature",
                          "0:0,1:0.1")
    assert code == 0
    names, data = roverdyn.Model.from_toml(TOWER).simulate(
        1.0, 0.001, method="dopri5", road="bump", height=0.03, length=0.3, start=1.2,
        energy=True, speed_profile=[(0, 2), (0.3, 2), (1, 0.6)],
        curvature=np.array([[0.0, 0.0], [1.0, 0.1]]))
    lines = stdout.splitlines()
    assert names == lines[0].split(",")
    assert names[-5:] == ["s", "v", "a_x", "a_z", "manoeuvre_work"]
    expected = np.array([[float(v) for v in line.split(",")] for line in lines[1:]])
    assert np.array_equal(data, expected)
    with pytest.raises(roverdyn.RoverdynError, match="--speed-profile: `speed` point 1"):
        roverdyn.Model.from_toml(TOWER).simulate(1.0, 0.001, speed_profile=[(0, -1)])
    with pytest.raises(roverdyn.RoverdynError, match="speed_profile: expected"):
        roverdyn.Model.from_toml(TOWER).simulate(1.0, 0.001, speed_profile=[1, 2])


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
    with pytest.warns(roverdyn.RoverdynWarning, match="suspension 5 at 2 m/s: lift ratio"):
        ours = roverdyn.Model.from_toml(TOWER).comfort("C", 2)
    assert isinstance(ours["spectrum"]["frequency_hz"], np.ndarray)
    assert as_lists(ours) == json.loads(stdout)
    assert ours["linear_valid"] is False
    with pytest.warns(roverdyn.RoverdynWarning, match=r"\[ride\]: suspension 5"):
        verdict = roverdyn.Model.from_toml(PAPER).check(ROOT / "examples" / "limits.toml")
    assert all(c["linear_valid"] is False for c in verdict["checks"] if c["name"].startswith("ride "))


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
        roverdyn.Model.from_toml(bad)  # at once, not at the first analysis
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


def csv_columns(text):
    """The CLI's sweep CSV as columns typed as ``roverdyn.sweep`` gives them."""
    import csv
    import io
    reader = csv.reader(io.StringIO(text))
    header = next(reader)
    columns = list(zip(*reader)) or [()] * len(header)
    out = {}
    for name, values in zip(header, columns):
        if name == "variant":
            out[name] = np.asarray([int(v) for v in values], dtype=np.int64)
        elif name == "error":
            out[name] = np.asarray(values, dtype=object)
        elif name == "pass":
            out[name] = np.asarray([v == "true" for v in values], dtype=bool)
        else:
            out[name] = np.asarray([float(v) if v else np.nan for v in values], dtype=float)
    return out


SWEEPS = [
    ({"suspension.*.damping": (50, 800, 5), "body.mass": (100, 400, 50)}, {}, []),
    ({"suspension.1.stiffness": (-1000, 1000, 500)}, {}, []),
    ({"body.mass": (100, 400, 1)}, {"design": "lhs", "samples": 500, "seed": 5},
     ["--design", "lhs", "--samples", "500", "--seed", "5"]),
    ({"body.mass": (100, 400, 1), "suspension.*.stiffness": (1e4, 3e4, 1)},
     {"design": "sobol", "samples": 300}, ["--design", "sobol", "--samples", "300"]),
    ({"suspension.*.damping": (0, 800, 100)}, {"what": "comfort", "road_class": "C", "speed": 2},
     ["--what", "comfort", "--class", "C", "--speed", "2"]),
    ({"suspension.*.damping": (0, 800, 100)},
     {"what": "check", "limits": ROOT / "examples" / "limits.toml", "shard": (2, 3)},
     ["--what", "check", "--limits", ROOT / "examples" / "limits.toml", "--shard", "2/3"]),
]


@pytest.mark.parametrize("vary, options, flags", SWEEPS)
def test_sweep_is_the_cli_csv_to_the_bit(vary, options, flags):
    ours = roverdyn.sweep(PAPER, vary, **options)
    args = []
    for key, (start, stop, step) in vary.items():
        args += ["--vary", f"{key}={start}:{stop}:{step}"]
    code, stdout, stderr = cli("sweep", PAPER, *args, *flags)
    assert code == 0, stderr
    theirs = csv_columns(stdout)
    assert list(ours) == list(theirs)
    for name, column in theirs.items():
        assert ours[name].dtype == column.dtype, name
        if column.dtype == float:
            # Bit for bit: the CSV's shortest digits read back to the same doubles.
            assert np.array_equal(ours[name], column, equal_nan=True), name
        else:
            assert list(ours[name]) == list(column), name


def test_sweep_of_a_model_in_memory_names_it_and_takes_limits_as_a_dict():
    model = roverdyn.Model.from_dict(roverdyn.Model.from_toml(PAPER).to_dict())
    out = roverdyn.sweep(model, {"suspension.2.stiffness": (-1, 1, 2)})
    assert out["error"][0].startswith("the model dict: ") and out["error"][1] == ""
    assert np.array_equal(out["suspension.2.stiffness"], [-1.0, 1.0])
    limits = {"min_damping": 0.99}
    checks = roverdyn.sweep(model, {"body.mass": 250.0}, what="check", limits=limits)
    assert checks["pass"].tolist() == [False]
    with pytest.raises(roverdyn.RoverdynError, match="the limits dict"):
        roverdyn.sweep(model, {"body.mass": 250.0}, what="check", limits={"min_dampng": 1})


@pytest.mark.parametrize("options, message", [
    ({"what": "modes"}, "what: expected"),
    ({"design": "random"}, "design: expected"),
    ({"design": "lhs"}, "--design lhs needs --samples"),
    ({"what": "comfort", "speed": 2}, "--what comfort needs --class"),
    ({"limits": {}}, "--limits applies to --what check"),
    ({"shard": (4, 3)}, "--shard: expected K/N"),
    ({"jobs": 0}, "--jobs must be at least 1"),
])
def test_sweep_refuses_bad_options(options, message):
    with pytest.raises(roverdyn.RoverdynError, match=message):
        roverdyn.sweep(PAPER, {"body.mass": (100, 200, 50)}, **options)
    with pytest.raises(roverdyn.RoverdynError, match=r"expected \(from, to, step\)"):
        roverdyn.sweep(PAPER, {"body.mass": (100, 200)})


LONG_CALLS = {
    # 10^5 ride variants take minutes.
    "sweep": f"roverdyn.sweep({str(PAPER)!r}, {{'suspension.*.damping': (1, 1e5, 1)}}, "
             "what='comfort', road_class='C', speed=2)",
    # 10^6 points of the 12-DOF tower take about a minute.
    "map": f"roverdyn.Model.from_toml({str(TOWER)!r}).map(azimuth=(0, 359.9, 0.1), "
           "elevation=(0, 55.2, 0.2))",
}


@pytest.mark.parametrize("call", sorted(LONG_CALLS))
def test_ctrl_c_stops_a_long_call_within_a_second(call):
    import signal
    import sys
    import time
    script = (
        "import sys, roverdyn\n"
        "print('start', flush=True)\n"
        "try:\n"
        f"    {LONG_CALLS[call]}\n"
        "except KeyboardInterrupt:\n"
        "    print('interrupted', flush=True)\n"
        "    sys.exit(0)\n"
        "print('finished', flush=True)\n"
    )
    child = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True)
    assert child.stdout.readline().strip() == "start"
    time.sleep(1.5)  # well into the call
    sent = time.monotonic()
    child.send_signal(signal.SIGINT)
    out, err = child.communicate(timeout=30)
    elapsed = time.monotonic() - sent
    assert child.returncode == 0, err
    assert out.strip() == "interrupted"
    assert elapsed < 1.0, f"{elapsed:.2f} s after the signal"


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


def test_a_model_is_an_immutable_value(tmp_path):
    model = roverdyn.Model.from_toml(PAPER)
    softer = model.with_values({"suspension.*.damping": 200.0, "body.mass": 150.0})
    assert model.get("suspension.3.damping") == 80.0 and model.get("body.mass") == 144.0
    assert softer.get("suspension.3.damping") == 200.0 and softer.get("body.mass") == 150.0
    assert softer != model and model == roverdyn.Model.from_toml(PAPER)
    with pytest.raises(AttributeError):
        model.path = "elsewhere.toml"
    # The changed model is the edited file: the same modes as the CLI's of its text.
    written = tmp_path / "softer.toml"
    softer.to_toml(written)
    code, stdout, _ = cli("modal", written, "--format", "json")
    assert code == 0
    assert as_lists(softer.modal()) == json.loads(stdout)
    assert roverdyn.Model.from_toml(written) == softer
    assert roverdyn.Model.from_dict(softer.to_dict()) == softer


def test_parameters_by_key_path():
    model = roverdyn.Model.from_toml(TOWER)
    assert model.dof[:3] == ["y", "theta", "phi"] and len(model.dof) == len(model.modal()["dof"])
    keys = model.params("suspension.*.damping")
    assert len(keys) == 6 and all(k.endswith(".damping") for k in keys)
    assert model.parameters()["body.mass"] == model.get("body.mass")
    turned = model.with_values({"tower.azimuth_deg": 30.0})
    assert turned.get("tower.azimuth_deg") == 30.0
    assert as_lists(turned.modal()) == as_lists(model.modal(azimuth_deg=30.0))


def test_bad_values_are_refused_when_made():
    model = roverdyn.Model.from_toml(PAPER)
    with pytest.raises(roverdyn.RoverdynError, match="body: `mass` must be > 0") as caught:
        model.with_values({"body.mass": -1.0})
    assert str(PAPER) in str(caught.value)
    with pytest.raises(roverdyn.RoverdynError, match="no parameter of the model matches"):
        model.with_values({"suspension.*.dampng": 1.0})
    with pytest.raises(roverdyn.RoverdynError, match="named by two keys"):
        model.with_values({"suspension.*.damping": 1.0, "suspension.2.damping": 2.0})
    with pytest.raises(roverdyn.RoverdynError, match="expected a number"):
        model.with_values({"body.mass": "heavy"})
    tables = paper_tables()
    tables["body"]["mass"] = -3.0
    with pytest.raises(roverdyn.RoverdynError, match="the model dict"):
        roverdyn.Model.from_dict(tables)
    tables["body"]["mass"] = object()
    with pytest.raises(roverdyn.RoverdynError, match="body.mass"):
        roverdyn.Model.from_dict(tables)


@pytest.mark.parametrize("model", [PAPER, TOWER])
def test_matrices_are_the_state_space_and_the_static_load(model):
    m = roverdyn.Model.from_toml(model)
    mats = m.matrices()
    n = len(m.dof)
    for key in ("M", "C", "K"):
        assert mats[key].shape == (n, n) and np.array_equal(mats[key], mats[key].T)
    assert mats["B_u"].shape[0] == mats["B_v"].shape[0] == n and mats["f_g"].shape == (n,)
    # The exported state space's lower blocks are -M^-1 K and -M^-1 C.
    ss = m.state_space()
    a = ss["A"]
    scale = np.max(np.abs(a))
    assert np.allclose(a[n:, :n], -np.linalg.solve(mats["M"], mats["K"]), rtol=0, atol=1e-12 * scale)
    assert np.allclose(a[n:, n:], -np.linalg.solve(mats["M"], mats["C"]), rtol=0, atol=1e-12 * scale)
    # K q_st = f_g at the static equilibrium the modal analysis reports.
    q_st = m.modal()["static_equilibrium"]
    load = mats["K"] @ q_st
    assert np.allclose(load, mats["f_g"], rtol=1e-12, atol=1e-12 * np.max(np.abs(mats["f_g"])))


def test_simulate_writes_output_and_returns_the_data(tmp_path):
    model = roverdyn.Model.from_toml(PAPER)
    mine = tmp_path / "mine.csv"
    names, data = model.simulate(0.3, 0.001, road="bump", height=0.02, length=0.3, speed=1.0,
                                 energy=True, output=mine)
    theirs = tmp_path / "theirs.csv"
    code, _, _ = cli("simulate", PAPER, "--duration", "0.3", "--dt", "0.001", "--road", "bump",
                     "--height", "0.02", "--length", "0.3", "--speed", "1", "--energy",
                     "--output", theirs)
    assert code == 0
    assert mine.read_bytes() == theirs.read_bytes()
    lines = theirs.read_text().splitlines()
    assert names == lines[0].split(",") and data.shape == (301, len(names))
    assert np.array_equal(data, np.array([[float(v) for v in l.split(",")] for l in lines[1:]]))


def test_a_slew_runs_by_default_as_the_cli_runs_it():
    model = roverdyn.Model.from_toml(TOWER)
    names, data = model.simulate(0.5, 0.001, slew={"azimuth_deg": (0, 90)}, slew_duration=0.3,
                                 energy=True)
    code, stdout, _ = cli("simulate", TOWER, "--duration", "0.5", "--dt", "0.001", "--slew",
                          "azimuth_deg=0:90", "--slew-duration", "0.3", "--energy")
    assert code == 0
    lines = stdout.splitlines()
    assert names == lines[0].split(",")
    assert np.array_equal(data, np.array([[float(v) for v in l.split(",")] for l in lines[1:]]))
    assert data[-1, names.index("azimuth_deg")] == 90.0


def test_simulate_warns_and_refuses_as_the_cli():
    model = roverdyn.Model.from_toml(TOWER)
    with pytest.warns(roverdyn.RoverdynWarning, match="newmark with dt"):
        model.simulate(0.01, 0.005, method="newmark")
    with pytest.raises(roverdyn.RoverdynError, match="unknown option `amplitud`"):
        model.simulate(0.1, 0.001, road="harmonic", amplitud=0.01)
    with pytest.raises(roverdyn.RoverdynError, match="method"):
        model.simulate(0.1, 0.001, method="euler")
    with pytest.raises(roverdyn.RoverdynError, match="`dt` must be finite and > 0"):
        model.simulate(0.1, -0.001)
    softer = roverdyn.Model.from_dict(paper_tables()).with_values({"suspension.*.damping": 0.0})
    names, data = softer.simulate(0.05, 0.001, initial={"y": 0.01})
    assert data[0, names.index("y")] == 0.01


def test_the_type_stubs_cover_the_api():
    import ast
    package = pathlib.Path(roverdyn.__file__).parent
    assert (package / "py.typed").exists()
    stubs = ast.parse((package / "__init__.pyi").read_text())
    declared = {node.name: node for node in stubs.body
                if isinstance(node, (ast.ClassDef, ast.FunctionDef))}
    assert set(roverdyn.__all__) <= set(declared)
    methods = {n.name for n in declared["Model"].body if isinstance(n, ast.FunctionDef)}
    public = {name for name in dir(roverdyn.Model) if not name.startswith("_")}
    assert public <= methods, public - methods
    # Every public call documents itself (help() shows it).
    for name in public:
        assert getattr(roverdyn.Model, name).__doc__, name


def test_simulate_output_is_all_or_nothing_and_never_an_input(tmp_path):
    copy = tmp_path / "model.toml"
    copy.write_text(PAPER.read_text())
    model = roverdyn.Model.from_toml(copy)
    with pytest.raises(roverdyn.RoverdynError, match="is the model file this run reads"):
        model.simulate(0.1, 0.001, output=copy)
    assert copy.read_text() == PAPER.read_text()
    target = tmp_path / "out.csv"
    with pytest.raises(roverdyn.RoverdynError):
        model.simulate(0.1, 0.001, road="bump", height=0.01, output=target)  # no --length
    assert not target.exists() and list(tmp_path.iterdir()) == [copy]


def test_comfort_and_state_space_of_a_model_in_memory(tmp_path):
    stiffer = roverdyn.Model.from_toml(TOWER).with_values({"tower.mount.*.stiffness": 3.0e5})
    written = tmp_path / "stiffer.toml"
    stiffer.to_toml(written)
    code, stdout, _ = cli("comfort", written, "--class", "B", "--speed", "3", "--format", "json",
                          "--point", "0.1,0.5,0", "--body", "tower")
    assert code == 0
    ours = stiffer.comfort("B", 3, point=(0.1, 0.5, 0), body="tower")
    assert as_lists(ours) == json.loads(stdout)
    code, stdout, _ = cli("export", written, "--azimuth", "40")
    assert code == 0
    assert as_lists(stiffer.state_space(azimuth_deg=40)) == json.loads(stdout)
    with pytest.raises(roverdyn.RoverdynError, match="class"):
        stiffer.comfort("Z", 3)


def test_frf_is_the_cli_table():
    model = roverdyn.Model.from_toml(TOWER)
    code, stdout, _ = cli("frf", TOWER, "--from", "1", "--to", "300", "--points", "120",
                          "--suspension", "4", "--azimuth", "60")
    assert code == 0
    names, data = model.frf(from_=1, to=300, points=120, suspension=4, azimuth=60)
    lines = stdout.splitlines()
    assert names == lines[0].split(",")
    assert np.array_equal(data, np.array([[float(v) for v in l.split(",")] for l in lines[1:]]))
    with pytest.raises(roverdyn.RoverdynError, match="--suspension"):
        model.frf(suspension=9)


def test_check_and_sensitivity_are_the_cli_documents():
    limits = ROOT / "examples" / "limits.toml"
    model = roverdyn.Model.from_toml(TOWER)
    code, stdout, _ = cli("check", TOWER, "--limits", limits, "--format", "json")
    document = json.loads(stdout)
    assert code == (0 if document["pass"] else 1)
    assert as_lists(model.check(limits)) == document
    tomllib = pytest.importorskip("tomllib")
    with open(limits, "rb") as f:
        assert as_lists(model.check(tomllib.load(f))) == document
    code, stdout, _ = cli("check", PAPER, "--format", "json")
    assert as_lists(roverdyn.Model.from_toml(PAPER).check()) == json.loads(stdout)
    with pytest.raises(roverdyn.RoverdynError, match="the limits dict: ride.class"):
        model.check({"ride": {"class": "Q"}})
    code, stdout, _ = cli("sensitivity", PAPER, "--format", "json")
    assert code == 0
    s = roverdyn.Model.from_toml(PAPER).sensitivity()
    assert s["d_omega"].shape == (3, len(s["parameters"]))  # modes x parameters
    assert as_lists(s) == json.loads(stdout)


def test_tune_is_the_cli_document_and_returns_the_tuned_model(tmp_path):
    model = roverdyn.Model.from_toml(PAPER)
    limits, free = ROOT / "examples" / "damping.toml", ROOT / "examples" / "free.toml"
    tuned, report = model.tune(limits, free)
    written = tmp_path / "tuned.toml"
    code, stdout, stderr = cli("tune", PAPER, "--limits", limits, "--free", free, "--output",
                               written, "--format", "json")
    assert code == 0, stderr
    theirs = json.loads(stdout)
    assert theirs.pop("output") == str(written) and report.pop("output") is None
    assert as_lists(report) == theirs
    assert tuned == roverdyn.Model.from_toml(written)
    assert tuned.check(limits)["pass"] and not model.check(limits)["pass"]
    assert model.get("suspension.1.damping") == 80.0  # unchanged
    after = report["parameters"][0]["after"]
    assert tuned.get("suspension.6.damping") == after
    # The free parameters as a dict of the file's tables: the same search.
    groups = {"free": [{"keys": ["suspension.*.damping"], "min": 10.0, "max": 5000.0}]}
    again, same = model.tune(str(limits), groups)
    assert again == tuned and same["evaluations"] == theirs["evaluations"]


def test_a_tune_that_cannot_pass_says_so_and_bad_free_groups_are_refused(tmp_path):
    model = roverdyn.Model.from_toml(PAPER)
    limits = {"min_damping": 0.99, "ride": {"points": 2, "speed": [0.5, 1.0]}}
    best, report = model.tune(limits, ROOT / "examples" / "free.toml")
    assert report["pass"] is False and report["after"]["pass"] is False
    assert best != model  # the best design found, returned for inspection
    with pytest.raises(roverdyn.RoverdynError, match="the free dict: free 1: `suspension.*.springiness`"):
        model.tune(None, {"free": [{"keys": ["suspension.*.springiness"], "min": 1.0, "max": 2.0}]})
    with pytest.raises(roverdyn.RoverdynError, match="the free dict"):
        model.tune(None, {"free": [{"keys": ["suspension.*.damping"], "min": 2.0, "max": 1.0}]})
    with pytest.raises(roverdyn.RoverdynError, match="cannot read the file"):
        model.tune(None, tmp_path / "missing.toml")


def test_map_is_the_cli_csv_to_the_bit():
    model = roverdyn.Model.from_toml(TOWER)
    ours = model.map(azimuth=(0, 180, 5), elevation=(0, 60, 15))
    code, stdout, stderr = cli("map", TOWER, "--azimuth", "0:180:5", "--elevation", "0:60:15")
    assert code == 0, stderr
    theirs = csv_columns(stdout)
    assert list(ours) == list(theirs) and len(ours["azimuth_deg"]) == 37 * 5
    for name, column in theirs.items():
        assert np.array_equal(ours[name], column), name
    grid = ours["omega_1"].reshape(5, 37)
    assert np.array_equal(grid[:, 0], ours["omega_1"][::37])
    # One value, and the model's own angles by default.
    one = model.map(azimuth=30.0)
    assert one["azimuth_deg"].tolist() == [30.0] and len(one["elevation_deg"]) == 1
    assert model.map()["omega_1"][0] == model.modal()["undamped"][0]["omega"]


def test_map_refuses_what_the_cli_refuses():
    with pytest.raises(roverdyn.RoverdynError, match="roverdyn map needs a .tower. table"):
        roverdyn.Model.from_toml(PAPER).map(azimuth=(0, 10, 5))
    model = roverdyn.Model.from_toml(TOWER)
    for bad, message in [((0, 360, 1e300), "--azimuth"), ((0, 1), "azimuth: expected"),
                         ((0, 1e7, 1e-3), "more than")]:
        with pytest.raises(roverdyn.RoverdynError, match=message):
            model.map(azimuth=bad)


def test_a_modal_result_is_the_document_and_shows_its_table():
    modes = roverdyn.Model.from_toml(TOWER).modal()
    assert isinstance(modes, dict) and isinstance(modes, roverdyn.Modal)
    page = modes._repr_html_()
    assert page.count("<tr>") == 1 + len(modes["undamped"]) + 1 + len(modes["damped"])
    assert f"{modes['undamped'][0]['omega']:.6f}" in page
    assert f"{modes['damped'][-1]['zeta']:.6f}" in page
    assert "<code>theta_w</code>" in page or "<code>phi_w</code>" in page


def test_ctrl_c_around_the_first_array_is_a_keyboard_interrupt():
    # numpy's API is loaded at import: a signal pending when the first array is made used to
    # make the numpy crate panic (pyo3's PanicException, not KeyboardInterrupt).
    import sys
    script = (
        "import os, signal, sys, threading, roverdyn\n"
        f"m = roverdyn.Model.from_toml({str(TOWER)!r})\n"
        "threading.Timer(0.2, lambda: os.kill(os.getpid(), signal.SIGINT)).start()\n"
        "try:\n"
        "    m.frf(0.1, 100.0, 200000)\n"
        "    m.frf(0.1, 100.0, 200000)\n"
        "except KeyboardInterrupt:\n"
        "    print('interrupted')\n"
        "    sys.exit(0)\n"
        "print('finished')\n"
    )
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                         timeout=120)
    assert out.returncode == 0 and "PanicException" not in out.stderr, out.stderr
    assert out.stdout.strip() in ("interrupted", "finished")


def test_dicts_are_named_as_what_they_are_and_names_cannot_splice_flags(tmp_path):
    model = roverdyn.Model.from_toml(PAPER)
    with pytest.raises(roverdyn.RoverdynError, match=r"^the limits dict: a key must be a string"):
        model.check({2: 1})
    with pytest.raises(roverdyn.RoverdynError, match=r"^the free dict: a key must be a string"):
        model.tune(None, {1: 2})
    with pytest.raises(roverdyn.RoverdynError, match=r"^the limits dict: a: a object is not"):
        model.check({"a": object()})
    with pytest.raises(roverdyn.RoverdynError, match=r"^the limits dict: line") as e:
        roverdyn.sweep(model, {"body.mass": 200.0}, what="check", limits={"bogus": 1})
    assert "RoverdynError" not in str(e.value)
    with pytest.raises(roverdyn.RoverdynError, match="is not a name"):
        model.simulate(1.0, 0.01, initial={"y=1,phi": 1.0})
    with pytest.raises(roverdyn.RoverdynError, match="without `=`"):
        roverdyn.sweep(model, {"suspension.*.damping=100:200:100": 5.0})
    for shard in [(1.5, 2), ("1", "2"), (1,), (True, 2)]:
        with pytest.raises(roverdyn.RoverdynError, match="shard: expected"):
            roverdyn.sweep(model, {"body.mass": 200.0}, shard=shard)
    # The run's own message for a bad step, as the CLI's, not the memory budget's.
    code, _, stderr = cli("simulate", PAPER, "--duration", "1", "--dt", "0")
    with pytest.raises(roverdyn.RoverdynError) as e:
        model.simulate(1.0, 0.0)
    assert code == 2 and stderr.strip() == "error: " + str(e.value)
    # Two bands of one name would be one column twice: refused by the limits themselves.
    bands = {"band": [{"name": "x", "from_hz": 1.0, "to_hz": 2.0},
                      {"name": "x", "from_hz": 3.0, "to_hz": 4.0}]}
    with pytest.raises(roverdyn.RoverdynError, match='band 2: name "x" is already used by band 1'):
        model.check(bands)


def test_threads_writing_one_output_each_leave_a_whole_file(tmp_path):
    model = roverdyn.Model.from_toml(TOWER)
    target = tmp_path / "same.csv"
    errors = []

    def work():
        try:
            for _ in range(3):
                model.simulate(2.0, 0.001, output=str(target))
        except Exception as e:  # noqa: BLE001 - any failure is the test's
            errors.append(e)

    threads = [threading.Thread(target=work) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert errors == []
    code, stdout, _ = cli("simulate", TOWER, "--duration", "2")
    assert code == 0 and target.read_text() == stdout
    assert [p.name for p in tmp_path.iterdir()] == ["same.csv"], "no temporary left behind"


def test_a_model_copies_and_pickles_as_the_value_it_is():
    import copy
    import pickle
    model = roverdyn.Model.from_toml(TOWER).with_values({"tower.mount.*.damping": 300.0})
    assert copy.copy(model) is model and copy.deepcopy(model) is model
    again = pickle.loads(pickle.dumps(model))
    assert again == model and again.get("tower.mount.w2.damping") == 300.0


def test_sweep_arguments_are_checked_by_type():
    with pytest.raises(roverdyn.RoverdynError, match="vary: expected a dict"):
        roverdyn.sweep(PAPER, [("body.mass", (100, 200, 50))])
    for bad in [{"samples": True, "design": "lhs"}, {"jobs": 1.5}, {"seed": "1", "design": "lhs",
                                                                   "samples": 3}]:
        with pytest.raises(roverdyn.RoverdynError, match="expected a whole number"):
            roverdyn.sweep(PAPER, {"body.mass": (100, 200, 50)}, **bad)
    with pytest.raises(roverdyn.RoverdynError, match=r"speed: expected a number"):
        roverdyn.sweep(PAPER, {"body.mass": 150.0}, what="comfort", road_class="C", speed=True)
    # A grid as a numpy array of (from, to, step), as a tuple.
    a = roverdyn.sweep(PAPER, {"body.mass": np.array([100.0, 200.0, 50.0])})
    assert np.array_equal(a["body.mass"], [100.0, 150.0, 200.0])


def test_limits_is_the_cli_document():
    model = roverdyn.Model.from_toml(TOWER)
    damping = ROOT / "examples" / "damping.toml"
    for ours, args in [(model.limits(), []), (model.limits(damping), ["--limits", damping])]:
        code, stdout, stderr = cli("limits", TOWER, *args, "--format", "json")
        assert code == 0, stderr
        assert as_lists(ours) == json.loads(stdout)
    assert model.limits()["ride_speed_limit"] is None
    with_ride = model.limits({"ride": {"max_weighted_rms": 1.25, "max_lift_ratio": 1.1}})
    # damping.toml's ride limits (its speed grid is not the scan's): the same speed limit.
    assert with_ride["ride_speed_limit"] == model.limits(damping)["ride_speed_limit"]
    bare = roverdyn.Model.from_toml(PAPER).to_dict()
    for key in ("ground_height", "pitch_centre_height", "roll_centre_height"):
        del bare["body"][key]
    with pytest.raises(roverdyn.RoverdynError, match="ground_height: the model has no"):
        roverdyn.Model.from_dict(bare).limits()
