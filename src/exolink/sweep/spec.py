"""The sweep spec (TOML): base model, parameters by key path, sampling, motions, objectives.

`read_spec` reads and checks a spec file (``docs/sweeps.md``) and returns a `SweepSpec`:
plain data that a Dask worker needs and nothing else (the model document or template,
the drives document, the motor catalogue, every motion sampled), the designs the
sampling asks for, and a key per design (`design_key`: a hash of the spec's base
content and the design's parameter values), so that a rerun can skip the designs it
already has.

A ``[[motions]]`` entry names a motion file (``docs/motion-files.md``) or a gait-lab file
with the options of ``exolink synthesize`` as keys (`MOTION_KEYS`; read by
`exolink.gait.source`, once for the base model's chain: the clinical-angle adapter
depends on the chain's structure only), and optionally a loads file, kept whole so that
loads on attachments are placed per design (`SampledMotion.loads_on`).

Key paths name a field of one of the documents a design is made of:

- ``links[0].proximal.length_m``, ``g_m_s2``, ...: the model document
  (``docs/model-files.md``); the field must exist in the base model;
- ``drives.xi_1.lead``, ``drives.beta_1.ratio``, ...: the drives document
  (``docs/sizing.md``); the drive must exist in it;
- ``body_mass_kg``, ``height_m``, ``exo.link_mass_kg``, ...: the leg template
  (`exolink.gait.templates`), when the base model is one;
- ``motion.speed_factor``: every motion played that many times faster (> 0);
- ``sizing.catalogue``: the motor catalogue, among ``values`` (names of
  `exolink.actuators.CATALOGUES` or CSV files).

The human-comparable columns (`exolink.sweep.gait_columns`) take the body mass of a
template's design or a model file's ``[model] body_mass_kg`` (`SweepSpec.body_masses`),
the % gait of a gait cycle (`SampledMotion.percent`: a C3D trial's cycle or
``gait_cycle = true``) and the bands of ``[normative]`` (`NORMATIVE_KEYS`), checked here
with the objectives and constraints that name them.
"""

from __future__ import annotations

import functools
import hashlib
import itertools
import json
import os
import re
import tomllib
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..actuators import CATALOGUES, EXAMPLE_DRIVES, Catalogue, read_catalogue
from ..actuators.selection import RESERVE
from ..actuators.thermal import AMBIENT_C, WALK_S, Walk
from ..checks import finite_number, short_repr
from ..errors import ArgumentError, ExolinkError
from ..gait.c3d import one_read_per_file
from ..gait.source import OPTIONS
from ..io.tables import read_bytes, read_text

if TYPE_CHECKING:
    from collections.abc import Sequence

    from ..gait.normative import NormativeBand
    from ..loads import BaseMotion, Load
    from ..loads_table import LoadsTable
    from ..model import Chain
    from ..motion.base import Trajectory

__all__ = ["CATALOGUE", "METHODS", "MOTION_KEYS", "NORMATIVE_KEYS", "SPEED_FACTOR", "TEMPLATE_KEYS",
           "DesignSpace", "Parameter", "SampledMotion", "SweepSpec", "apply_path",
           "design_documents", "design_key", "model_fields", "read_design_space", "read_spec",
           "template_document"]

#: Sampling methods: a full grid, or ``count`` points drawn uniformly at random, by Latin
#: hypercube or by a scrambled Sobol sequence (`scipy.stats.qmc`), each from ``seed``.
METHODS = ("grid", "random", "lhs", "sobol")
#: The key path of the motions' speed factor [-].
SPEED_FACTOR = "motion.speed_factor"
#: The key path of the motor catalogue's choice (values: catalogue names or files).
CATALOGUE = "sizing.catalogue"
#: The template's own keys (besides ``exo.<key>``, `exolink.gait.templates.ExoParts`).
TEMPLATE_KEYS = ("body_mass_kg", "height_m")
#: The keys of a ``[[motions]]`` entry: the file, its samples, its name, its loads, and
#: the gait options of a gait file (`exolink.gait.source.OPTIONS`; ``cycle`` may be a
#: list: one motion per cycle), and ``gait_cycle`` (the motion spans one gait cycle, as
#: ``exolink synthesize --gait-cycle``; implied by a C3D trial's cycle).
MOTION_KEYS = ("file", "samples", "name", "loads", "gait_cycle", *OPTIONS)
#: The keys of ``[normative]``: the bands' file (CSV or ``.gcd``) and ``map`` (``.gcd``
#: variable -> column, as ``exolink synthesize --normative-map``).
NORMATIVE_KEYS = ("file", "map")
_EXO_KEYS = ("link_mass_kg", "hinge_drive_mass_kg", "linear_drive_mass_kg", "drive_fraction")
_STEP = re.compile(r"(?P<key>[A-Za-z_][A-Za-z0-9_]*)(?P<index>(\[\d+\])*)$")


@functools.cache
def _steps(path: str) -> tuple[str | int, ...] | None:
    """``links[0].proximal.length_m`` -> ``("links", 0, "proximal", "length_m")``."""
    out: list[str | int] = []
    for part in path.split("."):
        m = _STEP.match(part)
        if m is None:
            return None
        out.append(m["key"])
        out += [int(i) for i in re.findall(r"\[(\d+)\]", m["index"])]
    return tuple(out)


def _resolve(doc: Any, steps: tuple[str | int, ...]) -> tuple[Any, str | int] | None:
    """The container holding the field at ``steps`` and its key, if the field exists."""
    node = doc
    for step in steps[:-1]:
        try:
            node = node[step]
        except (KeyError, IndexError, TypeError):
            return None
    last = steps[-1]
    ok = (isinstance(node, dict) and isinstance(last, str) and last in node) or (
        isinstance(node, list) and isinstance(last, int) and last < len(node))
    return (node, last) if ok else None


def apply_path(doc: dict[str, Any], path: str, value: float) -> None:
    """Set the field at key path ``path`` of ``doc`` to ``value`` (it exists: `read_spec`).

    Parameters
    ----------
    doc : dict
        A model or drives document, changed in place.
    path : str
        A key path such as ``links[0].proximal.length_m`` or ``drives.xi_1.lead``.
    value : float
        The new value, in the field's unit.
    """
    steps = _steps(path)
    assert steps is not None
    node, key = _resolve(doc, steps) or (None, None)
    assert node is not None
    node[key] = [value, value] if key == "ratio_range" else value


@dataclass(frozen=True)
class Parameter:
    """One varied field.

    Parameters
    ----------
    path : str
        Its key path (module docstring).
    values : tuple of float (or of str for ``sizing.catalogue``)
        The values to take, in the field's unit: given, or the grid points of a range.
    low, high : float or None
        A range ``[low, high]`` (qmc and random sampling draw in it); None for ``values``.
    """

    path: str
    values: tuple[Any, ...]
    low: float | None = None
    high: float | None = None

    def at(self, u: np.ndarray) -> np.ndarray:
        """The values at unit-cube coordinates ``u`` in [0, 1), shape (K,)."""
        if self.low is not None and self.high is not None:
            return self.low + u * (self.high - self.low)
        idx = np.minimum((u * len(self.values)).astype(int), len(self.values) - 1)
        return np.asarray(self.values)[idx]


@dataclass(frozen=True, eq=False)
class DesignSpace:
    """A spec's designs and how they are judged: what its text says without its files.

    `read_design_space` makes it; `SweepSpec.space` is that of a read spec. The report
    of a sweep's dataset is built from it (the spec's text is in the dataset).

    Parameters
    ----------
    source : str
        Where the spec's text comes from (a file, or a dataset's part), for messages.
    text : str
        The spec's TOML text.
    parameters : tuple of Parameter
    designs : tuple of dict
        Every design: parameter path -> value, in sampling order.
    rank : str
        The first objective (a results column, minimized unless in `maximize`).
    pareto : tuple of str
        The two objectives of the Pareto plot (minimized unless in `maximize`).
    limits : dict of str to float
        Constraints: results column -> largest allowed value (``[constraints] max``).
    minimums : dict of str to float
        Constraints: results column -> smallest allowed value (``[constraints] min``).
    maximize : tuple of str
        The objectives maximized (``[objectives] maximize``), each among `rank` and
        `pareto`; a maximized objective's worst motion is its smallest.
    """

    source: str
    text: str
    parameters: tuple[Parameter, ...]
    designs: tuple[dict[str, Any], ...]
    rank: str
    pareto: tuple[str, str]
    limits: dict[str, float] = field(default_factory=dict)
    minimums: dict[str, float] = field(default_factory=dict)
    maximize: tuple[str, ...] = ()

    def maximized(self, column: str) -> bool:
        """Whether ``column`` is a maximized objective (else minimized, or no objective)."""
        return column in self.maximize

    def named_columns(self) -> list[tuple[str, str]]:
        """The spec's keys that name results columns, each with its column.

        ``("objectives.rank", rank)``, ``("objectives.pareto", ...)`` twice, then
        ``("constraints.max", ...)`` and ``("constraints.min", ...)`` per constraint.
        """
        return [("objectives.rank", self.rank),
                *(("objectives.pareto", p) for p in self.pareto),
                *(("constraints.max", c) for c in self.limits),
                *(("constraints.min", c) for c in self.minimums)]


@dataclass(frozen=True, eq=False)
class SampledMotion:
    """A motion of the sweep, sampled once on the client.

    Parameters
    ----------
    name : str
        Its name in the results (the ``motion`` column).
    t : ndarray, shape (S,)
        Sample times [s].
    coordinates : tuple of str
        The coordinates of the arrays' last axis.
    q, qd, qdd : ndarray, shape (S, dof)
        Coordinates [rad, m], velocities [/s], accelerations [/s^2].
    period : float
        The duty cycle's period [s] at speed factor 1 (the motion's span, or
        ``[sizing] period_s``).
    base : BaseMotion or None
        The motion of frame 0 at the samples (the motion's ``base_`` channels, for a
        model whose base moves).
    loads : LoadsTable or None
        External loads (``loads = "file"``, ``docs/loads.md``, or a gait file's ground
        reaction), checked against the base model and covering the samples; a load on
        an attachment is placed by each design (`loads_on`).
    percent : ndarray of shape (S,) or None
        % gait at the samples when the motion is a gait cycle (a C3D trial's cycle, or
        ``gait_cycle = true``), else None.
    side : {"right", "left"}
        The leg of a gait file (``side``), for the named moments.
    moments : tuple of str
        The named joint moments (``knee_extensor_moment_Nm``, ...) of a leg template,
        computed only for normative bands (`exolink.gait.clinical.joint_moments`).
    moment_weights : ndarray of shape (S, len(moments), dof) or None
        The named moments are ``moment_weights @ Q`` with ``Q`` in the base chain's
        coordinate order (they are linear in ``Q`` and depend on the posture only).
    """

    name: str
    t: np.ndarray
    coordinates: tuple[str, ...]
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    period: float
    base: BaseMotion | None = None
    loads: LoadsTable | None = None
    percent: np.ndarray | None = None
    side: str = "right"
    moments: tuple[str, ...] = ()
    moment_weights: np.ndarray | None = None

    @property
    def plain(self) -> bool:
        """Whether the base is fixed and no external load acts."""
        return self.base is None and (self.loads is None or not self.loads.loads)

    def loads_on(self, chain: Chain) -> list[Load]:
        """The loads at the samples on a design's ``chain``.

        A load on an attachment acts at that design's attachment (its position may be a
        parameter, or follow the body's size for a template), so it is placed here, per
        design (`exolink.loads_table.LoadsTable.for_chain`); the others are the same
        for every design.

        Parameters
        ----------
        chain : Chain
            The design's chain (the base model's structure).

        Returns
        -------
        list of Load
            Arrays of shape (S, 3), world frame [N, N*m], points [m].
        """
        shared = self._shared_loads
        if shared is not None:
            return shared
        assert self.loads is not None
        return self.loads.for_chain(chain)(self.t)

    @functools.cached_property
    def _shared_loads(self) -> list[Load] | None:
        """The loads at the samples if none is on an attachment (then every design's)."""
        if self.loads is None:
            return []
        if any(load.attachment is not None for load in self.loads.loads):
            return None
        return self.loads(self.t)


@dataclass(frozen=True, eq=False)
class SweepSpec:
    """A checked sweep spec (`read_spec`).

    Parameters
    ----------
    source : str
        The spec file.
    text : str
        Its text (kept in the dataset's metadata).
    model : dict
        The base model document (``docs/model-files.md``), or for a template base
        ``{"template": layout, "body_mass_kg": ..., "height_m": ..., "sex": ...,
        "planar": ..., "exo": {...}}``.
    drives : dict
        The drives document (``{"drives": {coordinate: table}}``).
    catalogue : Catalogue
        The motors (``[sizing] catalogue``).
    catalogues : dict of str to Catalogue
        The catalogues of a ``sizing.catalogue`` parameter, by its values.
    stride : float or None
        Distance walked per cycle [m] (``[sizing] stride_m``), for the energy per km.
    reserve : float
        The fraction of every motor rating kept in reserve (``[sizing] reserve``, default
        `exolink.actuators.selection.RESERVE`), as in ``exolink size --reserve``.
    walk : Walk
        The walk of the winding-temperature limit of motors with thermal data
        (``[sizing] walk_s`` [s] and ``ambient_C`` [°C], default `Walk()`: one hour at
        25 °C), as ``exolink size --walk`` and ``--ambient``.
    body_mass : float or None
        The wearer's body mass of a model file [kg] (``[model] body_mass_kg``), for the
        per-kg columns; a template's is its own (`body_masses`).
    bands : dict of str to NormativeBand
        The normative bands (``[normative]``) by the column they are compared with.
    minimums : dict of str to float
        Constraints: results column -> smallest allowed value.
    maximize : tuple of str
        The maximized objectives (`DesignSpace.maximize`).
    motions : tuple of SampledMotion
    parameters : tuple of Parameter
    designs : tuple of dict
        Every design: parameter path -> value (a float; a catalogue's name for
        ``sizing.catalogue``), in sampling order.
    rank : str
        The first objective (a results column, minimized unless in `maximize`).
    pareto : tuple of str
        The two objectives of the Pareto plot (minimized unless in `maximize`).
    reaction : bool
        Compute the base reaction's peaks.
    limits : dict of str to float
        Constraints: results column -> largest allowed value.
    fingerprint : str
        A hash of everything but the parameters' values (`design_key`).
    """

    source: str
    text: str
    model: dict[str, Any]
    drives: dict[str, Any]
    catalogue: Catalogue
    motions: tuple[SampledMotion, ...]
    parameters: tuple[Parameter, ...]
    designs: tuple[dict[str, Any], ...]
    rank: str
    pareto: tuple[str, str]
    reaction: bool
    limits: dict[str, float] = field(default_factory=dict)
    fingerprint: str = ""
    catalogues: dict[str, Catalogue] = field(default_factory=dict)
    stride: float | None = None
    reserve: float = RESERVE
    walk: Walk = field(default_factory=Walk)
    body_mass: float | None = None
    bands: dict[str, NormativeBand] = field(default_factory=dict)
    minimums: dict[str, float] = field(default_factory=dict)
    maximize: tuple[str, ...] = ()

    @property
    def space(self) -> DesignSpace:
        """The spec's designs and objectives (`DesignSpace`)."""
        return DesignSpace(source=self.source, text=self.text, parameters=self.parameters,
                           designs=self.designs, rank=self.rank, pareto=self.pareto,
                           limits=self.limits, minimums=self.minimums,
                           maximize=self.maximize)

    def maximized(self, column: str) -> bool:
        """Whether ``column`` is a maximized objective (`DesignSpace.maximized`)."""
        return column in self.maximize

    def body_masses(self, designs: Sequence[dict[str, Any]]) -> np.ndarray | None:
        """The wearer's body mass of each design [kg], shape (D,); None if not known.

        A template's body mass is the design's ``body_mass_kg`` (or the base's); a
        model file's is ``[model] body_mass_kg``, the same for every design.
        """
        if self.template:
            base = self.model["body_mass_kg"]
            return np.array([d.get("body_mass_kg", base) for d in designs], dtype=float)
        if self.body_mass is None:
            return None
        return np.full(len(designs), self.body_mass)

    @property
    def template(self) -> bool:
        """Whether the base model is a leg template."""
        return "template" in self.model

    def catalogue_of(self, design: dict[str, Any]) -> Catalogue:
        """The motor catalogue ``design`` is sized against."""
        name = design.get(CATALOGUE)
        return self.catalogue if name is None else self.catalogues[name]

    def design_key(self, design: dict[str, Any]) -> str:
        """The key of ``design`` (16 hex digits): its values and the spec's fingerprint."""
        return design_key(self.fingerprint, design)


def design_key(fingerprint: str, design: dict[str, Any]) -> str:
    """The key of ``design`` in a sweep of spec ``fingerprint`` (16 hex digits).

    Parameters
    ----------
    fingerprint : str
        `SweepSpec.fingerprint` (a dataset's ``exolink.fingerprint``).
    design : dict
        Parameter path -> value.
    """
    text = json.dumps([fingerprint, sorted(design.items())])
    return hashlib.sha256(text.encode()).hexdigest()[:16]


class SpecError(ArgumentError):
    """A sweep spec that cannot be run: one line naming the file, the key and the value."""


def _fail(source: str, message: str) -> SpecError:
    return SpecError(f"{source}: {message}")


def _table(source: str, doc: dict, key: str, required: bool = True) -> dict:
    value = doc.get(key, None if required else {})
    if not isinstance(value, dict):
        raise _fail(source, f"[{key}] must be a table, got {short_repr(value)}")
    return value


def _known(source: str, table: dict, where: str, keys: tuple[str, ...]) -> None:
    unknown = sorted(set(table) - set(keys))
    if unknown:
        raise _fail(source, f"{where}: unknown key(s) {', '.join(unknown)} "
                            f"(allowed: {', '.join(keys)})")


def _file(source: str, base: Path, value: object, where: str) -> Path:
    if not isinstance(value, str) or not value:
        raise _fail(source, f"{where} = {short_repr(value)} must be a file name")
    path = base / value
    if not path.is_file():
        raise _fail(source, f"{where} = {value!r}: no such file ({path})")
    return path


def _model(source: str, base: Path, doc: dict) -> tuple[dict, str]:
    """The base model document (or template table) and the text it hashes by."""
    from ..gait.templates import ExoParts, leg_chain
    from ..model import Chain
    from ..model.files import read_document

    table = _table(source, doc, "model")
    if "file" in table:
        _known(source, table, "[model]", ("file", "body_mass_kg"))
        path = _file(source, base, table["file"], "model.file")
        model = Chain.from_dict(read_document(path), source=str(path)).to_dict()
        return model, json.dumps(model, sort_keys=True)
    if "template" not in table:
        raise _fail(source, "[model] needs 'file' (a model file) or 'template' "
                            "(supporting or hung, with body_mass_kg and height_m)")
    _known(source, table, "[model]", ("template", *TEMPLATE_KEYS, "sex", "planar", "exo"))
    model = {"template": table["template"], "sex": table.get("sex", "male"),
             "planar": bool(table.get("planar", False)), "exo": dict(table.get("exo", {}))}
    for key in TEMPLATE_KEYS:
        if not finite_number(table.get(key)):
            raise _fail(source, f"model.{key} = {short_repr(table.get(key))} must be a number")
        model[key] = float(table[key])
    try:
        exo = ExoParts(**model["exo"])
        leg_chain(model["template"], model["body_mass_kg"], model["height_m"],
                  sex=model["sex"], planar=model["planar"], exo=exo)
    except TypeError as exc:
        raise _fail(source, f"[model.exo]: {exc}") from None
    except ArgumentError as exc:
        raise _fail(source, f"[model]: {exc}") from None
    return model, json.dumps(model, sort_keys=True)


def _body_mass(source: str, table: dict, model: dict[str, Any]) -> float | None:
    """A model file's ``[model] body_mass_kg`` [kg] (a template's is in ``model``)."""
    from ..gait.outputs import check_body_mass

    if "template" in model or "body_mass_kg" not in table:
        return None
    value = table["body_mass_kg"]
    if not finite_number(value):
        raise _fail(source, f"model.body_mass_kg = {short_repr(value)} must be a number [kg]")
    try:
        return check_body_mass(float(value), "model.body_mass_kg")
    except ArgumentError as exc:
        raise _fail(source, str(exc)) from None


def _normative(source: str, base: Path, doc: dict, motions: tuple[SampledMotion, ...],
               chain: Chain, per_kg_known: bool
               ) -> tuple[dict[str, NormativeBand], tuple[SampledMotion, ...], str]:
    """The ``[normative]`` bands by compared column, and the motions with named moments.

    Also the text the fingerprint takes; the motions gain their named moments' weights
    for a leg template (`SampledMotion.moment_weights`).
    """
    from ..gait.clinical import layout_of
    from ..gait.normative import band_columns, read_normative

    table = _table(source, doc, "normative", required=False)
    if not table:
        return {}, motions, ""
    _known(source, table, "[normative]", NORMATIVE_KEYS)
    path = _file(source, base, table.get("file"), "normative.file")
    names = table.get("map", {})
    if not isinstance(names, dict) or not all(isinstance(v, str) and v
                                              for v in names.values()):
        raise _fail(source, f"normative.map = {short_repr(names)} must map .gcd variables "
                            "to column names")
    try:
        bands = read_normative(path, names)
    except ExolinkError as exc:
        raise _fail(source, f"normative.file = {table['file']!r}: "
                            f"{str(exc).splitlines()[0]}") from None
    gait = [m for m in motions if m.percent is None]
    if gait:
        raise _fail(source, f"[normative]: the bands are by % gait, but motion "
                            f"{gait[0].name!r} is not a gait cycle (a C3D trial's cycle, "
                            "or gait_cycle = true for a motion that spans one)")
    try:
        layout_of(chain)
    except ArgumentError:
        pass  # not a leg template: the hinge torques are compared
    else:
        motions = tuple(_with_moments(m, chain) for m in motions)
    candidates = band_columns(motions[0].moments, chain.forces, per_kg_known)
    matched = {c: bands[c] for c in candidates if c in bands}
    if not matched:
        raise _fail(source, f"normative.file = {table['file']!r}: no band of the file "
                            f"({', '.join(bands)}) is of a compared column "
                            f"({', '.join(candidates)})")
    text = json.dumps([_content(path), sorted(names.items())])
    return matched, motions, text


def _with_moments(motion: SampledMotion, chain: Chain) -> SampledMotion:
    """``motion`` with the weights of its named moments (`SampledMotion.moment_weights`)."""
    from ..checks import match_coordinates
    from ..gait.clinical import joint_moments

    order = match_coordinates(chain.coordinates, motion.coordinates, what="motion")
    q = motion.q[:, order]
    unit = np.eye(chain.dof)
    # the moments are linear in Q: each of Q's unit vectors gives a column of weights
    each = [joint_moments(chain, q, np.broadcast_to(unit[k], q.shape), side=motion.side)
            for k in range(chain.dof)]
    names = tuple(each[0])
    weights = np.stack([np.stack([m[n] for n in names], axis=-1) for m in each], axis=-1)
    return replace(motion, moments=names, moment_weights=weights)


def _check_objectives(source: str, space: DesignSpace, motions: tuple[SampledMotion, ...],
                      bands: dict[str, NormativeBand], per_kg_known: bool,
                      stride_known: bool) -> None:
    """Refuse objectives and constraints on columns not computed (NaN in every row).

    Per kg without a body mass, % gait without a gait cycle, a band's without its band,
    per km without a stride.
    """
    from .gait_columns import BAND_STATS, band_column

    named = space.named_columns()
    produced = {band_column(stat, c) for c in bands for stat in BAND_STATS}
    for where, name in named:
        if name.endswith(("_Nmkg", "_Nkg")) and not name.startswith("band_") \
                and not per_kg_known:
            raise _fail(source, f"{where}: {name} is per kg of body mass, but no body mass "
                                "is known (a template's body_mass_kg, or [model] "
                                "body_mass_kg with a model file)")
        if name.endswith("_at_gait_pct") and all(m.percent is None for m in motions):
            raise _fail(source, f"{where}: {name} is by % gait, but no motion is a gait "
                                "cycle (a C3D trial's cycle, or gait_cycle = true)")
        if name == "energy_per_km_J" and not stride_known:
            raise _fail(source, f"{where}: {name} is per km walked, but no stride is known "
                                "([sizing] stride_m, the distance walked per cycle [m])")
        if name.startswith("band_") and name not in produced:
            raise _fail(source, f"{where}: {name} is not a band column ("
                                f"{', '.join(sorted(produced)) or 'no [normative] bands'})")


def _base_chain(model: dict[str, Any]) -> Chain:
    """The base model's chain (a template's at its base values): the designs' structure."""
    from ..model import Chain

    return Chain.from_dict(template_document(model, {}) if "template" in model else model)


def template_document(model: dict[str, Any], values: dict[str, float]) -> dict[str, Any]:
    """The model document of a template base with the template ``values`` of a design.

    Parameters
    ----------
    model : dict
        `SweepSpec.model` of a template base.
    values : dict of str to float
        ``body_mass_kg``, ``height_m`` [kg, m] and ``exo.<key>`` values that replace
        the base's.

    Raises
    ------
    ArgumentError
        A body or exo value the template refuses.
    """
    from ..gait.templates import ExoParts, leg_chain

    exo = dict(model["exo"])
    exo.update({k[4:]: v for k, v in values.items() if k.startswith("exo.")})
    body = {k: values.get(k, model[k]) for k in TEMPLATE_KEYS}
    return leg_chain(model["template"], body["body_mass_kg"], body["height_m"],
                     sex=model["sex"], planar=model["planar"], exo=ExoParts(**exo)).to_dict()


@one_read_per_file()  # a gait set's cycles and their loads: each C3D file parsed once
def _motions(source: str, base: Path, doc: dict, period: float | None, chain: Chain
             ) -> tuple[tuple[SampledMotion, ...], str]:
    """The ``[[motions]]``, each sampled once for the base model's ``chain``.

    A gait file's clinical angles map to the same coordinates for every design
    (`exolink.gait.source`: the adapter depends on the chain's structure, which designs
    share), so the motion is mapped once, here; ``cycle = [1, 2, 3]`` (a gait set) makes
    one motion per cycle, named ``<name>.cycle<k>``.
    """
    entries = doc.get("motions")
    if not isinstance(entries, list) or not entries:
        raise _fail(source, "no [[motions]] (each: file = \"motion.toml\", samples = 361)")
    out: list[SampledMotion] = []
    texts: list[str] = []
    for i, entry in enumerate(entries):
        where = f"motions[{i}]"
        if not isinstance(entry, dict):
            raise _fail(source, f"{where} must be a table")
        _known(source, entry, where, MOTION_KEYS)
        path = _file(source, base, entry.get("file"), f"{where}.file")
        samples = entry.get("samples", 361)
        if not isinstance(samples, int) or isinstance(samples, bool) or samples < 4:
            raise _fail(source, f"{where}.samples = {short_repr(samples)} must be an "
                                "integer >= 4")
        loads_path = (_file(source, base, entry["loads"], f"{where}.loads")
                      if "loads" in entry else None)
        name = entry.get("name", path.stem)
        given = entry.get("cycle")
        gait_set = isinstance(given, list)
        cycles: list[object] = given if isinstance(given, list) else [given]
        if not cycles or len(set(map(repr, cycles))) != len(cycles):
            raise _fail(source, f"{where}.cycle = {short_repr(given)} must name distinct "
                                "cycles, at least one")
        for cycle in cycles:
            label = f"{name}.cycle{cycle}" if gait_set else name
            if not isinstance(name, str) or label in [m.name for m in out]:
                raise _fail(source, f"{where}.name = {short_repr(name)} must be a new name")
            try:
                motion = _sampled_motion(entry, where, label, path, loads_path, samples,
                                         cycle, chain)
            except ExolinkError as exc:
                raise _fail(source, f"{where}: {str(exc).splitlines()[0]}") from None
            span = float(motion.t[-1] - motion.t[0])
            if period is not None and period < span * (1 - 1e-12):
                raise _fail(source, f"sizing.period_s = {period!r} is shorter than {where}'s "
                                    f"span ({span!r} s)")
            out.append(replace(motion, period=period or span))
            gait = {k: entry[k] for k in (*OPTIONS, "gait_cycle") if k in entry}
            texts.append(f"{label}:{samples}:{_content(path)}:"
                         f"{_content(loads_path) if loads_path else ''}"
                         + (f":{json.dumps(gait, sort_keys=True)}" if gait else ""))
    return tuple(out), "\n".join(texts)


def _sampled_motion(entry: dict, where: str, name: str, path: Path, loads_path: Path | None,
                    samples: int, cycle: object, chain: Chain) -> SampledMotion:
    """One motion of ``[[motions]]`` (a motion file or a gait file) at its samples."""
    from ..gait.source import (
        GaitOptions,
        check_gait_files,
        is_gait_file,
        read_gait_loads,
        read_gait_motion,
    )
    from ..loads_table import read_loads
    from ..motion.files import load_motion
    from ..synthesis import motion_base

    given = {k: entry[k] for k in OPTIONS if k in entry}
    if "cycle" in entry:
        given["cycle"] = cycle
    if "crop" in given and isinstance(given["crop"], list):
        given["crop"] = tuple(given["crop"])
    labels = {k: f"{where}.{k}" for k in OPTIONS}
    options = GaitOptions(**given, labels={**labels, "motion": f"{where}.file",
                                           "loads": f"{where}.loads"})
    check_gait_files(path, loads_path, options)
    gait_cycle = entry.get("gait_cycle", False)
    if not isinstance(gait_cycle, bool):
        raise ArgumentError(f"gait_cycle = {short_repr(gait_cycle)} must be true or false")
    cycle_of = None
    trajectory: Trajectory
    if is_gait_file(path):
        gait = read_gait_motion(path, chain, options)
        trajectory, cycle_of = gait.motion, gait.cycle
    else:
        trajectory = load_motion(path)
    t = trajectory.times(samples)
    q, qd, qdd = trajectory.evaluate(t)
    percent = None  # as exolink synthesize: a C3D trial's cycle, else --gait-cycle
    if cycle_of is not None:
        percent = cycle_of.percent(t)
    elif gait_cycle:
        percent = 100 * (t - trajectory.t_start) / (trajectory.t_end - trajectory.t_start)
    table = None
    if loads_path is not None:
        table = (read_gait_loads(loads_path, chain, options) if is_gait_file(loads_path)
                 else read_loads(loads_path))
        table.check_chain(chain)
        table.check_span(float(t[0]), float(t[-1]), what=f"{where} ({name})")
    return SampledMotion(name=name, t=t, coordinates=trajectory.coordinates, q=q, qd=qd,
                         qdd=qdd, period=float(t[-1] - t[0]),
                         base=motion_base(chain, trajectory, t), loads=table, percent=percent,
                         side=options.side or "right")


def _content(path: Path) -> str:
    """What a motion's or loads' file adds to the fingerprint: its text, or a C3D's hash."""
    if path.suffix.lower() == ".c3d":
        return hashlib.sha256(read_bytes(path)).hexdigest()
    return read_text(path)


def _parameter(source: str, entry: object, i: int, method: str) -> Parameter:
    where = f"parameters[{i}]"
    if not isinstance(entry, dict):
        raise _fail(source, f"{where} must be a table")
    _known(source, entry, where, ("path", "values", "range", "count"))
    path = entry.get("path")
    if not isinstance(path, str) or _steps(path) is None:
        raise _fail(source, f"{where}.path = {short_repr(path)} is not a key path "
                            "(e.g. links[0].proximal.length_m)")
    if ("values" in entry) == ("range" in entry):
        raise _fail(source, f"{where} ({path}): give 'values' or 'range', one of the two")
    if path == CATALOGUE:
        values = entry.get("values")
        if ("range" in entry or not isinstance(values, list) or not values
                or not all(isinstance(v, str) and v for v in values)
                or len(set(values)) != len(values)):
            raise _fail(source, f"{where}.values = {short_repr(values)} ({path}) must be a "
                                "list of distinct catalogue names or CSV files")
        return Parameter(path, tuple(values))
    if "values" in entry:
        values = entry["values"]
        if (not isinstance(values, list) or not values
                or not all(finite_number(v) for v in values)):
            raise _fail(source, f"{where}.values = {short_repr(values)} ({path}) must be a "
                                "non-empty list of numbers")
        return Parameter(path, tuple(float(v) for v in values))
    rng = entry["range"]
    if (not isinstance(rng, list) or len(rng) != 2 or not all(finite_number(v) for v in rng)
            or not rng[0] < rng[1]):
        raise _fail(source, f"{where}.range = {short_repr(rng)} ({path}) must be "
                            "[low, high] with low < high (an empty range)")
    count = entry.get("count")
    if method == "grid" and (not isinstance(count, int) or isinstance(count, bool)
                             or count < 2):
        raise _fail(source, f"{where}.count = {short_repr(count)} ({path}): a grid over "
                            "a range needs an integer count >= 2")
    values = (tuple(np.linspace(rng[0], rng[1], int(count or 2)).tolist()) if method == "grid"
              else ())
    return Parameter(path, values, float(rng[0]), float(rng[1]))


def _check_path(source: str, p: Parameter, model: dict, drives: dict, i: int) -> None:
    """Refuse a key path that names no field of the base documents."""
    where = f"parameters[{i}].path = {p.path!r}"
    if p.path == CATALOGUE:
        return
    if p.path == SPEED_FACTOR:
        if min(p.values or (float(p.low or 0.0), float(p.high or 0.0))) <= 0:
            raise _fail(source, f"{where}: a speed factor must be > 0")
        return
    if "template" in model and (p.path in TEMPLATE_KEYS or p.path.startswith("exo.")):
        if p.path.startswith("exo.") and p.path[4:] not in _EXO_KEYS:
            raise _fail(source, f"{where}: unknown template key (exo keys: "
                                f"{', '.join(_EXO_KEYS)})")
        return
    steps = _steps(p.path)
    assert steps is not None
    if p.path.startswith("drives."):
        target, what = drives, "the drives document"
    elif "template" in model:
        target, what = template_document(model, {}), "the template's model"
    else:
        target, what = model, "the base model"
    found = _resolve(target, steps)
    if found is None or not (finite_number(found[0][found[1]])
                             or steps[-1] == "ratio_range"):
        raise _fail(source, f"{where}: no such numeric field in {what}")


def _catalogue(source: str, base: Path, value: object, where: str) -> tuple[Catalogue, str]:
    """The catalogue named ``value`` (`CATALOGUES`, else a file) and its text."""
    path = CATALOGUES.get(value) if isinstance(value, str) else None
    path = path or _file(source, base, value, where)
    return read_catalogue(path), read_text(path)


def _walk(source: str, sizing: dict) -> Walk:
    """The walk of the winding-temperature limit: ``walk_s`` [s], ``ambient_C`` [degC]."""
    duration, ambient = sizing.get("walk_s", WALK_S), sizing.get("ambient_C", AMBIENT_C)
    if not finite_number(duration, minimum=0, strict=True):
        raise _fail(source, f"sizing.walk_s = {short_repr(duration)} must be a number > 0 "
                            "(the walk's duration [s], as exolink size --walk)")
    if not finite_number(ambient):
        raise _fail(source, f"sizing.ambient_C = {short_repr(ambient)} must be a finite "
                            "number (the ambient temperature [°C], as exolink size --ambient)")
    return Walk(float(duration), float(ambient))


def _designs(parameters: tuple[Parameter, ...], method: str, count: int | None,
             seed: int) -> tuple[dict[str, Any], ...]:
    paths = [p.path for p in parameters]
    if method == "grid":
        return tuple(dict(zip(paths, combo, strict=True))
                     for combo in itertools.product(*(p.values for p in parameters)))
    assert count is not None
    d = len(parameters)
    if method == "random":
        u = np.random.default_rng(seed).random((count, d))
    else:
        from scipy.stats import qmc

        engine = (qmc.LatinHypercube(d, seed=seed) if method == "lhs"
                  else qmc.Sobol(d, scramble=True, seed=seed))
        u = engine.random(count)
    columns = [p.at(u[:, k]).tolist() for k, p in enumerate(parameters)]
    return tuple({path: col[j] for path, col in zip(paths, columns, strict=True)}
                 for j in range(count))


def read_spec(path: str | os.PathLike) -> SweepSpec:
    """Read and check a sweep spec (TOML, ``docs/sweeps.md``).

    Files it names (model, drives, catalogue, motions) are relative to the spec's folder.

    Parameters
    ----------
    path : str or path-like
        The spec file.

    Returns
    -------
    SweepSpec

    Raises
    ------
    ExolinkError
        One line naming the file, the key and the value: not TOML, an unknown key, a
        key path that names no field of the base model or drives, an empty range or
        list, an unknown sampling method, a missing file; or the error of a file it
        names.
    """
    from ..actuators.transmissions import drives_from_document

    source = str(path)
    text = read_text(path)
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise _fail(source, f"not valid TOML ({exc})") from None
    _known(source, doc, "top level", ("schema", "model", "sizing", "motions", "sampling",
                                      "parameters", "objectives", "constraints", "normative"))
    base = Path(path).parent
    model, model_text = _model(source, base, doc)
    body_mass = _body_mass(source, doc["model"], model)
    sizing = _table(source, doc, "sizing", required=False)
    _known(source, sizing, "[sizing]", ("drives", "catalogue", "period_s", "stride_m",
                                             "reserve", "walk_s", "ambient_C"))
    drives_path = (_file(source, base, sizing["drives"], "sizing.drives")
                   if "drives" in sizing else EXAMPLE_DRIVES)
    drives = tomllib.loads(read_text(drives_path))
    drives_from_document(drives, str(drives_path))  # checked at the door
    catalogue, catalogue_text = _catalogue(source, base, sizing.get("catalogue", "example"),
                                           "sizing.catalogue")
    period = sizing.get("period_s")
    if period is not None and not finite_number(period, minimum=0, strict=True):
        raise _fail(source, f"sizing.period_s = {short_repr(period)} must be a number > 0")
    stride = sizing.get("stride_m")
    if stride is not None and not finite_number(stride, minimum=0, strict=True):
        raise _fail(source, f"sizing.stride_m = {short_repr(stride)} must be a number > 0")
    reserve = sizing.get("reserve", RESERVE)
    if not finite_number(reserve, minimum=0) or not reserve < 1:
        raise _fail(source, f"sizing.reserve = {short_repr(reserve)} must be a number in "
                            "[0, 1)")
    walk = _walk(source, sizing)
    chain = _base_chain(model)
    motions, motion_text = _motions(source, base, doc, period, chain)
    space = read_design_space(source, text, doc)
    per_kg_known = "template" in model or body_mass is not None
    bands, motions, normative_text = _normative(source, base, doc, motions, chain,
                                                per_kg_known)
    _check_objectives(source, space, motions, bands, per_kg_known, stride is not None)
    for i, p in enumerate(space.parameters):
        _check_path(source, p, model, drives, i)
    seen = [p.path for p in space.parameters]
    moving = [m.name for m in motions if not m.plain]
    if SPEED_FACTOR in seen and moving:
        raise _fail(source, f"parameters: {SPEED_FACTOR} with motion {moving[0]!r}, which has "
                            "a moving base or loads: not swept yet (their timing would change)")
    objectives = _table(source, doc, "objectives", required=False)
    reaction = bool(objectives.get("reaction", False))
    catalogues: dict[str, Catalogue] = {}
    for i, p in enumerate(space.parameters):
        for name in p.values if p.path == CATALOGUE else ():
            catalogues[name], csv_text = _catalogue(source, base, name,
                                                    f"parameters[{i}].values ({CATALOGUE})")
            catalogue_text += f"\n{name}:{csv_text}"
    base_text = json.dumps([model_text, drives, catalogue_text, motion_text, period, reaction,
                            stride] + ([] if reserve == RESERVE else [reserve])
                           + ([] if walk == Walk() else [walk.duration, walk.ambient])
                           + ([] if not space.limits else [sorted(space.limits.items())])
                           + ([] if not space.minimums else [sorted(space.minimums.items())])
                           + ([] if not space.maximize else [["maximize",
                                                              sorted(space.maximize)]])
                           + ([] if body_mass is None else [body_mass])
                           + ([normative_text] if normative_text else []))
    spec = SweepSpec(source=source, text=text, model=model, drives=drives,
                     catalogue=catalogue, motions=motions, parameters=space.parameters,
                     designs=space.designs, rank=space.rank, pareto=space.pareto,
                     reaction=reaction, limits=space.limits,
                     fingerprint=hashlib.sha256(base_text.encode()).hexdigest(),
                     catalogues=catalogues, stride=None if stride is None else float(stride),
                     reserve=float(reserve), walk=walk, body_mass=body_mass, bands=bands,
                     minimums=space.minimums, maximize=space.maximize)
    return spec


def read_design_space(source: str, text: str, doc: dict[str, Any] | None = None) -> DesignSpace:
    """The designs of a spec and how they are judged, from its text alone (no file read).

    `read_spec` calls it; a sweep's dataset carries the spec's text in its metadata, so
    that its report can be rebuilt from the dataset (`exolink.sweep.dataset`).

    Parameters
    ----------
    source : str
        Where the text comes from, for messages (the spec file, or a dataset's part).
    text : str
        The spec's TOML text.
    doc : dict, optional
        ``text`` already parsed.

    Returns
    -------
    DesignSpace

    Raises
    ------
    SpecError
        One line naming ``source``, the key and the value: not TOML, an unknown sampling
        method or key, an empty range or list, a key path given twice, objectives or
        constraints of the wrong kind.
    """
    if doc is None:
        try:
            doc = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            raise _fail(source, f"not valid TOML ({exc})") from None
    sampling = _table(source, doc, "sampling", required=False)
    _known(source, sampling, "[sampling]", ("method", "count", "seed"))
    method = sampling.get("method", "grid")
    if method not in METHODS:
        raise _fail(source, f"sampling.method = {short_repr(method)} must be one of "
                            f"{', '.join(METHODS)}")
    count = sampling.get("count")
    if method != "grid" and (not isinstance(count, int) or isinstance(count, bool)
                             or count < 1):
        raise _fail(source, f"sampling.count = {short_repr(count)} must be an integer >= 1")
    seed = sampling.get("seed", 0)
    if not isinstance(seed, int) or isinstance(seed, bool) or seed < 0:
        raise _fail(source, f"sampling.seed = {short_repr(seed)} must be an integer >= 0")
    entries = doc.get("parameters", [])
    if not isinstance(entries, list) or not entries:
        raise _fail(source, "no [[parameters]] (each: path = \"links[0].proximal.length_m\", "
                            "values = [...] or range = [low, high])")
    parameters = tuple(_parameter(source, e, i, method) for i, e in enumerate(entries))
    seen = [p.path for p in parameters]
    if len(set(seen)) != len(seen):
        raise _fail(source, "parameters: a key path is given twice")
    objectives = _table(source, doc, "objectives", required=False)
    _known(source, objectives, "[objectives]", ("rank", "pareto", "maximize", "reaction"))
    rank = objectives.get("rank", "motor_mass_kg")
    pareto = objectives.get("pareto", [rank, "positive_work_J"])
    for where, name in [("objectives.rank", rank),
                        *(("objectives.pareto", p) for p in (
                            pareto if isinstance(pareto, list) else []))]:
        if isinstance(name, dict) or (isinstance(name, str) and name[:1] in "+-"):
            raise _fail(source, f"{where} = {short_repr(name)}: an objective is a column "
                                "name; its direction is [objectives] maximize = [\"column\"] "
                                "(the others are minimized)")
    if not isinstance(rank, str) or not (isinstance(pareto, list) and len(pareto) == 2
                                         and all(isinstance(p, str) for p in pareto)):
        raise _fail(source, "objectives: rank must be a column name and pareto a list of two")
    maximize = _maximize(source, objectives.get("maximize", []), [rank, *pareto])
    constraints = _table(source, doc, "constraints", required=False)
    _known(source, constraints, "[constraints]", ("max", "min"))
    bounds = {}
    for kind in ("max", "min"):
        given = constraints.get(kind, {})
        if not isinstance(given, dict) or not all(finite_number(v) for v in given.values()):
            raise _fail(source, f"constraints.{kind} = {short_repr(given)} must map columns "
                                "to numbers")
        bounds[kind] = {k: float(v) for k, v in given.items()}
    return DesignSpace(source=source, text=text, parameters=parameters,
                       designs=_designs(parameters, method, count, seed), rank=rank,
                       pareto=(pareto[0], pareto[1]), limits=bounds["max"],
                       minimums=bounds["min"], maximize=maximize)


def _maximize(source: str, given: object, objectives: list[str]) -> tuple[str, ...]:
    """``[objectives] maximize``: a list of distinct objectives (``rank``, ``pareto``)."""
    if not (isinstance(given, list) and all(isinstance(c, str) for c in given)
            and len(set(given)) == len(given)):
        raise _fail(source, f"objectives.maximize = {short_repr(given)} must be a list of "
                            "distinct column names")
    for column in given:
        if column not in objectives:
            raise _fail(source, f"objectives.maximize: {column} is not an objective (rank "
                                f"or pareto: {', '.join(dict.fromkeys(objectives))})")
    return tuple(given)


def design_documents(spec: SweepSpec, design: dict[str, float],
                     template: dict[str, Any] | None = None
                     ) -> tuple[dict[str, Any], dict[str, Any], float]:
    """The model document, the drives document and the speed factor of ``design``.

    Parameters
    ----------
    spec : SweepSpec
    design : dict of str to float
        Parameter path -> value.
    template : dict, optional
        The template's model document at the design's body and exo values, if already
        built (a template costs about a millisecond).

    Raises
    ------
    ArgumentError
        A template value the template refuses.
    """
    model_values = model_fields(design)
    if spec.template and template is not None:
        model = _copy(template)
    elif spec.template:
        model = template_document(spec.model, {k: v for k, v in design.items()
                                               if k in TEMPLATE_KEYS or k.startswith("exo.")})
    else:
        model = _copy(spec.model)
    for k, v in model_values.items():
        apply_path(model, k, v)
    drives = spec.drives
    if any(k.startswith("drives.") for k in design):
        drives = _copy(drives)
        for k, v in design.items():
            if k.startswith("drives."):
                apply_path(drives, k, v)
    return model, drives, design.get(SPEED_FACTOR, 1.0)


def model_fields(design: dict[str, Any]) -> dict[str, float]:
    """The values of ``design`` that set fields of the model document, by key path."""
    return {k: v for k, v in design.items()
            if not k.startswith(("drives.", "motion.", "exo.", "sizing."))
            and k not in TEMPLATE_KEYS}


def _copy(doc: dict[str, Any]) -> dict[str, Any]:
    """A deep copy of a document of plain data (through JSON: several times faster)."""
    return json.loads(json.dumps(doc))
