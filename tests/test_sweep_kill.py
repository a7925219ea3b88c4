"""A sweep killed with SIGKILL at a random moment, then resumed, loses no finished
case and redoes none (a real subprocess, a real kill)."""

from __future__ import annotations

import hashlib
import json
import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import yaml

SWEEP = {
    "name": "killed",
    "mode": "bound",
    "grid": {"samples": 11},
    "solver": {"starts": 1, "build": "sx", "feasibility_tol": 1.0e-2},
    "output": {"plots": False},
    "sweep": {"axes": {"speed": [0.4, 0.5, 0.6, 0.7, 0.8, 0.9]}, "continuation": False},
}


def finished(folder: Path) -> dict[str, str]:
    """Case id → hash of its result.json, for every case folder complete on disk."""
    out = {}
    for case in sorted((folder / "cases").glob("*")):
        result = case / "result.json"
        if not case.name.startswith(".") and result.is_file():
            out[case.name] = hashlib.sha256(result.read_bytes()).hexdigest()
    return out


def sweep_command(config: Path, out: Path, *extra: str) -> list[str]:
    code = "import sys; from armswing.sweep_cli import main; sys.exit(main(sys.argv[1:]))"
    return [sys.executable, "-c", code, str(config), "--out", str(out), "--workers", "1", *extra]


def test_sigkill_mid_sweep_then_resume(tmp_path):
    config = tmp_path / "sweep.yaml"
    config.write_text(yaml.safe_dump(SWEEP))
    out = tmp_path / "out"
    proc = subprocess.Popen(
        sweep_command(config, out),
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,  # its own process group: the kill takes its workers too
    )
    wanted = random.Random(os.getpid()).randint(1, 3)
    deadline = time.monotonic() + 240
    while time.monotonic() < deadline and len(finished(out)) < wanted and proc.poll() is None:
        time.sleep(0.05)
    time.sleep(random.Random(wanted).uniform(0.0, 0.5))  # somewhere inside the next case
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    before = finished(out)
    assert 1 <= len(before) < 6, "the kill came too late to test anything"

    done = subprocess.run(sweep_command(config, out, "--resume"), capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    after = finished(out)
    assert len(after) == 6
    for case_id, digest in before.items():
        assert after[case_id] == digest, f"{case_id} was redone or changed"
    summary = json.loads((out / "summary.json").read_text())
    assert summary["counts"]["succeeded"] == 6
    assert not [p for p in (out / "cases").iterdir() if p.name.startswith(".")]
