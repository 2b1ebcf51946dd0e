"""Pool workers never outlive the parent, and Ctrl-C while they start is one line."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
HERE = Path(__file__).resolve().parent
DEADLINE_S = 120.0


def _alive(pid: int) -> bool:
    """Running (a zombie waiting for its reaper counts as gone)."""
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (FileNotFoundError, ProcessLookupError):
        return False
    return state != "Z"


def _children(pid: int) -> list[int]:
    kids = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid:
            kids.append(int(stat.parent.name))
    return kids


def _run_script(script: str, *args: str) -> subprocess.CompletedProcess[str]:
    """``python -c script args...`` with orchard and this folder's toy modules importable."""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), str(HERE)])}
    return subprocess.run(
        [sys.executable, "-c", script, *args],
        env=env,
        capture_output=True,
        text=True,
        timeout=DEADLINE_S,
    )


def _wait(condition: object, what: str) -> None:
    deadline = time.monotonic() + DEADLINE_S
    while not condition():  # type: ignore[operator]
        assert time.monotonic() < deadline, what
        time.sleep(0.05)


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc (Linux)")
def test_workers_exit_when_the_parent_is_killed(tmp_path: Path) -> None:
    script = (
        "import sys\n"
        "from orchard.engine.local import LocalEngine\n"
        "from pool_toys import note_pid_then_sleep\n"
        f"for _ in LocalEngine(2)(note_pid_then_sleep, [{str(tmp_path)!r}] * 2):\n"
        "    pass\n"
    )
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), str(HERE)])}
    parent = subprocess.Popen([sys.executable, "-c", script], env=env)
    try:
        _wait(lambda: len(list(tmp_path.glob("*.pid"))) == 2, "workers did not start")
        workers = [int(p.stem) for p in tmp_path.glob("*.pid")]
        helpers = [pid for pid in _children(parent.pid) if pid not in workers]
        assert all(_alive(pid) for pid in workers)
        parent.send_signal(signal.SIGKILL)
        parent.wait()
        _wait(lambda: not any(_alive(pid) for pid in workers), "workers outlived the parent")
        _wait(lambda: not any(_alive(pid) for pid in helpers), "helpers outlived the parent")
    finally:
        if parent.poll() is None:
            parent.kill()
        for p in tmp_path.glob("*.pid"):
            if _alive(int(p.stem)):
                os.kill(int(p.stem), signal.SIGKILL)


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc (Linux)")
def test_ctrl_c_while_workers_start_is_one_line(tmp_path: Path) -> None:
    """Ctrl-C reaches the whole process group (as from a terminal) the moment the first
    pool worker exists, i.e. while the workers are still importing."""
    out = tmp_path / "out"
    argv = [sys.executable, "-m", "orchard.cli", "plan", "demo", "--workers", "2"]
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.Popen(
        [*argv, "--out", str(out), "--quiet"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        env=env,
        start_new_session=True,
    )
    try:
        _wait(lambda: bool(_children(proc.pid)) or proc.poll() is not None, "no workers")
        assert proc.poll() is None, "the run ended before its workers started"
        os.killpg(proc.pid, signal.SIGINT)
        _, err = proc.communicate(timeout=DEADLINE_S)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    assert proc.returncode == 130, err.decode()
    assert err.decode().splitlines() == ["orchard: interrupted"]
    assert not (out / "plan.json").exists()


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="Linux has a fork server")
def test_workers_come_from_a_fork_server_that_imported_the_function(tmp_path: Path) -> None:
    """The pool's workers are children of the fork server, which imported the mapped
    function's module before forking them (so no worker imports it itself)."""
    script = (
        "import os\n"
        "from orchard.engine.local import LocalEngine\n"
        "from pool_toys import where_imported\n"
        "if __name__ == '__main__':\n"
        "    for _, (by, parent, me) in LocalEngine(2)(where_imported, [0] * 4):\n"
        "        print(by == parent, by != me, parent != os.getpid())\n"
    )
    done = _run_script(script)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["True"] * 12


def _ignores_sigint(pid: int) -> bool:
    """SIGINT is in the process's ignored set (/proc/PID/status, SigIgn)."""
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("SigIgn:"):
            return bool(int(line.split()[1], 16) & (1 << (signal.SIGINT - 1)))
    return False


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="Linux has a fork server")
def test_the_fork_server_ignores_ctrl_c_while_it_imports_the_task_module(
    tmp_path: Path,
) -> None:
    """Started early (``start_fork_server``, as ``LocalEngine.prepare`` does), the fork
    server ignores SIGINT before it imports the mapped function's module, so a Ctrl-C
    then neither kills it nor prints its traceback; the pool made afterwards works."""
    script = (
        "import sys\n"
        "from orchard.engine.local import LocalEngine, start_fork_server\n"
        "if __name__ == '__main__':\n"
        "    start_fork_server('slow_pool_toys')\n"
        "    print('started', flush=True)\n"
        "    sys.stdin.readline()\n"
        "    from slow_pool_toys import own_pid\n"
        "    pids = [pid for _, pid in LocalEngine(2)(own_pid, [0, 1, 2, 3])]\n"
        "    print(len(pids), flush=True)\n"
    )
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), str(HERE)])}
    parent = subprocess.Popen(
        [sys.executable, "-c", script],
        env=env,
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        assert parent.stdout is not None and parent.stdin is not None
        assert parent.stdout.readline().strip() == "started"
        started = time.monotonic()

        def server() -> int | None:  # the child running multiprocessing's fork server
            kids = [pid for pid in _children(parent.pid) if _alive(pid)]
            found = [p for p in kids if "forkserver" in Path(f"/proc/{p}/cmdline").read_text()]
            return found[0] if found else None

        _wait(lambda: server() is not None and _ignores_sigint(server()), "no quiet server")
        assert time.monotonic() - started < 1.5, "SIGINT ignored only after the slow import"
        pid = server()
        assert pid is not None
        os.kill(pid, signal.SIGINT)
        out, err = parent.communicate("go\n", timeout=DEADLINE_S)
    finally:
        if parent.poll() is None:
            parent.kill()
    assert parent.returncode == 0, err
    assert out.split()[-1] == "4"
    assert "KeyboardInterrupt" not in err


def test_the_quiet_module_leaves_other_processes_alone() -> None:
    """Imported anywhere but in the fork server's preload, it changes nothing."""
    script = (
        "import signal\n"
        "import orchard._fork_quiet\n"
        "print(signal.getsignal(signal.SIGINT) is signal.default_int_handler)\n"
    )
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    done = subprocess.run(
        [sys.executable, "-c", script], env=env, capture_output=True, text=True, timeout=60
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["True"]


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc (Linux)")
def test_the_pool_has_every_task_on_the_call_and_closing_ends_its_workers(
    tmp_path: Path,
) -> None:
    """``LocalEngine(2)(fn, tasks)`` hands the tasks out before it is read (the workers
    start them while the caller does other work, as the validator does); closing it
    unread ends the workers (their tasks would sleep for 10 minutes)."""
    script = (
        "import sys, time\n"
        "from pathlib import Path\n"
        "from orchard.engine.local import LocalEngine\n"
        "from pool_toys import note_pid_then_sleep\n"
        "if __name__ == '__main__':\n"
        "    folder = sys.argv[1]\n"
        "    running = LocalEngine(2)(note_pid_then_sleep, [folder] * 2)\n"
        "    assert running.handed_out\n"
        "    while len(list(Path(folder).glob('*.pid'))) < 2:\n"
        "        time.sleep(0.05)\n"
        "    running.close()\n"
        "    print('closed')\n"
    )
    done = _run_script(script, str(tmp_path))
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["closed"]
    pids = [int(p.stem) for p in tmp_path.glob("*.pid")]
    assert len(pids) == 2
    _wait(lambda: not any(_alive(pid) for pid in pids), "workers still running after close")
