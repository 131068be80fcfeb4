"""Atomic outputs: the previous file survives every failure, links are never followed.

Each failure is reproduced for real where that is cheap: a 64 KiB tmpfs for a full disk (we run
as root in CI; mounting needs it), a child process without root's override for a permission error, a
SIGINT sent to a child that is writing for Ctrl-C.
"""

from __future__ import annotations

import errno
import os
import signal
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from surfwalk.errors import OutputError
from surfwalk.outputs import (
    AtomicStream,
    atomic_open,
    atomic_path,
    atomic_write,
    check_output,
    partial_path,
)

SRC = str(Path(__file__).resolve().parents[1] / "src")


def _only(folder: Path) -> list[str]:
    """Everything in ``folder`` (hidden temporary files included)."""
    return sorted(p.name for p in folder.iterdir())


def test_writes_the_new_content_and_leaves_no_temporary_file(tmp_path: Path) -> None:
    out = tmp_path / "trajectory.csv"
    out.write_text("old\n")
    with atomic_open(out) as f:
        f.write("new\n")
        assert out.read_text() == "old\n"  # not replaced until the block ends
    assert out.read_text() == "new\n"
    assert _only(tmp_path) == ["trajectory.csv"]


def test_the_new_file_gets_the_permissions_of_any_new_file(tmp_path: Path) -> None:
    old = os.umask(0o027)
    try:
        atomic_write(tmp_path / "a.txt", lambda p: p.write_text("x"))
        plain = tmp_path / "plain.txt"
        plain.write_text("x")
    finally:
        os.umask(old)
    assert (tmp_path / "a.txt").stat().st_mode & 0o777 == plain.stat().st_mode & 0o777 == 0o640


def test_writers_that_choose_the_format_by_suffix_still_work(tmp_path: Path) -> None:
    image = Image.new("RGB", (4, 3), (10, 20, 30))
    atomic_write(tmp_path / "shot.png", image.save)
    with Image.open(tmp_path / "shot.png") as back:
        assert back.format == "PNG" and back.size == (4, 3)
    with atomic_path(tmp_path / "crowd.npz") as tmp:
        np.savez(tmp, x=np.arange(3))  # numpy would append ".npz" to a name without it
    assert np.load(tmp_path / "crowd.npz")["x"].tolist() == [0, 1, 2]
    assert _only(tmp_path) == ["crowd.npz", "shot.png"]


def test_a_symlink_at_the_output_name_is_refused_and_its_target_untouched(tmp_path: Path) -> None:
    outside = tmp_path / "outside.txt"
    outside.write_text("precious\n")
    out_dir = tmp_path / "out"
    out_dir.mkdir()
    link = out_dir / "trajectory.csv"
    link.symlink_to(outside)
    with pytest.raises(OutputError, match=r"trajectory\.csv: is a symbolic link"):
        atomic_write(link, lambda p: p.write_text("overwritten\n"))
    assert outside.read_text() == "precious\n"
    assert link.is_symlink() and os.readlink(link) == str(outside)
    assert _only(out_dir) == ["trajectory.csv"]


def test_a_dangling_symlink_is_refused_too(tmp_path: Path) -> None:
    link = tmp_path / "t.png"
    link.symlink_to(tmp_path / "would-be-created")
    with pytest.raises(OutputError, match="symbolic link"):
        atomic_write(link, lambda p: p.write_text("x"))
    assert not (tmp_path / "would-be-created").exists()


def test_a_symlink_that_appears_while_writing_is_not_written_through(tmp_path: Path) -> None:
    outside = tmp_path / "outside.txt"
    outside.write_text("precious\n")
    out = tmp_path / "t.csv"

    def write_then_plant_link(p: Path) -> None:
        p.write_text("new\n")
        out.symlink_to(outside)

    with pytest.raises(OutputError, match="symbolic link"):
        atomic_write(out, write_then_plant_link)
    assert outside.read_text() == "precious\n"
    assert _only(tmp_path) == ["outside.txt", "t.csv"]


def test_a_directory_at_the_output_name_is_one_clear_error(tmp_path: Path) -> None:
    (tmp_path / "trajectory.png").mkdir()
    (tmp_path / "trajectory.png" / "inside").write_text("kept")
    with pytest.raises(OutputError, match=r"trajectory\.png: is a directory$"):
        atomic_write(tmp_path / "trajectory.png", lambda p: p.write_text("x"))
    assert (tmp_path / "trajectory.png" / "inside").read_text() == "kept"
    assert _only(tmp_path) == ["trajectory.png"]


def test_a_missing_folder_is_named(tmp_path: Path) -> None:
    with pytest.raises(OutputError, match=r"--record .*: no such directory"):
        check_output(tmp_path / "nope" / "r.jsonl", label="--record")


def test_a_full_disk_is_one_clear_error_and_the_previous_file_survives(
    tiny_disk: Callable[[Path], Path], tmp_path: Path
) -> None:
    disk = tiny_disk(tmp_path / "disk")
    out = disk / "trajectory.csv"
    out.write_text("previous good run\n")
    with pytest.raises(OutputError, match=r"trajectory\.csv: cannot write: no space left"):
        with atomic_open(out) as f:
            for _ in range(1000):
                f.write("x" * 1000 + "\n")  # 1 MB into 64 KiB
    assert out.read_text() == "previous good run\n"
    assert _only(disk) == ["trajectory.csv"]


def test_no_space_from_any_writer_becomes_the_same_error(tmp_path: Path) -> None:
    out = tmp_path / "crowd.npz"
    out.write_bytes(b"previous")

    def full(p: Path) -> None:
        p.write_bytes(b"part")
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    with pytest.raises(OutputError, match="no space left on the device"):
        atomic_write(out, full, label="--out")
    assert out.read_bytes() == b"previous"
    assert _only(tmp_path) == ["crowd.npz"]


def test_a_permission_error_is_one_clear_error(tmp_path: Path) -> None:
    """Root writes anywhere, so the child drops the capability that lets it (util-linux setpriv)."""
    folder = tmp_path / "locked"
    folder.mkdir()
    out = folder / "t.csv"
    out.write_text("previous\n")
    folder.chmod(0o555)
    code = (
        "from surfwalk.outputs import atomic_write\n"
        "from surfwalk.errors import OutputError\n"
        f"try:\n    atomic_write({str(out)!r}, lambda p: p.write_text('x'))\n"
        "except OutputError as e:\n    print(e)\n"
    )
    unprivileged = ["setpriv", "--bounding-set=-dac_override,-fowner"] if os.geteuid() == 0 else []
    run = subprocess.run(
        [*unprivileged, sys.executable, "-c", code], capture_output=True, text=True, env=_env()
    )
    folder.chmod(0o755)
    assert run.stderr == ""
    assert run.stdout.strip() == f"{out}: cannot write: permission denied"
    assert out.read_text() == "previous\n"
    assert _only(folder) == ["t.csv"]


def _env() -> dict[str, str]:
    return {**os.environ, "PYTHONPATH": SRC}


def test_ctrl_c_while_writing_keeps_the_previous_file(tmp_path: Path) -> None:
    out = tmp_path / "trajectory.csv"
    out.write_text("previous good run\n")
    code = (
        "import sys\nfrom surfwalk.outputs import atomic_open\n"
        f"with atomic_open({str(out)!r}) as f:\n"
        "    f.write('half a row'); f.flush(); print('writing', flush=True)\n"
        "    while True: f.write('more, ')\n"
    )
    # SIGINT's default for the child, even when the tests run in the background (which ignores it)
    child = subprocess.Popen(
        [sys.executable, "-c", code],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        env=_env(),
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    assert child.stdout is not None and child.stdout.readline() == b"writing\n"
    child.send_signal(signal.SIGINT)
    _, err = child.communicate(timeout=30)
    assert child.returncode == -signal.SIGINT and b"KeyboardInterrupt" in err
    assert out.read_text() == "previous good run\n"
    assert _only(tmp_path) == ["trajectory.csv"]


def test_other_exceptions_propagate_unchanged_and_remove_the_temporary(tmp_path: Path) -> None:
    def broken(p: Path) -> None:
        p.write_text("half")
        raise ValueError("a bug in the writer")

    with pytest.raises(ValueError, match="a bug in the writer"):
        atomic_write(tmp_path / "x.csv", broken)
    assert _only(tmp_path) == []


def test_a_stream_is_readable_as_it_grows_and_replaces_the_output_on_close(
    tmp_path: Path,
) -> None:
    out = tmp_path / "record.jsonl"
    out.write_text("previous session\n")
    with AtomicStream(out, label="--record") as stream:
        stream.write_line("frame 0")
        assert partial_path(out).read_text() == "frame 0\n"
        assert out.read_text() == "previous session\n"
    assert out.read_text() == "frame 0\n"
    assert _only(tmp_path) == ["record.jsonl"]


def test_a_stream_refuses_a_symlink_at_its_partial_name(tmp_path: Path) -> None:
    outside = tmp_path / "outside"
    outside.write_text("precious")
    partial_path(tmp_path / "r.jsonl").symlink_to(outside)
    with pytest.raises(OutputError, match="symbolic link"):
        AtomicStream(tmp_path / "r.jsonl")
    assert outside.read_text() == "precious"


def test_a_killed_stream_leaves_the_previous_output_and_the_lines_so_far(tmp_path: Path) -> None:
    out = tmp_path / "record.jsonl"
    out.write_text("previous session\n")
    code = (
        "import os, signal\nfrom surfwalk.outputs import AtomicStream\n"
        f"s = AtomicStream({str(out)!r})\n"
        "s.write_line('frame 0')\nos.kill(os.getpid(), signal.SIGKILL)\n"
    )
    run = subprocess.run([sys.executable, "-c", code], env=_env(), check=False)
    assert run.returncode == -signal.SIGKILL
    assert out.read_text() == "previous session\n"
    assert partial_path(out).read_text() == "frame 0\n"


def test_a_record_keeps_the_previous_session_until_the_viewer_closes(tmp_path: Path) -> None:
    from surfwalk.viewer.record import Recorder, read_records

    out = tmp_path / "record.jsonl"
    out.write_text('{"frame": 99}\n')
    rec = Recorder(out)
    rec.write({"frame": 0})
    assert read_records(out) == [{"frame": 0}]  # the running session, from record.jsonl.partial
    assert out.read_text() == '{"frame": 99}\n'
    rec.close()
    assert read_records(out) == [{"frame": 0}] and _only(tmp_path) == ["record.jsonl"]


def test_a_record_refuses_a_link_at_its_name(tmp_path: Path) -> None:
    from surfwalk.viewer.record import Recorder

    outside = tmp_path / "outside"
    outside.write_text("precious")
    (tmp_path / "r.jsonl").symlink_to(outside)
    with pytest.raises(OutputError, match=r"--record .*r\.jsonl: is a symbolic link"):
        Recorder(tmp_path / "r.jsonl")
    assert outside.read_text() == "precious"
