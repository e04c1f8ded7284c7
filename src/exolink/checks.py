"""Checks at the door, shared by every reader and public function.

State arrays are checked and named in every error (`state_array`, `states`); single
values by `finite_number`; texts of bad values are cut by `short_repr`; a trajectory's
coordinates are put in a chain's order by `match_coordinates`; `Problems` collects
every problem of a file, each naming the file, the key and the value, so that one
error reports them all.
"""

from __future__ import annotations

import math
import re
import sys
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from . import result_memory
from .errors import ArgumentError, ArgumentTypeError, ExolinkError, MotionError, ResultOverflowError
from .names import REACTION_COLUMNS, acceleration_name

if TYPE_CHECKING:
    from .model import Chain

__all__ = ["Problem", "Problems", "finite_number", "finite_result", "match_coordinates",
           "plain_repr", "refuse_non_finite", "require_type", "short_repr", "state_array", "states",
           "result_array", "result_into", "text_float", "text_int", "thread_count"]


def finite_number(value: object, *, minimum: float | None = None, strict: bool = False) -> bool:
    """True if ``value`` is a finite real number (an int or float, not a bool).

    Parameters
    ----------
    value : object
        The value to check (numpy floats count; numpy integers and strings do not).
    minimum : float or None
        None: any finite number; else also ``value >= minimum`` (``> minimum`` when
        ``strict``), in the value's unit (``[m]`` for a length, ``[kg]`` for a mass...).
    strict : bool
        Whether ``minimum`` itself is excluded.
    """
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return False
    if isinstance(value, int) and abs(value) > sys.float_info.max:
        return False  # beyond the float range (math.isfinite would overflow)
    if not math.isfinite(value):
        return False
    if minimum is None:
        return True
    return value > minimum if strict else value >= minimum


#: A number as exolink reads it from text: ASCII digits, an optional sign, point and
#: exponent, or inf / infinity / nan (refused later as not finite, naming the value).
_NUMBER = re.compile(r"[+-]?(?:(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?|inf|infinity|nan)",
                     re.IGNORECASE | re.ASCII)
_INTEGER = re.compile(r"[+-]?\d+", re.ASCII)


def text_float(text: str) -> float:
    """The number a text cell or argument spells, ASCII digits only.

    As ``float(text)`` (surrounding spaces and tabs ignored), except that only ASCII
    digits count: Arabic-Indic (``'٣'``), full-width (``'１'``) and other Unicode digits,
    Unicode spaces and the digit separator ``_`` (``'1_0'``) are refused. Every reader of
    numbers from text goes through it (CSV tables and motions, OpenSim storage files,
    normative bands, catalogues, command-line numbers).

    Parameters
    ----------
    text : str
        The text of one number.

    Returns
    -------
    float
        Possibly ``inf`` or ``nan`` (spelled so): the caller refuses them naming the
        field.

    Raises
    ------
    ValueError
        If the text is not a number of that form (as ``float`` does: callers turn it
        into their own one-line error).
    """
    body = text.strip(" \t\r\n")
    if not _NUMBER.fullmatch(body):
        raise ValueError(f"not a number: {short_repr(text)}")
    return float(body)


def text_int(text: str) -> int:
    """The integer a text spells (ASCII digits, an optional sign; spaces around ignored).

    Parameters
    ----------
    text : str
        The text of one integer.

    Raises
    ------
    ValueError
        If it is not an integer of that form.
    """
    body = text.strip(" \t\r\n")
    if not _INTEGER.fullmatch(body):
        raise ValueError(f"not an integer: {short_repr(text)}")
    return int(body)


def short_repr(value: object, limit: int = 60, *, end: str = "...") -> str:
    """``repr(value)``, cut to ``limit - 3`` characters and ``end`` when longer than ``limit``.

    Parameters
    ----------
    value : object
        The value to show (a bad value, for an error message).
    limit : int
        The longest text returned unchanged, a count of characters.
    end : str
        What replaces the cut tail.
    """
    text = plain_repr(value)
    return text if len(text) <= limit else text[: limit - 3] + end


def plain_repr(value: object) -> str:
    """``repr(value)`` with numbers shown as plain numbers, for messages.

    A numpy scalar shows as the Python number it holds (``0.085``, not
    ``np.float64(0.085)``), also inside lists, tuples and dicts; an integer beyond the
    float range as ``an integer of N digits`` (its digits may be too many to print).

    Parameters
    ----------
    value : object
        The value to show.
    """
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, int) and not isinstance(value, bool) \
            and abs(value) > sys.float_info.max:
        return f"an integer of {math.floor(math.log10(abs(value))) + 1} digits"
    if isinstance(value, (list, tuple)):
        inner = [plain_repr(v) for v in value]
        if isinstance(value, tuple):
            return "(" + ", ".join(inner) + ("," if len(inner) == 1 else "") + ")"
        return "[" + ", ".join(inner) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{plain_repr(k)}: {plain_repr(v)}" for k, v in value.items()) \
            + "}"
    return repr(value)


def require_type(value: object, expected: type | tuple[type, ...], name: str,
                 what: str) -> None:
    """Refuse ``value`` unless it is an instance of ``expected``.

    Parameters
    ----------
    value : object
        The argument as passed.
    expected : type or tuple of type
        The accepted types.
    name : str
        The argument's name, for the message (``"chain"``, ``"extra"``...).
    what : str
        The expected type in words (``"an exolink Chain"``, ``"a real number [kg*m^2]"``).

    Raises
    ------
    ArgumentTypeError
        ``"<name> must be <what>, not <type> <value>"``; also a ``TypeError``.
    """
    if not isinstance(value, expected):
        raise ArgumentTypeError(
            f"{name} must be {what}, not {type(value).__name__} {short_repr(value)}")


def thread_count(threads: object) -> int:
    """``threads`` checked: a count of worker threads, an int >= 1.

    Parameters
    ----------
    threads : object
        The ``threads=`` argument as passed (a count).

    Raises
    ------
    ArgumentTypeError
        If it is not an int (a bool is not).
    ArgumentError
        If it is below 1.
    """
    require_type(threads, (int, np.integer), "threads", "an int >= 1 (a count of worker threads)")
    count = int(threads)  # type: ignore[call-overload]
    if isinstance(threads, bool) or count < 1:
        raise ArgumentError(f"threads = {plain_repr(threads)} (must be an int >= 1)")
    return count


def result_array(out: object, shape: tuple[int, ...],
                 inputs: Mapping[str, object] | None = None) -> np.ndarray:
    """The array a batched call writes its result into: ``out=`` checked, or a new one.

    Parameters
    ----------
    out : ndarray or None
        The caller's ``out=`` argument, of shape ``shape`` and in the result's units
        (None: a new array, `exolink.result_memory.empty`: a large one may be the
        memory of a result its caller has let go).
    shape : tuple of int
        The result's shape (counts).
    inputs : mapping of str to object, optional
        The arrays the call reads, by name (the state arguments as passed): ``out``
        must share no memory with any of them.

    Returns
    -------
    ndarray, shape ``shape``, float64, C-contiguous, writeable
        ``out`` itself, or a new (uninitialized) array.

    Raises
    ------
    ArgumentTypeError
        ``out`` is not a numpy array.
    ArgumentError
        ``out`` has another shape or dtype, is not C-contiguous, is read-only, or shares
        memory with an input (named).
    """
    if out is None:
        return result_memory.empty(shape)
    require_type(out, np.ndarray, "out", "a numpy array of float64 (or None)")
    assert isinstance(out, np.ndarray)  # for the type checker
    problem = (f"has shape {out.shape}, the result's is {shape}" if out.shape != shape
               else f"has dtype {out.dtype}, must be float64" if out.dtype != np.float64
               else "is not C-contiguous" if not out.flags.c_contiguous
               else "is read-only" if not out.flags.writeable
               else next((f"shares memory with {name}" for name, a in (inputs or {}).items()
                          if isinstance(a, np.ndarray) and np.may_share_memory(out, a)), ""))
    if problem:
        raise ArgumentError(f"out {problem}")
    return out


def result_into(out: object, result: np.ndarray,
                inputs: Mapping[str, object] | None = None) -> np.ndarray:
    """``result``, or a copy of it in ``out`` (checked by `result_array`) if one is given.

    For a back end that computes into arrays of its own (the numpy reference).

    Parameters
    ----------
    out : ndarray or None
        The caller's ``out=`` argument, of the result's shape and units.
    result : ndarray
        The computed result, any shape, in its own units.
    inputs : mapping of str to object, optional
        As in `result_array`.

    Returns
    -------
    ndarray
        ``out`` holding ``result``, or ``result`` itself.
    """
    if out is None:
        return result
    dest = result_array(out, result.shape, inputs)
    dest[...] = result
    return dest


def finite_result(chain: Chain, out: np.ndarray, named: Mapping[str, object],
                  what: str = "forces") -> np.ndarray:
    """``out`` if every entry is finite; else an error naming the sample and the entry.

    Parameters
    ----------
    chain : Chain
        Names the entries.
    out : ndarray, shape (..., dof), (..., dof, dof) or (..., 6)
        A result: ``"forces"`` (``chain.forces`` order) [N*m, N], ``"accelerations"``
        [rad/s^2, m/s^2], ``"M"`` (the mass matrix) or ``"base reaction"`` (force [N],
        moment [N*m]).
    named : mapping of str to array_like, shape (..., dof)
        The state arguments it came from, checked first (`states`): a non-finite input
        is named as such.
    what : str
        Which of those ``out`` is.

    Raises
    ------
    ResultOverflowError
        The inputs are finite but the result is not (they overflow float64).
    """
    if np.isfinite(out).all():
        return out
    states(chain, **named)  # raises, naming the input, when one is not finite
    tail = 2 if what == "M" else 1
    bad = tuple(int(i) for i in np.argwhere(~np.isfinite(out))[0])
    sample, k = bad[:-tail], bad[-tail:]
    if what == "M":
        entry = f"M[{chain.coordinates[k[0]]}, {chain.coordinates[k[1]]}]"
    elif what == "base reaction":
        entry = REACTION_COLUMNS[k[0]]
    elif what == "accelerations":
        entry = acceleration_name(chain.coordinates[k[0]])
    else:
        entry = chain.forces[k[0]]
    where = f" at sample {sample}" if sample else ""
    value = float(out[bad])
    raise ResultOverflowError(f"the {what} overflow{where}: {entry} = {value!r} from finite "
                              "inputs (coordinates, rates or forces too large for float64)",
                              sample=sample, entry=entry, value=value)


def match_coordinates(expected: Sequence[str], given: Sequence[str], *, what: str,
                      extra: bool = False) -> list[int]:
    """The index in ``given`` of each name of ``expected``, in the order of ``expected``.

    Parameters
    ----------
    expected : sequence of str
        The chain's coordinates (``chain.coordinates``).
    given : sequence of str
        The coordinates a trajectory (or table) prescribes, in its own order.
    what : str
        Starts the message (``"trajectory"``, ...).
    extra : bool
        Whether ``given`` may hold coordinates that are not in ``expected``.

    Raises
    ------
    MotionError
        ``"{what} coordinates do not match the chain: missing ...; not in the chain ..."``.
    """
    missing = [c for c in expected if c not in given]
    unknown = [] if extra else [c for c in given if c not in expected]
    if missing or unknown:
        parts = [f"missing {', '.join(missing)}"] if missing else []
        if unknown:
            parts.append(f"not in the chain {', '.join(unknown)}")
        raise MotionError(f"{what} coordinates do not match the chain: " + "; ".join(parts))
    return [list(given).index(c) for c in expected]


def refuse_non_finite(t: np.ndarray, values: np.ndarray, names: Sequence[str],
                      units: Sequence[str], reason: str) -> None:
    """Raise `MotionError` naming the first non-finite entry of a table over time.

    Parameters
    ----------
    t : ndarray, shape (N,)
        The times of the rows [s].
    values : ndarray, shape (N, k)
        The table (a motion's coordinates, its forces...).
    names, units : sequence of str
        The name and the unit of each column.
    reason : str
        Ends the message, in parentheses (``"the motion overflows the float range"``).

    Raises
    ------
    MotionError
        ``"{name} = {value} {unit} at t = {time} s is not finite ({reason})"`` for the
        column that is not finite at the earliest such row (the first such column there).
    """
    bad = ~np.isfinite(values)
    if not np.any(bad):
        return
    k, j = (int(i) for i in np.argwhere(bad)[0])  # row-major: earliest sample first
    raise MotionError(f"{names[j]} = {float(values[k, j])!r} {units[j]} at t = "
                      f"{float(t[k])!r} s is not finite ({reason})")


@dataclass(frozen=True)
class Problem:
    """One invalid field, rendered ``field = value unit (reason)``.

    Parameters
    ----------
    field : str
        The field's name (``"length"``, ``"mass"``, ...); a reader renders its own key
        path in its place (`at`).
    value : object
        The value given.
    unit : str
        The unit the value is in (``"m"``, ``"kg*m^2"``), or ``""`` when the value is
        not a number.
    reason : str
        What the value must be.
    """

    field: str
    value: object
    unit: str
    reason: str

    def at(self, key: str) -> str:
        """The problem with ``key`` in place of the field name.

        Parameters
        ----------
        key : str
            The key path to render (``"links[0].proximal.length_m"``).
        """
        unit = f" {self.unit}" if self.unit else ""
        return f"{key} = {short_repr(self.value)}{unit} ({self.reason})"

    def __str__(self) -> str:
        return self.at(self.field)


class Problems:
    """Collects every problem of one source as ``SOURCE: key = value (reason)`` texts.

    Parameters
    ----------
    source : str
        Starts every problem (a file name, say).

    Attributes
    ----------
    items : list of str
        The problems found so far, in the order found.
    """

    def __init__(self, source: str):
        self.source = source
        self.items: list[str] = []

    def __len__(self) -> int:
        return len(self.items)

    def add(self, key: str, value: object, reason: str) -> None:
        """Add ``SOURCE: key = short_repr(value) (reason)``.

        Parameters
        ----------
        key : str
            The key path of the bad value (``"links[0].proximal.length_m"``).
        value : object
            The bad value, shown by `short_repr`.
        reason : str
            What the value must be.
        """
        self.items.append(f"{self.source}: {key} = {short_repr(value)} ({reason})")

    def add_problem(self, key: str, problem: Problem) -> None:
        """Add ``SOURCE: key = value unit (reason)`` of a structured problem.

        Parameters
        ----------
        key : str
            The key path rendered in place of the problem's field name.
        problem : Problem
            The field's value, unit and reason.
        """
        self.items.append(f"{self.source}: {problem.at(key)}")

    def add_text(self, key: str, text: str) -> None:
        """Add ``SOURCE: key`` followed directly by ``text`` (e.g. ``" is missing"``).

        Parameters
        ----------
        key : str
            The key path the problem is about.
        text : str
            The rest of the problem, with its leading space.
        """
        self.items.append(f"{self.source}: {key}{text}")

    def note(self, text: str) -> None:
        """Add ``SOURCE: text``, a problem already worded with its key and value.

        Parameters
        ----------
        text : str
            The whole problem, without the source.
        """
        self.items.append(f"{self.source}: {text}")

    def unknown_keys(self, table: dict, allowed: Iterable[str], where: str) -> None:
        """Add one problem for each key of ``table`` (at key path ``where``) not allowed.

        Parameters
        ----------
        table : dict
            A table of the file, as read.
        allowed : iterable of str
            The keys the table may have, in the order the message lists them.
        where : str
            The table's key path (``"links[0]"``); ``""`` for the top level.
        """
        allowed = tuple(allowed)
        for key in table:
            if key not in allowed:
                path = f"{where}.{key}" if where else key
                self.add(path, table[key], f"unknown key; allowed: {', '.join(allowed)}")

    def raise_if_any(self, error: type[ExolinkError]) -> None:
        """Raise ``error(items)`` if any problem was found.

        Parameters
        ----------
        error : type of ExolinkError
            The error class to raise (`ModelError`, `TableError`, ...).
        """
        if self.items:
            raise error(self.items)


def state_array(
    chain: Chain, name: str, value: object, *, width: int | None = None
) -> tuple[np.ndarray, tuple[int, ...]]:
    """A state argument as a float array of shape ``(N, width)`` and its leading shape.

    Parameters
    ----------
    chain : Chain
        Gives the expected width (``chain.dof``) unless ``width`` is given.
    name : str
        The argument's name, for error messages (``"q"``, ``"qd"``, ...).
    value : array_like, shape (..., width)
        The argument as passed, in its own unit ([rad, m] for ``q``, ...).
    width : int or None
        The length of the last axis, a count; None: ``chain.dof``.

    Raises
    ------
    ArgumentTypeError
        If the value is not a real numeric array (strings, objects, complex values).
    ArgumentError
        If it has the wrong last axis or is not finite.
    """
    width = chain.dof if width is None else width
    try:
        arr = np.asarray(value)
        if arr.dtype.kind not in "biufO":  # complex values are refused, not cut to real
            raise TypeError(arr.dtype)
        arr = arr.astype(float, copy=False)
    except (TypeError, ValueError):
        raise ArgumentTypeError(
            f"{name} must be a real numeric array of shape (..., {width}), not "
            f"{type(value).__name__} {short_repr(value)}"
        ) from None
    if arr.ndim == 0 or arr.shape[-1] != width:
        names = ", ".join(chain.coordinates) if width == chain.dof else f"{width} values"
        raise ArgumentError(
            f"{name} has shape {arr.shape}; its last axis must have {width} entries ({names})"
        )
    if not np.all(np.isfinite(arr)):
        bad = np.argwhere(~np.isfinite(arr))[0]
        which = f" ({chain.coordinates[bad[-1]]})" if width == chain.dof else ""
        raise ArgumentError(
            f"{name} is not finite at index {tuple(int(i) for i in bad)}{which}: "
            f"{float(arr[tuple(bad)])!r}"
        )
    lead = arr.shape[:-1]
    return arr.reshape(-1, width), lead


def states(chain: Chain, **named: object) -> tuple[list[np.ndarray], tuple[int, ...]]:
    """Several state arguments, checked, broadcast over their leading axes, flattened.

    Returns the arrays in the order given, each of shape ``(N, dof)``, and the common
    leading shape (so that results can be reshaped to ``lead + (...)``).

    Parameters
    ----------
    chain : Chain
        Gives the expected width, ``chain.dof``.
    **named : array_like, shape (..., dof)
        The state arguments by name (``q=...``, ``qd=...``), each checked by
        `state_array`; units those of the argument ([rad, m], [rad/s, m/s], ...).

    Raises
    ------
    ArgumentError
        As `state_array`, or if the leading shapes do not broadcast.
    """
    arrays, leads = [], []
    for name, value in named.items():
        arr, lead = state_array(chain, name, value)
        arrays.append(arr.reshape(lead + (arr.shape[-1],)))
        leads.append(lead)
    try:
        lead = np.broadcast_shapes(*leads)
    except ValueError:
        desc = ", ".join(f"{k}: {v}" for k, v in zip(named, leads, strict=True))
        raise ArgumentError(
            f"state arguments have leading (sample) shapes that do not broadcast: {desc}"
        ) from None
    flat = [np.broadcast_to(a, lead + a.shape[-1:]).reshape(-1, a.shape[-1]) for a in arrays]
    return flat, lead
