"""Every public parameter is documented, and every number or array carries its unit or shape.

In the manner of python-control's ``control/tests/docstrings_test.py``: walk the public
API (the ``__all__`` of the package and of its public modules), parse each docstring with
``numpydoc.docscrape`` and check it against the signature:

- every parameter of every public function, method and class constructor appears in the
  ``Parameters`` (or ``Other Parameters``) section;
- every parameter that is a float or an array (by its annotation or its documented type)
  says its unit in brackets (``[m]``, ``[rad, m]``, ``[N*m]``, ``[kg*m^2]``), its shape
  (``shape (...)``, ``(..., dof)``), or that it is "dimensionless", a "count" or an
  "index".
"""

from __future__ import annotations

import dataclasses
import importlib
import inspect
import re
import warnings
from collections.abc import Callable, Iterator

import pytest

numpydoc = pytest.importorskip("numpydoc.docscrape")

PUBLIC = ["exolink", "exolink.model", "exolink.motion", "exolink.actuators", "exolink.export",
          "exolink.symbolic", "exolink.io", "exolink.names", "exolink.examples", "exolink.loads",
          "exolink.errors", "exolink.checks"]

# TEMPORARY (issue 11): modules whose docstrings are being fixed on another branch of the
# same issue. Their objects are expected to fail (not strictly); delete this set when that
# branch merges.
PENDING = {
    "exolink.actuators.report", "exolink.actuators.selection", "exolink.actuators.transmissions",
    "exolink.events", "exolink.export.coordmap", "exolink.export.crosscheck",
    "exolink.export.plan", "exolink.inputs", "exolink.model.parts", "exolink.model.schema",
    "exolink.simulation", "exolink.simulation_plots", "exolink.symbolic.codegen",
    "exolink.synthesis", "exolink.synthesis_files",
}

# Objects outside PENDING whose docstrings still lack a parameter or a unit (issue 11): a
# ratchet, strictly expected to fail; fix one, and delete it here.
UNDOCUMENTED = {
    "exolink.actuators.catalogue.Catalogue",
    "exolink.actuators.catalogue.read_catalogue",
    "exolink.actuators.requirements.DutyCycle",
    "exolink.actuators.requirements.DutyCycle.mean",
    "exolink.actuators.requirements.Requirements",
    "exolink.actuators.requirements.Segment",
    "exolink.actuators.requirements.requirements",
    "exolink.actuators.requirements.segment_from_controls",
    "exolink.actuators.requirements.segment_from_table",
    "exolink.actuators.sizing.SizingRun",
    "exolink.actuators.sizing.SizingRun.write",
    "exolink.checks.Problem",
    "exolink.checks.Problem.at",
    "exolink.checks.Problems.add",
    "exolink.checks.Problems.add_problem",
    "exolink.checks.Problems.add_text",
    "exolink.checks.Problems.note",
    "exolink.checks.Problems.raise_if_any",
    "exolink.checks.Problems.unknown_keys",
    "exolink.checks.finite_number",
    "exolink.checks.short_repr",
    "exolink.checks.state_array",
    "exolink.dynamics.bias_forces",
    "exolink.dynamics.gravity_forces",
    "exolink.dynamics.kinetic_energy",
    "exolink.dynamics.mass_matrix",
    "exolink.dynamics.potential_energy",
    "exolink.examples.Variant",
    "exolink.io.atomic.atomic_path",
    "exolink.io.atomic.atomic_write_text",
    "exolink.io.tables.read_table",
    "exolink.io.tables.read_text",
    "exolink.model.chain.Chain.from_dict",
    "exolink.model.chain.Chain.from_toml",
    "exolink.model.chain.Chain.hinge",
    "exolink.model.chain.Chain.to_toml",
    "exolink.model.chain.Chain.with_axial_inertia",
    "exolink.motion.analytic.AnalyticMotion",
    "exolink.motion.analytic.AnalyticMotion.evaluate",
    "exolink.motion.base.Trajectory.times",
    "exolink.motion.cycle.CycleSamples",
    "exolink.motion.sampled.SampledMotion.evaluate",
    "exolink.names.acceleration_name",
    "exolink.names.all_coordinates",
    "exolink.names.force_name",
    "exolink.names.is_coordinate",
    "exolink.names.is_length",
    "exolink.names.is_lengthwise_force",
    "exolink.names.is_torque",
    "exolink.names.kind_of",
    "exolink.names.tex_label",
    "exolink.names.unit_of",
    "exolink.names.velocity_name",
    "exolink.symbolic.equations.Equations",
    "exolink.symbolic.equations.Equations.to_latex",
    "exolink.symbolic.equations.Equations.to_python",
    "exolink.symbolic.equations.Equations.velocity_terms",
    "exolink.symbolic.parameters.parameter_values",
}

#: A type that is a number or an array of numbers (annotation or documented type).
_NUMERIC = re.compile(r"\b(float|ArrayLike|array_like|array|ndarray|np\.ndarray)\b")
#: A unit in brackets, a shape, or a word saying there is no unit.
_QUANTIFIED = re.compile(r"\[[^\]]+\]|\bshape\b|\(\s*\.\.\.|\b(dimensionless|count|index)\b")


def _public_modules() -> Iterator:
    for name in PUBLIC:
        try:
            yield importlib.import_module(name)
        except ModuleNotFoundError:  # a public module that this version does not have yet
            continue


def _callables() -> dict[str, Callable]:
    """Every public function, class and method of the public API, by qualified name."""
    found: dict[str, Callable] = {}
    for module in _public_modules():
        for name in module.__all__:
            obj = getattr(module, name)
            if not (inspect.isfunction(obj) or inspect.isclass(obj)):
                continue
            found.setdefault(f"{obj.__module__}.{obj.__qualname__}", obj)
            if inspect.isclass(obj):
                for attr, member in vars(obj).items():
                    if attr.startswith("_"):
                        continue
                    function = getattr(member, "__func__", member)  # class- and staticmethods
                    if inspect.isfunction(function):
                        found.setdefault(f"{obj.__module__}.{function.__qualname__}", function)
    return found


def _parameters(obj: Callable) -> list[inspect.Parameter]:
    """The parameters a caller passes (no ``self``/``cls``; a class: its constructor's)."""
    if inspect.isclass(obj) and issubclass(obj, BaseException):
        return []  # the exceptions document their message, not Exception's *args
    try:
        signature = inspect.signature(obj)
    except (TypeError, ValueError):
        return []
    params = list(signature.parameters.values())
    if params and params[0].name in ("self", "cls") and not inspect.isclass(obj):
        params = params[1:]
    if inspect.isclass(obj) and dataclasses.is_dataclass(obj):
        params = [p for p in params if obj.__dataclass_fields__[p.name].init]
    return params


def docstring_problems(obj: Callable) -> list[str]:
    """What the docstring of ``obj`` lacks: undocumented parameters, numbers without units."""
    params = _parameters(obj)
    if not params:
        return []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # numpydoc warns of sections it does not know
        doc = numpydoc.NumpyDocString(inspect.getdoc(obj) or "")
    documented: dict[str, tuple[str, str]] = {}
    for entry in [*doc["Parameters"], *doc["Other Parameters"]]:
        for name in entry.name.split(","):
            documented[name.strip().lstrip("*\\")] = (entry.type, " ".join(entry.desc))
    problems = []
    for p in params:
        if p.name not in documented:
            problems.append(f"parameter {p.name!r} is not documented")
            continue
        kind, text = documented[p.name]
        annotation = p.annotation if isinstance(p.annotation, str) else str(p.annotation)
        numeric = _NUMERIC.search(kind) or (
            p.annotation is not inspect.Parameter.empty and _NUMERIC.search(annotation))
        if numeric and not _QUANTIFIED.search(f"{kind} {text}"):
            problems.append(f"parameter {p.name!r} ({kind or annotation}) gives no unit "
                            "[...], shape, or 'dimensionless'/'count'/'index'")
    return problems


def _cases() -> list:
    cases = []
    for name, obj in sorted(_callables().items()):
        marks = []
        if getattr(obj, "__module__", "") in PENDING:
            marks.append(pytest.mark.xfail(reason="docstrings fixed on another branch",
                                           strict=False))
        elif name in UNDOCUMENTED:
            marks.append(pytest.mark.xfail(reason="docstring not yet complete", strict=True))
        cases.append(pytest.param(obj, id=name, marks=marks))
    return cases


@pytest.mark.parametrize("obj", _cases())
def test_public_parameters_are_documented_with_units(obj: Callable) -> None:
    problems = docstring_problems(obj)
    assert not problems, f"{obj.__qualname__}: " + "; ".join(problems)


# --- the checker itself ---------------------------------------------------------------


def _length_without_unit(length: float, count: int) -> float:
    """A length.

    Parameters
    ----------
    length : float
        The length of a section.
    count : int
        How many.
    """
    return length * count


def _length_with_unit(length: float, q: object, n: int) -> float:
    """A length.

    Parameters
    ----------
    length : float
        The length of a section [m].
    q : array_like
        Coordinates, shape (..., dof).
    n : int
        How many.
    """
    return length * n


def _undocumented(length: float, extra: int) -> float:
    """A length.

    Parameters
    ----------
    length : float
        [m].
    """
    return length * extra


def test_the_checker_finds_a_missing_unit_and_a_missing_parameter() -> None:
    assert docstring_problems(_length_with_unit) == []
    (missing_unit,) = docstring_problems(_length_without_unit)
    assert "'length'" in missing_unit and "unit" in missing_unit
    assert docstring_problems(_undocumented) == ["parameter 'extra' is not documented"]


def test_the_walk_reaches_the_main_api() -> None:
    names = _callables()
    for expected in ("exolink.dynamics.inverse_dynamics", "exolink.model.chain.Chain",
                     "exolink.model.chain.Chain.from_toml", "exolink.kinematics.points"):
        assert expected in names
