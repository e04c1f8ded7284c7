"""The walk of the winding-temperature limit in a sweep's ``[sizing]`` (``walk_s``,
``ambient_C``, as ``exolink size --walk`` and ``--ambient``), against `select`.

The catalogue of ``tests/test_sweep_thermal.py`` (the FAULHABER row and illustrative
motors whose winding limit binds): a shorter walk lets lighter motors through, a hotter
ambient stops some, so the rows must follow the walk given, and do so as `select` with
that walk does, design by design.
"""

import dataclasses
import re
from pathlib import Path

import pytest

from exolink.actuators import (
    CATALOGUES,
    duty_cycle,
    read_catalogue,
    read_drives,
    segment_from_controls,
    select,
)
from exolink.actuators.thermal import Walk

from ._cli_helpers import refused_sweep
from ._sizing_helpers import article_design
from .test_sweep_thermal import HOT
from .test_sweep_thermal import SPEC as THERMAL_SPEC

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"

#: test_sweep_thermal's spec with the walk's settings of ``[sizing]`` in ``{walk}``.
SPEC = THERMAL_SPEC.replace('catalogue = "motors.csv"\n', 'catalogue = "motors.csv"\n{walk}\n')
assert "{walk}" in SPEC


def _spec(tmp_path, walk):
    (tmp_path / "motors.csv").write_text(Path(CATALOGUES["datasheets-thermal"]).read_text()
                                         + HOT)
    path = tmp_path / "spec.toml"
    path.write_text(SPEC.format(model=EXAMPLES / "article.toml",
                                drives=EXAMPLES / "sweep_drives.toml",
                                motion=EXAMPLES / "article_motion.toml", walk=walk))
    return path


@pytest.mark.parametrize("setting, walk", [("walk_s = 20.0", Walk(duration=20.0)),
                                           ("ambient_C = 100.0", Walk(ambient=100.0))])
def test_the_walk_of_sizing_is_selects_walk(tmp_path, setting, walk):
    pytest.importorskip("pyarrow")
    from exolink.dynamics import inverse_dynamics
    from exolink.motion.files import load_motion
    from exolink.sweep import read_spec
    from exolink.sweep.evaluate import evaluate_designs
    from exolink.synthesis import synthesize

    spec = read_spec(_spec(tmp_path, setting))
    assert spec.walk == walk
    default = read_spec(_spec(tmp_path, ""))
    assert default.walk == Walk() and default.fingerprint != spec.fingerprint
    frame = evaluate_designs(spec)
    motion = load_motion(EXAMPLES / "article_motion.toml")
    cat = read_catalogue(tmp_path / "motors.csv")
    drives = read_drives(EXAMPLES / "sweep_drives.toml")
    changed = 0
    for design, (_, row) in zip(spec.designs, frame.iterrows(), strict=True):
        chain, f = article_design(design), design["motion.speed_factor"]
        seg = segment_from_controls(synthesize(chain, motion, motion.times(121)))
        qd, qdd = seg.qd * f, seg.qdd * f * f
        cycle = duty_cycle([dataclasses.replace(
            seg, t=seg.t / f, qd=qd, qdd=qdd,
            Q=inverse_dynamics(chain, q=seg.q, qd=qd, qdd=qdd))])
        for c, tr in drives.items():
            first = select(tr, cycle, cat, walk=walk).options[0]
            usual = select(tr, cycle, cat).options[0]
            changed += (first.feasible, first.motor) != (usual.feasible, usual.motor)
            assert row[f"feasible_{c}"] == first.feasible, (design, c, first.failing)
            if first.feasible:
                assert row[f"motor_{c}"] == first.motor, (design, c)
                assert row[f"ratio_{c}"] == pytest.approx(first.ratio, rel=1e-9), (design, c)
    assert changed, "the walk given changes no choice: the test would not see it ignored"


@pytest.mark.parametrize("setting, key", [
    ("walk_s = 0", "sizing.walk_s = 0 must be a number > 0"),
    ("walk_s = -60.0", "sizing.walk_s = -60.0 must be a number > 0"),
    ('walk_s = "1 h"', "sizing.walk_s = '1 h' must be a number > 0"),
    ("walk_s = inf", "sizing.walk_s = inf must be a number > 0"),
    ("ambient_C = nan", "sizing.ambient_C = nan must be a finite number"),
    ('ambient_C = "hot"', "sizing.ambient_C = 'hot' must be a finite number"),
])
def test_a_bad_walk_is_one_line_exit_2_nothing_written(tmp_path, capsys, setting, key):
    path = _spec(tmp_path, setting)
    err = refused_sweep(path, tmp_path / "out", capsys)
    assert re.match(rf"exolink: error: {re.escape(str(path))}: {re.escape(key)}", err), err
