"""``exolink equations``: formats, files, and bad arguments."""

from __future__ import annotations

import json

import pytest

from exolink.cli import main


@pytest.fixture(autouse=True)
def _cache_dir(tmp_path, monkeypatch):
    monkeypatch.setenv("EXOLINK_CACHE_DIR", str(tmp_path / "cache"))


@pytest.mark.parametrize("fmt, marker", [
    ("latex", "\\documentclass"), ("markdown", "## "), ("json", '"coordinates"'),
    ("python", "def inverse_dynamics"),
])
def test_formats_to_file(fmt, marker, tmp_path, capsys):
    out = tmp_path / f"eqs.{fmt}"
    assert main(["equations", "--links", "1", "--format", fmt, "--out", str(out)]) == 0
    assert marker in out.read_text()
    err = capsys.readouterr().err
    assert str(out) in err and "deriving" not in err  # no progress bar off a terminal


def test_stdout_and_cache(capsys):
    assert main(["equations", "--links", "1", "--format", "json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["n_links"] == 1 and len(data["M"]) == 3
    assert main(["equations", "--links", "1", "--format", "json", "--no-cache"]) == 0
    assert json.loads(capsys.readouterr().out) == data


@pytest.mark.parametrize("argv", [
    ["equations"],
    ["equations", "--links", "0"],
    ["equations", "--links", "-1"],
    ["equations", "--links", "11"],
    ["equations", "--links", "two"],
    ["equations", "--links", "1e3"],
    ["equations", "--links", "1", "--format", "pdf"],
    ["equations", "--links", "1", "--format", "python; rm -rf /"],
    ["equations", "--links", "1", "--bogus"],
])
def test_bad_arguments_exit_2(argv, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err


def test_bad_output_paths_exit_2(tmp_path, capsys):
    assert main(["equations", "--links", "1", "--out", str(tmp_path)]) == 2
    assert "folder" in capsys.readouterr().err
    missing = tmp_path / "no" / "such" / "eqs.md"
    assert main(["equations", "--links", "1", "--out", str(missing)]) == 2
    assert not missing.parent.exists()
