"""What the command-line tests share: a sweep refused with one line."""

from __future__ import annotations

from pathlib import Path

from exolink.cli import main


def refused_sweep(spec: Path, out: Path, capsys) -> str:
    """``exolink sweep SPEC --out OUT`` refused: exit code 2, one line on stderr, nothing
    written to ``out``; that line (stripped)."""
    assert main(["sweep", str(spec), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err, err
    assert not out.exists()
    return err
