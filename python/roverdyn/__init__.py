"""roverdyn from Python: models as values in memory, their parameters and matrices, modal
analysis, time responses, FRFs, random-road comfort, the state space and design sweeps, with
numpy arrays.

A :class:`Model` is a validated, immutable value (the library's typed model): read it from a
file or a dict, change parameters by key path (``with_values`` returns a new model), and ask it
for its matrices and modes in memory. Errors raise :class:`RoverdynError` (a ``ValueError``)
with the CLI's message, naming the file (or "the model dict"), the key and the value.

>>> import roverdyn
>>> model = roverdyn.Model.from_toml("examples/paper.toml")
>>> round(model.modal()["undamped"][0]["omega"], 6)
29.809825
>>> softer = model.with_values({"suspension.*.damping": 40.0})
>>> model.get("suspension.1.damping"), softer.get("suspension.1.damping")
(80.0, 40.0)
"""

import html
import os
import tempfile
from collections.abc import Mapping

import numpy as np

from ._roverdyn import NativeModel as _NativeModel
from ._roverdyn import RoverdynError, RoverdynWarning
from ._roverdyn import sweep as _sweep

__all__ = ["Modal", "Model", "RoverdynError", "RoverdynWarning", "sweep"]


def _number(value, name):
    """A number as the CLI reads it (shortest round-trip text); ``name`` names it in messages."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise RoverdynError(f"{name}: expected a number, got {value!r}")
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    return repr(float(value))


class Modal(dict):
    """The ``modal --format json`` document as a dict (the CLI's keys and numbers; its lists of
    numbers as numpy arrays) that a notebook shows as its table of modes."""

    __slots__ = ()

    def _repr_html_(self):
        dof = list(self["dof"])
        cell = "<td style='text-align:right'>{}</td>".format
        rows = []
        for j, mode in enumerate(self["undamped"], 1):
            shape = np.abs(np.asarray(mode["shape"], dtype=float))
            dominant = dof[int(np.argmax(shape))] if shape.size else ""
            rows.append("<tr>" + cell(j) + cell(f"{mode['omega']:.6f}")
                        + cell(f"{mode['frequency_hz']:.6f}")
                        + f"<td><code>{html.escape(dominant)}</code></td></tr>")
        undamped = ("<table><caption>analysis I: undamped modes</caption><thead><tr><th>j</th>"
                    "<th>&omega; [rad/s]</th><th>f [Hz]</th><th>largest in</th></tr></thead>"
                    "<tbody>" + "".join(rows) + "</tbody></table>")
        rows = []
        for j, mode in enumerate(self["damped"], 1):
            rows.append("<tr>" + cell(j) + cell(f"{mode['re']:.6f}") + cell(f"{mode['im']:.6f}")
                        + cell(f"{mode['zeta']:.6f}") + f"<td>{html.escape(str(mode['regime']))}"
                        "</td></tr>")
        damped = ("<table><caption>analysis II: damped eigenvalues</caption><thead><tr>"
                  "<th>j</th><th>Re s [1/s]</th><th>Im s [1/s]</th><th>&zeta;</th>"
                  "<th>regime</th></tr></thead><tbody>" + "".join(rows) + "</tbody></table>")
        return undamped + damped


def _grid(name, values):
    """A grid ``(from, to, step)`` or one value as the CLI's ``FROM:TO:STEP`` text."""
    if values is None:
        return None
    if isinstance(values, (tuple, list, range, np.ndarray)):
        values = list(np.asarray(values).ravel()) if isinstance(values, np.ndarray) else list(values)
        if len(values) != 3:
            raise RoverdynError(f"{name}: expected (from, to, step) or one value, got {values!r}")
        return ":".join(_number(v, name) for v in values)
    return _number(values, name)


def _point(point):
    """A point as (x, y, z) floats, or None."""
    if point is None:
        return None
    x, y, z = point
    return float(x), float(y), float(z)




class Model:
    """A validated model, immutable: ``Model.from_toml(path)`` or ``Model.from_dict(tables)``.

    ``with_values`` returns a changed copy (validated as loading the edited file would be);
    ``dof`` names the coordinates of every vector and matrix.
    """

    __slots__ = ("_native", "_copy")

    def __init__(self, native):
        if not isinstance(native, _NativeModel):
            raise TypeError("use Model.from_toml(path) or Model.from_dict(tables)")
        object.__setattr__(self, "_native", native)
        object.__setattr__(self, "_copy", None)  # the temporary file of `path`, once asked for

    def __setattr__(self, name, value):
        raise AttributeError("a roverdyn.Model is immutable: with_values returns a changed copy")

    @classmethod
    def from_toml(cls, path):
        """The model file at ``path``, read and validated now."""
        return cls(_NativeModel.from_toml(os.fspath(path)))

    @classmethod
    def from_dict(cls, tables):
        """A model from a dict with the model file's tables and keys, e.g.
        ``{"body": {...}, "suspension": [{...}, ...]}``; validated now (messages name it
        "the model dict")."""
        if not isinstance(tables, dict):
            raise RoverdynError(f"the model dict: expected a dict of tables, got {type(tables).__name__}")
        return cls(_NativeModel.from_dict(tables))

    def to_dict(self):
        """The model's tables as a dict (every key written out); ``from_dict`` of it is this
        model."""
        return self._native.to_dict()

    def to_toml(self, path):
        """Writes the model file (every key written out; comments are not kept)."""
        text = self._native.to_toml_string()
        with open(os.fspath(path), "w", encoding="utf-8") as f:
            f.write(text)

    @property
    def dof(self):
        """The coordinates' names (``y``, ``theta``, ``phi``, then the tower's, wheels' and
        payloads'), in the order of every vector and matrix."""
        return self._native.dof

    def get(self, key):
        """The value of the parameter at key path ``key`` (``"suspension.3.damping"``), in the
        unit of the key (N s/m there; degrees for ``*_deg``)."""
        return self._native.get(key)

    def params(self, pattern):
        """The key paths ``pattern`` names (``"suspension.*.damping"``: ``*`` is any one
        segment), in the model's order."""
        return self._native.params(pattern)

    def parameters(self):
        """Every parameter of the model: a dict of key path -> value, in the model's order."""
        return self._native.parameters()

    def with_values(self, values):
        """A new model with each key path or pattern of ``values`` set
        (``{"suspension.*.damping": 200.0, "tower.azimuth_deg": 30.0}``), validated; this
        model is unchanged. A parameter named by two keys is refused."""
        return Model(self._native.with_values(dict(values)))

    def matrices(self, azimuth_deg=None, elevation_deg=None):
        """The equations of motion M q'' + C q' + K q = B_u u + B_v u' + f_g about the static
        equilibrium's reference, as numpy arrays: ``M, C, K`` (n x n), ``B_u, B_v`` (n x road
        inputs) and ``f_g`` (n), at the tower's angles [deg] when given."""
        return self._native.matrices(azimuth_deg, elevation_deg)

    @property
    def path(self):
        """A model file holding exactly this model: the file it was read from while
        unchanged, else a temporary copy (written once)."""
        if self._native.file is not None:
            return os.fspath(self._native.file)
        if self._copy is None:
            folder = tempfile.TemporaryDirectory(prefix="roverdyn-model-")
            path = os.path.join(folder.name, "model.toml")
            self.to_toml(path)
            object.__setattr__(self, "_copy", (folder, path))
        return self._copy[1]

    def check(self, limits=None):
        """The design checks: ``roverdyn check --format json``'s document as a dict — ``pass``
        (bool) and ``checks`` (each ``name``, ``value``, ``limit``, ``pass``, ``detail``).
        ``limits``: a limits file's path, a dict of its tables, or None for the documented
        defaults (docs/cli.md, "check"). A ride outside the linear range is a
        :class:`RoverdynWarning`; the ride checks carry ``linear_valid``."""
        if limits is not None and not isinstance(limits, dict):
            limits = os.fspath(limits)
        return self._native.check(limits)

    def map(self, azimuth=None, elevation=None):
        """``roverdyn map``: analyses I and II of the frozen tower over a grid of angles, as a
        dict of numpy columns — ``azimuth_deg``, ``elevation_deg``, ``omega_1``... [rad/s],
        ``zeta_1``... — one entry per point, elevation outermost (``reshape(len(elevations),
        len(azimuths))`` gives a grid). ``azimuth``, ``elevation``: ``(from, to, step)`` [deg]
        (both ends inclusive) or one value; None for the model's own angle. Needs a tower; on
        every core with the GIL released; Ctrl-C stops it (``KeyboardInterrupt``)."""
        return self._native.map(_grid("azimuth", azimuth), _grid("elevation", elevation))

    def limits(self, limits=None):
        """``roverdyn limits``: how hard the robot may brake, accelerate and turn before a
        contact unloads (quasi-static load transfer; needs ``[body] ground_height``), as
        ``limits --format json``'s document — ``loads`` (per contact ``suspension``,
        ``static`` [N], ``per_a_x``, ``per_a_z`` [N per m/s²]), ``braking``, ``accelerating``,
        ``turning_right``, ``turning_left`` (``limit`` [m/s²], ``suspension``, or None),
        ``turns`` (``radius`` [m], ``speed`` [m/s]) and ``ride_speed_limit`` (``speed``,
        ``check``, ``class``; None without a ``[ride]`` table). ``limits`` as for
        :meth:`check`."""
        if limits is not None and not isinstance(limits, dict):
            limits = os.fspath(limits)
        return self._native.limits(limits)

    def tune(self, limits, free):
        """``roverdyn tune``: re-tunes the free parameters until the checks pass, preferring
        the least change. ``limits`` as for :meth:`check` (None: the defaults); ``free``: a
        free-parameter file's path or a dict of its tables (``{"free": [{"keys":
        ["suspension.*.damping"], "min": 10.0, "max": 5000.0}]}``). Returns ``(tuned Model,
        report)``: the best design the search found (check ``report["pass"]``: it may not
        pass) and ``tune --format json``'s document — ``pass``, ``evaluations``,
        ``parameters`` (``key``, ``group``, ``before``, ``after``) and the check documents
        ``before`` and ``after``. This model is unchanged."""
        if limits is not None and not isinstance(limits, dict):
            limits = os.fspath(limits)
        if not isinstance(free, dict):
            free = os.fspath(free)
        native, report = self._native.tune(limits, free)
        return Model(native), report

    def sensitivity(self):
        """First-order sensitivities of every mode to every parameter: ``parameters`` (key
        paths) and ``d_omega`` [rad/s per unit], ``d_zeta``, ``d_re``, ``d_im`` [1/s per unit]
        as modes x parameters arrays (per unit of the key as written; per degree for
        ``*_deg``)."""
        return self._native.sensitivity()

    def __eq__(self, other):
        return isinstance(other, Model) and self._native == other._native

    # An immutable value: a copy is the value itself, and a pickle carries its tables (a
    # model read from a file comes back as one made from a dict, named "the model dict").
    def __copy__(self):
        return self

    def __deepcopy__(self, memo):
        return self

    def __reduce__(self):
        return (Model.from_dict, (self.to_dict(),))

    __hash__ = None

    def __repr__(self):
        return repr(self._native)

    def _repr_html_(self):
        rows = []
        for key, value in self.parameters().items():
            rows.append(f"<tr><td><code>{html.escape(key)}</code></td><td>{value!r}</td></tr>")
        caption = html.escape(f"{self._native.label}: {len(self.dof)} DOF ({', '.join(self.dof)})")
        return ("<table><caption>" + caption + "</caption><thead><tr><th>parameter</th>"
                "<th>value</th></tr></thead><tbody>" + "".join(rows) + "</tbody></table>")

    def modal(self, azimuth_deg=None, elevation_deg=None, azimuth_rate=None):
        """Analyses I and II: ``roverdyn modal --format json``'s document as a dict
        (``dof``, ``static_equilibrium`` [m, rad], ``undamped`` (``omega`` [rad/s],
        ``frequency_hz``, ``shape``, ...), ``damped`` (``re``, ``im`` [1/s], ``zeta``, ...),
        ``tower``), lists of numbers as numpy arrays; at the tower's angles [deg] and its
        azimuth slew rate [rad/s] when given. In a notebook it shows as the table of modes."""
        return Modal(self._native.modal(azimuth_deg, elevation_deg, azimuth_rate))

    def simulate(self, duration, dt, method=None, initial=None, initial_velocity=None,
                 road=None, output=None, **options):
        """``roverdyn simulate``: (column names, a samples x columns float64 array), the CSV's
        columns and numbers, computed in the extension (no text; ``output=`` writes the CSV
        too and still returns the data).

        duration, dt: [s]. method: ``"exact"``, ``"rk4"``, ``"dopri5"`` or ``"newmark"``
        (default: exact, or dopri5 while the tower slews), with ``rtol``, ``atol`` for dopri5.
        initial, initial_velocity: dicts such as ``{"y": 0.02, "phi": 0.01}`` [m, rad, m/s,
        rad/s]. road: ``"harmonic"`` (``amplitude`` [m], ``omega`` [rad/s], ``phase`` [rad]),
        ``"bump"``, ``"curb"`` (``height``, ``length`` [m]), ``"iso8608"`` (``road_class``,
        ``seed``), ``"profile"`` (``profile``: a CSV path), with ``speed`` [m/s], ``start``
        [m], ``track`` (``"both"``, ``"left"``, ``"right"``). ``energy=True`` adds the energy
        columns, ``absolute=True`` includes the static equilibrium, ``point=(x, y, z)`` [m]
        adds a point's accelerations (``body``, ``weighted=True``: its ISO 2631 weighted
        ones). ``slew={"azimuth_deg": (0, 90)}`` (or ``"azimuth_deg=0:90"``) with
        ``slew_duration``, ``slew_start`` [s] turns the tower; ``azimuth``, ``elevation``
        [deg] set its angles. ``speed_profile=[(0, 2), (0.5, 2), (1.5, 0)]`` ([s, m/s], instead
        of ``speed``) drives a manoeuvre, with ``curvature=[(0, 0), (10, 0.1)]`` ([m, 1/m], +
        turning right): the model needs ``[body] ground_height``, and the columns gain ``s``,
        ``v``, ``a_x``, ``a_z`` (and ``manoeuvre_work`` with ``energy``). ``contact="unilateral"``
        (or a model whose ``[environment]``/suspensions say so, or with travel limits) lets a
        wheel leave the road: every event located, dopri5 by default, ``exact`` refused, a
        ``contact_<label>`` column per road element (1 while compressed); ``flights=True``
        returns a third element, what the contacts and stops did (``None`` without any):
        ``{"summary": the CLI's line, "elements": [{"label", "lost", "airborne", "longest"}]
        (times in s), "stops": [{"label", "depth" (m), "side", "t"}]}``. A CLI warning is a :class:`RoverdynWarning`; Ctrl-C stops the
        run (``KeyboardInterrupt``)."""
        return self._native.simulate(
            duration, dt, output=None if output is None else os.fspath(output), method=method,
            initial=initial, initial_velocity=initial_velocity, road=road, **options)

    def frf(self, from_=0.1, to=100.0, points=2000, suspension=1, azimuth=None,
            elevation=None):
        """``roverdyn frf``'s table, computed in the extension: (column names, a frequencies x
        columns float64 array) — ``omega`` [rad/s], ``frequency_hz``, then per input pattern
        and coordinate the magnitude and phase [rad] of H(i omega). from_, to: [rad/s];
        points: log-spaced frequencies; suspension: the single-suspension pattern's (1-based);
        azimuth, elevation [deg]: the tower's angles."""
        return self._native.frf(from_, to, points, suspension, azimuth, elevation)

    def comfort(self, road_class, speed, correlation=0.0, point=None, body=None,
                frequencies=2000, azimuth=None, elevation=None):
        """The ride on an ISO 8608 road: ``roverdyn comfort --format json``'s document as a
        dict, computed in the extension (the spectrum as numpy arrays).

        road_class: ``"A"`` .. ``"H"``; speed [m/s]; correlation of the two tracks in [0, 1];
        point ``(x, y, z)`` [m, platform axes from S] on ``body`` (``"platform"``,
        ``"tower"`` or a payload's name; default the tower's or the platform's centre of
        mass); frequencies: the least count of the log grid (refined around light modes);
        azimuth, elevation [deg]: the tower's angles. A ride outside the linear range (a contact's lift ratio
        above 1/3: the wheel leaves the road) is a :class:`RoverdynWarning`, and the document's
        ``linear_valid`` is ``False``."""
        return self._native.comfort(road_class, speed, correlation, _point(point), body,
                                    frequencies, azimuth, elevation)

    def state_space(self, azimuth_deg=None, elevation_deg=None, point=None, body=None):
        """``roverdyn export``'s document: ``A, B, C, D`` (numpy arrays) and ``states, inputs,
        outputs`` (names), so that ``control.ss(d["A"], d["B"], d["C"], d["D"])`` is the
        model; the outputs include the acceleration of ``point`` [m] on ``body``."""
        return self._native.state_space(azimuth_deg, elevation_deg, _point(point), body)

def sweep(path_or_model, vary, what="modal", shard=None, design="grid", samples=None,
          seed=None, jobs=None, road_class=None, speed=None, limits=None):
    """``roverdyn sweep``: the design's table as a dict of numpy columns, computed in the
    extension (the CLI's routes and thread pool, no CSV): ``variant`` (int64), one column per
    key, then ``omega_j`` [rad/s], ``zeta_j`` for ``what="modal"``; the weighted and
    unweighted r.m.s. accelerations [m/s²] for ``"comfort"`` (with ``road_class="C"`` and
    ``speed`` [m/s]); ``pass`` (bool) and each check's value for ``"check"`` (``limits``: a
    limits file's path or a dict of its tables; default the built-in limits); and ``error``
    (object: "" for a valid variant, else why it has no numbers, which are then NaN).

    vary: a key path (``*`` for any one segment) to ``(from, to, step)`` or one value
    (``{"suspension.*.damping": (200, 800, 100)}``), both ends inclusive. design: ``"grid"``,
    ``"lhs"`` or ``"sobol"`` (``samples`` points, ``seed`` default 1). shard: ``(k, n)``
    computes only the variants v with v mod n = k - 1. jobs: threads (default every core).
    Releases the GIL; Ctrl-C stops it (``KeyboardInterrupt``)."""
    model = path_or_model if isinstance(path_or_model, Model) else Model.from_toml(path_or_model)
    if not isinstance(vary, Mapping):
        raise RoverdynError("vary: expected a dict of key path -> (from, to, step) or one value, "
                            f"got {type(vary).__name__}")
    for name, value in (("samples", samples), ("seed", seed), ("jobs", jobs)):
        if value is not None and (isinstance(value, bool)
                                  or not isinstance(value, (int, np.integer))):
            raise RoverdynError(f"{name}: expected a whole number, got {value!r}")
    if speed is not None and (isinstance(speed, bool)
                              or not isinstance(speed, (int, float, np.integer, np.floating))):
        raise RoverdynError(f"speed: expected a number [m/s], got {speed!r}")
    axes = []
    for key, values in vary.items():
        axes.append((str(key), _grid(f"--vary {key}", values)))
    if shard is not None:
        if not (isinstance(shard, (tuple, list)) and len(shard) == 2
                and all(isinstance(v, (int, np.integer)) and not isinstance(v, bool)
                        for v in shard)):
            raise RoverdynError(f"shard: expected (k, n), two whole numbers, got {shard!r}")
        shard = (int(shard[0]), int(shard[1]))
    if isinstance(limits, os.PathLike):
        limits = os.fspath(limits)
    return _sweep(model._native, axes, what, shard, design, samples, seed, jobs, road_class,
                  speed, limits)
