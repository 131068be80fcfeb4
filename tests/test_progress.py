"""Progress bars (tqdm): silent unless on a terminal or asked; one line per 10 % in a log."""

from __future__ import annotations

import io
import re

from surfwalk.progress import Progress, stage


class Tty(io.StringIO):
    def isatty(self) -> bool:
        return True


def _run(p: Progress, total: int = 1000) -> None:
    with p:
        for i in range(1, total + 1):
            p(i, total)


def test_silent_when_not_a_terminal_or_disabled() -> None:
    buf = io.StringIO()
    _run(Progress("driving", stream=buf))
    assert buf.getvalue() == ""
    tty = Tty()  # --quiet on a terminal
    _run(Progress("driving", stream=tty, enabled=False))
    assert tty.getvalue() == ""
    with stage("loading", stream=io.StringIO()) as s:
        assert s is None


def test_asked_for_in_a_log_a_line_every_ten_percent() -> None:
    buf = io.StringIO()
    _run(Progress("driving", stream=buf, enabled=True))
    lines = buf.getvalue().splitlines()
    pcts = [int(re.match(r"driving:\s+(\d+)%", line).group(1)) for line in lines]  # type: ignore[union-attr]
    assert pcts == list(range(0, 101, 10)), lines
    assert "\r" not in buf.getvalue()
    assert lines[-1].startswith("driving: 100%") and "1000/1000" in lines[-1]
    assert "frame/s" in lines[-1]  # the rate, tqdm's


def test_on_a_terminal_redrawn_in_place_with_rate_and_eta() -> None:
    tty = Tty()
    _run(Progress("rendering", stream=tty, unit="frame"))
    text = tty.getvalue()
    assert text.startswith("\rrendering:   0%")
    assert text.endswith("\n") and text.count("\n") == 1
    last = text.rstrip("\n").split("\r")[-1]
    assert re.match(r"rendering: 100%\|.*\| 1000/1000 \[\d\d:\d\d<\d\d:\d\d, .*frame/s\]", last), (
        last
    )


def test_short_runs_show_nothing() -> None:
    tty = Tty()
    _run(Progress("driving", stream=tty), total=10)
    assert tty.getvalue() == ""
    with stage("loading a small mesh", stream=tty, min_seconds=3600.0):
        pass  # done long before the hour: nothing to say
    assert tty.getvalue() == ""


def test_stage_shows_the_label_and_when_it_is_done() -> None:
    tty = Tty()
    with stage("loading mesh.ply", stream=tty, min_seconds=0.0):
        pass
    last = tty.getvalue().rstrip("\n").split("\r")[-1]
    assert re.fullmatch(r"loading mesh\.ply: \d\d:\d\d, done", last), last
