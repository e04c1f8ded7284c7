"""The README's Python examples run as written; its commands are those CI and the CLI run."""

import re
import shlex
import tomllib
from pathlib import Path

from exolink.cli import build_parser, main

README = Path(__file__).resolve().parents[1] / "README.md"


def test_readme_python_blocks_run(monkeypatch, tmp_path, capsys):
    monkeypatch.setenv("EXOLINK_CACHE_DIR", str(tmp_path / "cache"))
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)
    assert len(blocks) >= 3
    for block in blocks:
        exec(compile(block, str(README), "exec"), {})  # our own README, not user input
    assert capsys.readouterr().out.startswith("finished")  # the simulate example ran to its end


def _commands(section: str) -> list[list[str]]:
    """The indented shell commands of one README section, each split into its words."""
    body = README.read_text().split(f"\n## {section}\n", 1)[1].split("\n## ", 1)[0]
    return [shlex.split(line) for line in body.splitlines() if line.startswith("    ")]


def _steps(words: list[str]) -> list[list[str]]:
    """``a && b`` as ``[a, b]``."""
    steps: list[list[str]] = [[]]
    for word in words:
        if word == "&&":
            steps.append([])
        else:
            steps[-1].append(word)
    return steps


def test_readme_commands_are_the_ci_commands():
    """CI runs the README's test command word for word (pip with --quiet); the paper
    command is a valid invocation of the real parser; the quick loop is the same test
    command restricted by the registered ``slow`` marker."""
    paper, tests = _commands("Two commands")
    ci = [shlex.split(line) for line in (README.parent / ".ci" / "run").read_text().splitlines()
          if line.startswith("python ")]
    install, *checks, run = _steps(tests)
    assert install[:2] == ["pip", "install"] and run[:3] == ["python", "-m", "pytest"]
    assert ["python", "-m", "mypy", "src/exolink"] in checks
    assert ["python", "-m", "ruff", "check", "src", "tests"] in checks
    assert ci == [["python", "-m", "pip", "install", "--quiet", *install[2:]], *checks, run]

    install, command = _steps(paper)
    assert install == ["pip", "install", "."] and command[0] == "exolink"
    args = build_parser().parse_args(command[1:])
    assert (args.command, str(args.out)) == ("paper", "out/paper")

    (quick,) = _commands("How it is verified")
    assert quick == [*run, "-m", "not slow"]
    config = tomllib.loads((README.parent / "pyproject.toml").read_text())
    markers = config["tool"]["pytest"]["ini_options"]["markers"]
    assert any(m.startswith("slow:") for m in markers)


def test_readme_lists_the_files_exolink_paper_writes(tmp_path, capsys):
    table = README.read_text().split("## What you get from `exolink paper`\n", 1)[1]
    listed = set(re.findall(r"^\| `([^`]+)` \|", table.split("\n## ", 1)[0], flags=re.M))
    assert main(["paper", "--out", str(tmp_path), "--samples", "41"]) == 0
    assert {p.name for p in tmp_path.iterdir()} == listed
