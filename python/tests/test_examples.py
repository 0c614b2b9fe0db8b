"""The notebook-style example (examples/python/tower_damping.py) as a user runs it: its tables
follow from the physics (dampers change no undamped frequency and raise every ζ), its figure is
written with matplotlib and skipped with a message without it."""

import importlib.util
import pathlib
import sys

import pytest

import roverdyn

ROOT = pathlib.Path(__file__).resolve().parents[2]


def example():
    spec = importlib.util.spec_from_file_location(
        "tower_damping", ROOT / "examples" / "python" / "tower_damping.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_more_mount_damping_keeps_the_frequencies_and_raises_every_zeta():
    module = example()
    base, changed, mounts = module.designs(4.0)
    assert len(mounts) == 4 and all(changed.get(k) == 4 * base.get(k) for k in mounts)
    rows = module.mode_table(base, changed)
    assert len(rows) == len(base.dof)
    for _, before, after, zeta_before, zeta_after in rows:
        assert after == pytest.approx(before, rel=1e-12)  # the undamped problem has no C
        assert zeta_after > zeta_before
    assert base == roverdyn.Model.from_toml(ROOT / "examples" / "tower.toml")  # unchanged


def test_the_script_prints_its_tables_and_draws_or_skips_the_figure(tmp_path, capsys,
                                                                     monkeypatch):
    module = example()
    figure = tmp_path / "tower.png"
    assert module.main(["--factor", "2", "--plot", str(figure)]) == 0
    out = capsys.readouterr().out
    assert "150 -> 300 N s/m" in out and "total" in out
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        assert "matplotlib is not installed" in out and not figure.exists()
    else:
        assert figure.stat().st_size > 10_000 and f"wrote {figure}" in out
    # Without matplotlib: a message, no figure, the tables all the same.
    monkeypatch.setitem(sys.modules, "matplotlib", None)
    missing = tmp_path / "none.png"
    assert module.main(["--plot", str(missing)]) == 0
    out = capsys.readouterr().out
    assert "matplotlib is not installed: no figure" in out and not missing.exists()
    assert "comfort:" in out
