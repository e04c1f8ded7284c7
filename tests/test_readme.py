"""The README's Python examples run as written."""

import re
from pathlib import Path

README = Path(__file__).resolve().parents[1] / "README.md"


def test_readme_python_blocks_run(monkeypatch, tmp_path, capsys):
    monkeypatch.setenv("EXOLINK_CACHE_DIR", str(tmp_path / "cache"))
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)
    assert len(blocks) >= 3
    for block in blocks:
        exec(compile(block, str(README), "exec"), {})  # our own README, not user input
    assert capsys.readouterr().out.startswith("finished")  # the simulate example ran to its end


def test_readme_commands_are_the_ci_commands():
    text = README.read_text()
    ci = (README.parent / ".ci" / "run").read_text()
    assert "pip install . && exolink paper --out out/paper" in text
    assert 'pip install ".[test]" && python -m pytest -q' in text
    assert 'pip install --quiet ".[test]"' in ci and "python -m pytest -q" in ci
