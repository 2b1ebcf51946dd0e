"""Progress output: a bar on a terminal, plain lines otherwise, nothing when quiet."""

from __future__ import annotations

import io

from orchard.report.progress import ProgressPrinter


class _Tty(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_plain_lines_carry_the_counters_when_not_a_terminal() -> None:
    out = io.StringIO()
    show = ProgressPrinter("trees planned", out)
    show(1, 3, {"moves checked": 5, "OMPL calls": 1})
    show(3, 3, {"moves checked": 12, "OMPL calls": 2})
    lines = out.getvalue().splitlines()
    assert lines[0].startswith("trees planned: 1/3, 5 moves checked, 1 OMPL calls")
    assert lines[-1].startswith("trees planned: 3/3, 12 moves checked, 2 OMPL calls")
    assert "\r" not in out.getvalue()


def test_terminal_gets_one_redrawn_bar() -> None:
    out = _Tty()
    show = ProgressPrinter("trees planned", out)
    for done in range(1, 5):
        show(done, 4, {"moves checked": done})
    text = out.getvalue()
    assert text.count("\r") == 4 and text.endswith("\n")
    assert "[" + "#" * 30 + "] 4/4, 4 moves checked" in text


def test_quiet_prints_nothing() -> None:
    out = _Tty()
    show = ProgressPrinter("trees planned", out, quiet=True)
    show(1, 2, {"moves checked": 1})
    show.note("resumed 1 tree(s)")
    show(2, 2)
    assert out.getvalue() == ""
