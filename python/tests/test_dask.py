"""The Dask example (examples/python/dask_sweep.py) small: 10⁴ variants in shards on a
two-worker LocalCluster, merged; the table equals the unsharded sweep of the same design."""

import importlib.util
import pathlib

import numpy as np
import pytest

import roverdyn

ROOT = pathlib.Path(__file__).resolve().parents[2]


def test_dask_sweep_merges_to_the_unsharded_design():
    pytest.importorskip("dask.distributed")
    spec = importlib.util.spec_from_file_location(
        "dask_sweep", ROOT / "examples" / "python" / "dask_sweep.py")
    example = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(example)
    table = example.main(["--variants", "10000", "--workers", "2", "--seed", "3"])
    whole = roverdyn.sweep(ROOT / "examples" / "paper.toml", example.VARY, design="lhs",
                           samples=10000, seed=3)
    assert set(table) == set(whole)
    for key, column in whole.items():
        if column.dtype == object:
            assert list(table[key]) == list(column)
        else:
            assert np.array_equal(table[key], column), key
