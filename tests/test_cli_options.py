"""Options shared by several subcommands are defined once (`exolink.cli.common`)."""

from __future__ import annotations

import argparse

import pytest

from exolink.cli import build_parser, main
from exolink.cli.common import add_axial_inertia, non_negative

AXIAL = ["paper", "synthesize", "export", "validate", "simulate"]


def _subparser(name: str) -> argparse.ArgumentParser:
    sub = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    return sub.choices[name]


def _option(parser: argparse.ArgumentParser, flag: str) -> argparse.Action:
    (action,) = [a for a in parser._actions if flag in a.option_strings]
    return action


@pytest.mark.parametrize("command", AXIAL)
def test_axial_inertia_is_the_one_shared_option(command):
    reference = argparse.ArgumentParser()
    add_axial_inertia(reference)
    want = _option(reference, "--axial-inertia")
    got = _option(_subparser(command), "--axial-inertia")
    assert got.type is non_negative and got.default == 0.0 and got.metavar == "J"
    assert (got.type, got.default, got.metavar, got.help) == (
        want.type, want.default, want.metavar, want.help)
    assert "[kg*m^2]" in got.help and "default 0" in got.help


@pytest.mark.parametrize("command", ["synthesize", "export", "validate"])
def test_negative_axial_inertia_exits_2_naming_the_flag(tmp_path, capsys, command):
    model = tmp_path / "m.toml"
    model.write_text("")
    extra = {"synthesize": ["--motion", str(model), "--out", str(tmp_path / "o")],
             "export": ["--format", "urdf", "--out", str(tmp_path / "x.urdf")]}.get(command, [])
    assert main([command, "--model", str(model), *extra, "--axial-inertia", "-1"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--axial-inertia" in err and "finite number >= 0" in err


@pytest.mark.parametrize("command", ["export", "validate", "simulate"])
def test_unreadable_model_file_exits_2_naming_it(tmp_path, capsys, command):
    """A folder given as the model file: ``Chain.from_toml``'s one-line error, exit 2."""
    extra = {"export": ["--format", "urdf", "--out", str(tmp_path / "x.urdf")],
             "simulate": ["--t-end", "1", "--out", str(tmp_path / "o")]}.get(command, [])
    folder = tmp_path / "model.toml"
    folder.mkdir()
    assert main([command, "--model", str(folder), *extra]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and str(folder) in err and "cannot read" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["model.toml"]
