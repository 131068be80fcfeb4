"""Key scripts: parsing, timing of press/release events, and one-line errors."""

from __future__ import annotations

import math
import os
import signal
from collections.abc import Iterable
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from surfwalk.errors import ScriptError
from surfwalk.motion.script import MAX_SCRIPT_BYTES, ScriptEvent, load_script, parse_script


def test_sequence_of_keys_gives_events_at_cumulative_times() -> None:
    s = parse_script("w 3s, a 0.5s, w 2s, d 1s")
    assert s.duration == pytest.approx(6.5)
    assert list(s.events) == [
        ScriptEvent(0.0, "press", "forward"),
        ScriptEvent(3.0, "release", "forward"),
        ScriptEvent(3.0, "press", "left"),
        ScriptEvent(3.5, "release", "left"),
        ScriptEvent(3.5, "press", "forward"),
        ScriptEvent(5.5, "release", "forward"),
        ScriptEvent(5.5, "press", "right"),
        ScriptEvent(6.5, "release", "right"),
    ]


def test_units_pause_and_simultaneous_keys() -> None:
    s = parse_script("wait 250ms, w+a 2, - 0.75 s, S 1S")
    assert s.duration == pytest.approx(0.25 + 2.0 + 0.75 + 1.0)
    assert list(s.events) == [
        ScriptEvent(0.25, "press", "forward"),
        ScriptEvent(0.25, "press", "left"),
        ScriptEvent(2.25, "release", "forward"),
        ScriptEvent(2.25, "release", "left"),
        ScriptEvent(3.0, "press", "back"),
        ScriptEvent(4.0, "release", "back"),
    ]


def test_key_held_across_items_stays_held() -> None:
    s = parse_script("w 2s, w+a 1s, forward 1s")
    assert list(s.events) == [
        ScriptEvent(0.0, "press", "forward"),
        ScriptEvent(2.0, "press", "left"),
        ScriptEvent(3.0, "release", "left"),
        ScriptEvent(4.0, "release", "forward"),
    ]


def test_many_short_items_sum_exactly() -> None:
    s = parse_script(", ".join(["w 0.1s", "d 0.1s"] * 5))
    assert s.duration == 1.0
    assert s.events[-1].t == 1.0


def test_file_with_comments_and_newlines(tmp_path: Path) -> None:
    f = tmp_path / "tour.txt"
    f.write_text("# a tour\nw 1s   # go\n\na 500ms, d 0.5s\n", encoding="utf-8")
    s = load_script(f"@{f}")
    assert s.duration == pytest.approx(2.0)
    assert [e.action for e in s.events if e.kind == "press"] == ["forward", "left", "right"]
    # Without '@' the argument is the script text itself, not a path.
    with pytest.raises(ScriptError):
        load_script(str(f))


@pytest.mark.parametrize(
    ("text", "words"),
    [
        ("w 1s, x 2s", ["item 2", "'x'", "unknown key"]),
        ("w -1s", ["item 1", "> 0"]),
        ("w 0s", ["> 0"]),
        ("w", ["missing duration"]),
        ("w nan", ["finite"]),
        ("w inf s", ["finite"]),
        ("w 3 parsecs", ["expected KEYS DURATION"]),
        ("w 3q", ["bad duration"]),
        ("", ["empty"]),
        (" , # nothing\n", ["empty"]),
        ("w+q 1s", ["unknown key 'q'"]),
    ],
)
def test_bad_scripts_give_one_line_errors(text: str, words: list[str]) -> None:
    with pytest.raises(ScriptError) as info:
        parse_script(text)
    msg = str(info.value)
    assert "\n" not in msg
    assert msg.startswith("--script")
    for w in words:
        assert w in msg


def test_error_in_file_names_file_and_line(tmp_path: Path) -> None:
    f = tmp_path / "bad.txt"
    f.write_text("w 1s\n# fine\nd 1s, z 2s\n", encoding="utf-8")
    with pytest.raises(ScriptError) as info:
        load_script(f"@{f}")
    msg = str(info.value)
    assert str(f) in msg and "item 3" in msg and "line 3" in msg and "'z'" in msg


def test_unreadable_file(tmp_path: Path) -> None:
    with pytest.raises(ScriptError, match="cannot read"):
        load_script(f"@{tmp_path / 'missing.txt'}")
    with pytest.raises(ScriptError, match="cannot read"):
        load_script(f"@{tmp_path}")  # a directory
    binary = tmp_path / "bin.txt"
    binary.write_bytes(b"\xff\xfe\x00w")
    with pytest.raises(ScriptError, match="cannot read"):
        load_script(f"@{binary}")
    with pytest.raises(ScriptError, match="file name"):
        load_script("@")


# -- bounded work for every script (issue 9, item 6) ---------------------------------------------


def test_parsing_sums_each_duration_a_bounded_number_of_times(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """Linear, not quadratic: math.fsum of every prefix summed n^2 / 2 floats for n items."""
    real_fsum = math.fsum
    summed = [0]

    def counting_fsum(values: Iterable[float]) -> float:
        values = list(values)
        summed[0] += len(values)
        return real_fsum(values)

    monkeypatch.setattr(math, "fsum", counting_fsum)
    n = 4000
    s = parse_script(", ".join(["w 0.1s", "d 0.3s", "wait 7ms"] * (n // 3)))
    assert len(s.items) == n - n % 3
    assert summed[0] <= 4 * n  # the old parser: about n^2 / 2 = 8,000,000


@given(st.lists(st.floats(1e-3, 1e3), min_size=1, max_size=60))
@settings(max_examples=200, deadline=None)
def test_event_times_are_the_exactly_rounded_sums_of_the_durations(durations: list[float]) -> None:
    s = parse_script(", ".join(f"{'wd'[k % 2]} {d!r}s" for k, d in enumerate(durations)))
    presses = [e.t for e in s.events if e.kind == "press"]
    assert presses == [math.fsum(durations[:k]) for k in range(len(durations))]
    assert s.duration == s.events[-1].t == math.fsum(durations)


@pytest.mark.parametrize(
    ("text", "words"),
    [
        ("w 1e12s", ["item 1", "at most 86400 s"]),
        ("w 86400.5", ["at most 86400 s"]),
        ("w 90000000ms", ["at most 86400 s"]),
        ("w 50000s, a 50000s", ["lasts 100000 s", "maximum 86400 s"]),
    ],
)
def test_durations_past_one_day_are_refused(text: str, words: list[str]) -> None:
    with pytest.raises(ScriptError) as info:
        parse_script(text)
    for w in words:
        assert w in str(info.value)


def test_a_day_long_script_is_fine() -> None:
    assert parse_script("w 43200s, wait 43200s").duration == 86400.0


def _give_up_after(seconds: int) -> None:
    def interrupt(signum: int, frame: object) -> None:
        raise TimeoutError("blocked")

    signal.signal(signal.SIGALRM, interrupt)
    signal.alarm(seconds)


def test_a_fifo_is_refused_without_waiting_for_a_writer(tmp_path: Path) -> None:
    fifo = tmp_path / "keys"
    os.mkfifo(fifo)
    _give_up_after(5)  # the old reader blocked here forever
    try:
        with pytest.raises(ScriptError, match="not a regular file"):
            load_script(f"@{fifo}")
    finally:
        signal.alarm(0)


@pytest.mark.parametrize("device", ["/dev/zero", "/dev/null"])
def test_devices_are_refused(device: str) -> None:
    with pytest.raises(ScriptError, match=f"--script {device}: .*not a regular file"):
        load_script(f"@{device}")


def test_a_file_past_the_size_limit_is_refused_before_reading(tmp_path: Path) -> None:
    big = tmp_path / "big.txt"
    with big.open("wb") as f:
        f.truncate(MAX_SCRIPT_BYTES + 1)  # sparse: nothing to read, and it is not read
    with pytest.raises(ScriptError, match=f"{MAX_SCRIPT_BYTES + 1:,} bytes, more than"):
        load_script(f"@{big}")
