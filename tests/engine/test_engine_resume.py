"""An interrupted ``orchard plan`` resumes from its finished trees, to the same bytes."""

from __future__ import annotations

import contextlib
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

from engine_reference import FLEET, ROBOT, WORLD, Reference

from orchard.digest import file_sha256
from orchard.plan.planfile import plan_json
from orchard.plan.tasks import tree_tasks

PLAN = [sys.executable, "-m", "orchard.cli", "plan", WORLD, "--robot", ROBOT]
PLAN += ["--fleet", str(FLEET), "--workers", "1"]
POLL_S, AGAIN_S, LIMIT_S = 0.02, 1.0, 120.0


def _stored(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.glob("t*.json")) if folder.is_dir() else []


def test_interrupt_then_resume_gives_the_same_plan(reference: Reference, tmp_path: Path) -> None:
    total = len(tree_tasks(reference.world, reference.robot, reference.params))
    out = tmp_path / "out"
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    proc = subprocess.Popen(
        [*PLAN, "--out", str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env
    )
    deadline = time.monotonic() + LIMIT_S
    while not _stored(out / ".trees") and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(POLL_S)
    # a SIGINT that lands inside an FCL callback is swallowed ("Exception ignored"):
    # press Ctrl-C again, as a user would, until the run stops
    while proc.poll() is None and time.monotonic() < deadline:
        proc.send_signal(signal.SIGINT)
        with contextlib.suppress(subprocess.TimeoutExpired):
            proc.wait(timeout=AGAIN_S)
    _, err = proc.communicate(timeout=LIMIT_S)
    kept = _stored(out / ".trees")
    assert proc.returncode == 130, err.decode()
    assert not (out / "plan.json").exists()
    assert 0 < len(kept) < total

    done = subprocess.run(
        [*PLAN, "--out", str(out), "--resume"], capture_output=True, env=env, timeout=LIMIT_S
    )
    assert done.returncode == 0, done.stderr.decode()
    found = re.search(r"resumed (\d+) tree\(s\)", done.stderr.decode() + done.stdout.decode())
    assert found is not None and int(found.group(1)) == len(kept)
    digest = file_sha256(out / "obstacles.ply")  # the written plan records it
    want = plan_json(reference.plan, obstacles_sha256=digest)
    assert (out / "plan.json").read_text(encoding="utf-8") == want
