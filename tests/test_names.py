"""The coordinate-name grammar lives in ``exolink.names``: helpers, and no copies."""

from __future__ import annotations

import ast
from pathlib import Path

import numpy as np
import pytest

from exolink import examples
from exolink.errors import ArgumentError
from exolink.events import Event, chain_events
from exolink.names import all_coordinates, coordinate, kind_of, link_of

PACKAGE = Path(__file__).resolve().parents[1] / "src" / "exolink"


def test_coordinate_and_link_of_are_inverse_over_a_long_chain():
    names = all_coordinates(12)
    for name in names:
        assert coordinate(kind_of(name), link_of(name)) == name
    # in chain order, every link's coordinates come together, gamma_{i-1} first
    links = [link_of(name) for name in names]
    assert links == sorted(links) and links.count(1) == 3 and links.count(12) == 4
    assert [coordinate(k, 10) for k in ("gamma", "alpha", "beta", "xi")] == [
        "gamma_9", "alpha_10", "beta_10", "xi_10"]


@pytest.mark.parametrize(("kind", "link"), [("delta", 1), ("gamma", 1), ("alpha", 0),
                                            ("xi", 1.0), ("beta", True)])
def test_coordinate_refuses_what_is_not_one(kind, link):
    with pytest.raises(ArgumentError, match="coordinate"):
        coordinate(kind, link)


@pytest.mark.parametrize("name", ["xi_0", "qd_xi_1", "alpha", "M_alpha_1", "gamma_x"])
def test_link_of_refuses_what_is_not_a_coordinate(name):
    with pytest.raises(ArgumentError, match="not a coordinate name"):
        link_of(name)


GRAMMAR = ("alpha_", "beta_", "gamma_", "xi_")


def _copies(path: Path) -> list[str]:
    """Coordinate names built by f-strings (``f"alpha_{i}"``) and names split at ``_``."""
    found = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.JoinedStr):
            for a, b in zip(node.values, node.values[1:], strict=False):
                if isinstance(a, ast.Constant) and isinstance(b, ast.FormattedValue) \
                        and str(a.value).endswith(GRAMMAR):
                    found.append(f"{path.name}:{node.lineno}: f-string {a.value!r}{{...}}")
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute) \
                and node.func.attr == "split" and node.args \
                and isinstance(node.args[0], ast.Constant) and node.args[0].value == "_":
            found.append(f"{path.name}:{node.lineno}: .split('_')")
    return found


@pytest.mark.parametrize("module", ["events.py", "forward.py", "model/chain.py"])
def test_the_grammar_is_not_rebuilt_outside_names(module):
    assert _copies(PACKAGE / module) == []


def test_the_messages_read_as_before():
    chain = examples.article()  # spherical A_1: gimbal lock of alpha_2 is watched
    events = {e.coordinate: e for e in chain_events(chain, q0=np.full(chain.dof, 1.0))
              if e.kind == "gimbal_lock"}
    q = np.zeros(chain.dof)
    assert events["alpha_2"].describe(0.5, q) == (
        "alpha_2 = 0 rad at t = 0.5 s: hinge A_1 reached gimbal lock (|sin alpha_2| = "
        f"{events['alpha_2'].limit:g}); gamma_1 and beta_2 turn about one axis there")
    closed = Event("closed", "xi_2", chain.coordinates.index("xi_2"), 0.0)
    assert closed.describe(0.25, q) == ("xi_2 reached 0 at t = 0.25 s: the variable section "
                                        "of link 2 closed (the rigid sections meet)")
    assert examples.fixed_length().locked == {"xi_1": 0.1}
    assert examples.sagittal().locked == {"alpha_1": np.pi / 2, "gamma_1": 0.0,
                                        "alpha_2": np.pi / 2}
