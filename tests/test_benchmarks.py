"""``benchmarks/run.py --quick`` runs to the end: a smoke test, no thresholds (issue 18)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.slow
def test_the_quick_benchmark_runs_and_writes_every_section(tmp_path):
    out = tmp_path / "results.json"
    subprocess.run([sys.executable, str(ROOT / "benchmarks" / "run.py"), "--quick", "--out",
                    str(out)], check=True, capture_output=True, text=True, cwd=tmp_path)
    results = json.loads(out.read_text())
    for key in ("article_inverse_dynamics", "links_inverse_dynamics", "article_mass_matrix",
                "single_state_inverse_dynamics", "threads_inverse_dynamics",
                "loads_inverse_dynamics", "simulation"):
        assert key in results, key
    assert results["threads_inverse_dynamics"]["identical"] in (True, False)
    for figures in [results["article_inverse_dynamics"],
                    *results["links_inverse_dynamics"]["per_n"]]:  # timed both ways
        assert figures["warm"].keys() == {"exolink_us", "rneaInParallel_us", "rnea_loop_us"}
