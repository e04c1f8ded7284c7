"""Every compiled function of exolink states its fast-math flags.

A numba function whose ``fastmath`` is left unset inherits the flags of the first
kernel that compiles it in a process, and that overload serves every later caller and
goes to the disk cache: after the forward lanes kernel (fused multiply-adds) had
compiled first, one state's inverse dynamics differed from the batch's by an ulp
(`exolink.compiled.packing`). The order-dependent failure itself takes a cold cache
and two kernels' compile times to show, so this test checks the cause: the flag.
"""

import importlib
import pkgutil

import pytest

numba = pytest.importorskip("numba")

import exolink.compiled  # noqa: E402

MODULES = [f"exolink.compiled.{m.name}" for m in pkgutil.iter_modules(exolink.compiled.__path__)]
MODULES += ["exolink.actuators.batched", "exolink.actuators.ratio_limits",
            "exolink.actuators.thermal_kernel"]


def _dispatchers():
    from numba.core.registry import CPUDispatcher

    for name in MODULES:
        module = importlib.import_module(name)
        for attr, value in vars(module).items():
            if isinstance(value, CPUDispatcher) and value.__module__ == name:
                yield f"{name}.{attr}", value


def test_there_are_compiled_functions_to_check():
    names = [n for n, _ in _dispatchers()]
    assert "exolink.compiled.kernels.rnea_kernel" in names
    assert "exolink.compiled.aba_lanes.aba_lanes_kernel" in names
    assert len(names) > 30


def test_every_compiled_function_states_its_fastmath_flags():
    unset = [n for n, d in _dispatchers() if "fastmath" not in d.targetoptions]
    assert unset == []
