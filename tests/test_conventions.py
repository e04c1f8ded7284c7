"""``docs/conventions.md`` is the binding conventions file, kept in step with its source."""

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SHARED = ROOT.parent / "shared" / "MODEL.md"


@pytest.mark.skipif(not SHARED.is_file(), reason="no shared folder beside the checkout")
def test_conventions_file_is_the_shared_model_file():
    assert (ROOT / "docs" / "conventions.md").read_text(encoding="utf-8") == SHARED.read_text(
        encoding="utf-8")

