"""``docs/conventions.md`` is the binding conventions file, kept in step with its source."""

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SHARED = ROOT.parent / "shared" / "MODEL.md"


@pytest.mark.skipif(not SHARED.is_file(), reason="no shared folder beside the checkout")
def test_conventions_file_is_the_shared_model_file():
    assert (ROOT / "docs" / "conventions.md").read_text(encoding="utf-8") == SHARED.read_text(
        encoding="utf-8")


def test_no_source_file_points_outside_the_repository():
    # The conventions travel with the code: docstrings and comments name
    # docs/conventions.md, not the shared MODEL.md that lies outside the checkout.
    # The package's own files only (a build's egg-info copies the README, which may
    # name the shared file's origin).
    src = ROOT / "src" / "exolink"
    files = [p for p in sorted(src.rglob("*")) if p.is_file() and "__pycache__" not in p.parts]
    assert any(p.name == "dynamics.py" for p in files)  # the walk reaches the package
    mentions = [f"{p.relative_to(ROOT)}:{n}" for p in files
                for n, line in enumerate(p.read_bytes().decode("utf-8", "replace").splitlines(), 1)
                if "MODEL.md" in line]
    assert not mentions, "these lines mention MODEL.md (use docs/conventions.md): " + ", ".join(
        mentions)
