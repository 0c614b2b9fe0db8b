"""roverdyn from Python: models, modal analysis, time responses, FRFs, random-road comfort,
the state space and design sweeps, with numpy arrays.

Every call runs the ``roverdyn`` command in-process (the native module, with the GIL
released), so results equal the CLI's JSON and CSV; errors raise :class:`RoverdynError` (a
``ValueError``) with the CLI's message, naming the file, key and value.

>>> import roverdyn
>>> model = roverdyn.Model.from_toml("examples/paper.toml")
>>> round(model.modal()["undamped"][0]["omega"], 6)
29.809825
"""

import csv
import io
import json
import os
import tempfile

import numpy as np

from ._roverdyn import RoverdynError, json_to_toml as _json_to_toml
from ._roverdyn import parse_numeric_csv as _parse_numeric_csv
from ._roverdyn import run as _run

__all__ = ["Model", "RoverdynError", "sweep"]


def _number(value):
    """A number as the CLI reads it (shortest round-trip text)."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise RoverdynError(f"expected a number, got {value!r}")
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    return repr(float(value))


def _flag(name):
    return "--" + name.replace("_", "-")


def _options(options):
    """Keyword options as CLI flags: ``amplitude=0.01`` -> ``--amplitude 0.01``; ``True`` is
    a bare flag, ``None`` and ``False`` are left out; ``road_class`` is ``--class``."""
    args = []
    for key, value in options.items():
        if value is None or value is False:
            continue
        flag = "--class" if key in ("road_class", "class_") else _flag(key)
        if value is True:
            args.append(flag)
        elif isinstance(value, str):
            args += [flag, value]
        elif isinstance(value, (list, tuple)):
            args += [flag, ",".join(_number(v) for v in value)]
        else:
            args += [flag, _number(value)]
    return args


def _assignments(values):
    """``{"y": 0.02}`` -> ``"y=0.02"``."""
    return ",".join(f"{k}={_number(v)}" for k, v in values.items())


def _numeric_table(text):
    names, values, rows = _parse_numeric_csv(text)
    return names, np.asarray(values, dtype=float).reshape(rows, len(names))


def _arrays(node):
    """Lists of numbers (and lists of them) become numpy arrays; dicts and other lists are
    walked."""
    if isinstance(node, dict):
        return {k: _arrays(v) for k, v in node.items()}
    if isinstance(node, list):
        if node and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in node):
            return np.asarray(node, dtype=float)
        if node and all(isinstance(v, list) for v in node):
            try:
                return np.asarray(node, dtype=float)
            except (TypeError, ValueError):
                pass
        return [_arrays(v) for v in node]
    return node


class Model:
    """A model file (``from_toml``) or the same tables as a dict (``from_dict``)."""

    def __init__(self, path, keep=None):
        self._path = os.fspath(path)
        self._keep = keep  # the temporary folder of a model given as a dict

    @classmethod
    def from_toml(cls, path):
        """The model file at ``path`` (read at every call, as the CLI reads it)."""
        path = os.path.abspath(os.fspath(path))
        if not os.path.isfile(path):
            raise RoverdynError(f"{path}: cannot read the model file: no such file")
        return cls(path)

    @classmethod
    def from_dict(cls, model):
        """A model from a dict with the model file's tables and keys, e.g.
        ``{"body": {...}, "suspension": [{...}, ...]}``; checked now."""
        text = _json_to_toml(json.dumps(model))
        folder = tempfile.TemporaryDirectory(prefix="roverdyn-model-")
        path = os.path.join(folder.name, "model.toml")
        with open(path, "w", encoding="utf-8") as f:
            f.write(text)
        built = cls(path, keep=folder)
        built.modal()  # the model's own checks, with its messages
        return built

    @property
    def path(self):
        """The model file the commands read."""
        return self._path

    def _call(self, args):
        """Runs the command; a model given as a dict is named so in messages, not by its
        temporary file."""
        try:
            return _run(args)[1]
        except RoverdynError as e:
            if self._keep is None:
                raise
            raise RoverdynError(str(e).replace(self._path, "the model dict")) from None

    def _angles(self, azimuth_deg, elevation_deg):
        return _options({"azimuth": azimuth_deg, "elevation": elevation_deg})

    def modal(self, azimuth_deg=None, elevation_deg=None, azimuth_rate=None):
        """``roverdyn modal --format json`` as a dict; lists of numbers as numpy arrays."""
        args = ["modal", self._path, "--format", "json"]
        args += self._angles(azimuth_deg, elevation_deg)
        args += _options({"azimuth_rate": azimuth_rate})
        return _arrays(json.loads(self._call(args)))

    def simulate(self, duration, dt, method="exact", initial=None, initial_velocity=None,
                 road=None, **road_options):
        """``roverdyn simulate``: (column names, 2-D array of the CSV's rows). ``initial`` and
        ``initial_velocity`` are dicts such as ``{"y": 0.02}``; ``road`` is ``"harmonic"``,
        ``"bump"``, ``"iso8608"``, … with its options as keywords (``amplitude=0.01``,
        ``omega=30``, ``road_class="C"``, ``speed=2``, ``point=(0, 0.4, 0)``, ``energy=True``)."""
        args = ["simulate", self._path, "--duration", _number(duration), "--dt", _number(dt),
                "--method", method]
        if initial:
            args += ["--initial", _assignments(initial)]
        if initial_velocity:
            args += ["--initial-velocity", _assignments(initial_velocity)]
        if road is not None:
            args += ["--road", road]
        args += _options(road_options)
        return _numeric_table(self._call(args))

    def frf(self, **options):
        """``roverdyn frf``: (column names, 2-D array); options as its flags (``points=500``,
        ``suspension=1``, ``azimuth=30``)."""
        return _numeric_table(self._call(["frf", self._path] + _options(options)))

    def comfort(self, road_class, speed, **options):
        """``roverdyn comfort --format json`` as a dict; the spectrum as numpy arrays."""
        args = ["comfort", self._path, "--class", road_class, "--speed", _number(speed),
                "--format", "json"] + _options(options)
        return _arrays(json.loads(self._call(args)))

    def state_space(self, azimuth_deg=None, elevation_deg=None, **options):
        """``roverdyn export``: dict with ``A, B, C, D`` (numpy) and ``states, inputs,
        outputs`` (names), so that ``control.ss(**{k: d[k] for k in "ABCD"})`` is the model."""
        args = ["export", self._path] + self._angles(azimuth_deg, elevation_deg) + _options(options)
        doc = json.loads(self._call(args))
        for key in "ABCD":
            doc[key] = np.asarray(doc[key], dtype=float)
        return doc


def _sweep_columns(text):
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
            # An invalid variant's numbers are empty in the CSV: NaN here, with its error set.
            out[name] = np.asarray([float(v) if v else np.nan for v in values], dtype=float)
    return out


def sweep(path_or_model, vary, what="modal", shard=None, design="grid", samples=None,
          seed=None, jobs=None, **options):
    """``roverdyn sweep``: the design's CSV as a dict of numpy columns (``variant``, one per
    key, then ``omega_j``, ``zeta_j`` for ``what="modal"``, the r.m.s. accelerations for
    ``"comfort"`` (with ``road_class="C", speed=2``), ``pass`` (bool) and each check's value
    for ``"check"`` (``limits="limits.toml"``), and ``error``). ``vary`` maps a key path to
    ``(from, to, step)`` (``{"suspension.*.damping": (200, 800, 100)}``); ``shard=(k, n)``
    computes the variants v with v mod n = k - 1. Runs on every core (or ``jobs``) inside this
    one call."""
    model = path_or_model if isinstance(path_or_model, Model) else Model.from_toml(path_or_model)
    args = ["sweep", model.path, "--what", what, "--design", design]
    for key, (start, stop, step) in vary.items():
        args += ["--vary", f"{key}={_number(start)}:{_number(stop)}:{_number(step)}"]
    if shard is not None:
        k, n = shard
        args += ["--shard", f"{int(k)}/{int(n)}"]
    args += _options({"samples": samples, "seed": seed, "jobs": jobs, **options})
    return _sweep_columns(model._call(args))
