"""The kernel contract: the back-end selector, the joint kinds, the read-only structure."""

from __future__ import annotations

import importlib.util

import numpy as np
import pytest

from exolink import reference
from exolink.article import article_chain
from exolink.backend import Mode, backend
from exolink.structure import JointKind

HAS_NUMBA = importlib.util.find_spec("numba") is not None


def test_jit_false_is_the_numpy_reference(monkeypatch):
    monkeypatch.delenv("EXOLINK_NO_JIT", raising=False)
    assert backend(jit=False) is reference
    assert backend(False) is backend(jit=False)


@pytest.mark.parametrize("value", ["1", "yes"])
def test_exolink_no_jit_selects_the_reference_on_the_next_call(monkeypatch, value):
    monkeypatch.setenv("EXOLINK_NO_JIT", value)
    assert backend() is reference
    monkeypatch.setenv("EXOLINK_NO_JIT", "0")
    if HAS_NUMBA:
        from exolink import compiled

        assert backend() is compiled
    else:
        assert backend() is reference


@pytest.mark.skipif(HAS_NUMBA, reason="numba is installed")
def test_jit_true_without_numba_is_an_import_error():
    with pytest.raises(ImportError, match="numba"):
        backend(True)


def test_modes_are_the_kernel_codes():
    assert [int(m) for m in Mode] == [0, 1, 2]
    assert [m.name for m in Mode] == ["FULL", "BIAS", "GRAVITY"]


def test_joint_kinds():
    assert [int(k) for k in JointKind] == [0, 1, 2, 3]
    assert [k.axis for k in JointKind] == [0, 1, 2, 2]
    assert [k.prismatic for k in JointKind] == [False, False, False, True]
    assert [k.plane for k in JointKind] == [(1, 2), (2, 0), (0, 1), (0, 1)]
    assert JointKind.RY.unit == (0.0, 1.0, 0.0)
    assert JointKind.PZ.unit == (0.0, 0.0, 1.0)


def test_the_compiled_structure_is_read_only():
    st = article_chain().structure
    assert all(isinstance(k, JointKind) for k in st.kinds)
    for name in ("shift", "sign", "offset", "held", "free", "mass", "first_moment",
                 "inertia", "section_lengths"):
        array = getattr(st, name)
        assert isinstance(array, np.ndarray) and not array.flags.writeable, name
    with pytest.raises(ValueError, match="read-only"):
        st.mass[0] = 1.0
