"""Planned memory and disk: the limits, the crowd's estimate, kept frames outside memory."""

from __future__ import annotations

import tracemalloc
from pathlib import Path

import numpy as np
import pytest

from surfwalk import resources
from surfwalk.errors import UsageError
from surfwalk.headless.crowd import (
    KEPT_BYTES_PER_WALKER,
    check_crowd_resources,
    kept_frame_count,
    run_crowd_drive,
)
from surfwalk.motion.crowd_memory import CROWD_UPDATE_MARGIN, crowd_bytes_per_walker
from surfwalk.motion.script import parse_script
from surfwalk.surface import terrain


def test_available_memory_reads_memavailable_and_a_cgroup_limit(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    meminfo = tmp_path / "meminfo"
    meminfo.write_text("MemTotal:  8000000 kB\nMemAvailable:  4000000 kB\n")
    cgroup = tmp_path / "cg"
    cgroup.mkdir()
    monkeypatch.setattr(resources, "_MEMINFO", meminfo)
    monkeypatch.setattr(resources, "_CGROUP", cgroup)
    assert resources.available_memory() == 4000000 * 1024  # no cgroup limit files
    (cgroup / "memory.max").write_text("max\n")
    (cgroup / "memory.current").write_text("5\n")
    assert resources.available_memory() == 4000000 * 1024
    (cgroup / "memory.max").write_text("3000000000\n")
    (cgroup / "memory.current").write_text("1000000000\n")
    assert resources.available_memory() == 2_000_000_000  # the tighter of the two


def test_a_need_above_the_limit_says_both_and_how_to_change_them() -> None:
    resources.check_memory(1e9, "--crowd 5", "use fewer walkers", max_memory=2e9)
    with pytest.raises(UsageError) as info:
        resources.check_memory(3e9, "--crowd 5", "use fewer walkers", max_memory=2e9)
    assert str(info.value) == (
        "--crowd 5: needs about 3 GB of memory, more than 2 GB (the --max-memory limit); "
        "use fewer walkers, or raise the limit with --max-memory GB"
    )


def test_a_need_above_the_free_disk_is_refused(tmp_path: Path) -> None:
    with pytest.raises(UsageError, match=r"needs about 1e\+09 GB of disk"):
        resources.check_disk(1e18, tmp_path / "not yet", "--crowd 9", "use fewer walkers")


@pytest.mark.parametrize(
    ("frames", "every"), [(1, 1), (1, 6), (6, 6), (7, 6), (8, 6), (1201, 6), (1200, 6), (10, 3)]
)
def test_kept_frame_count_matches_the_drive_rule(frames: int, every: int) -> None:
    keep = np.zeros(frames, dtype=bool)
    keep[::every] = True
    keep[-1] = True
    assert kept_frame_count(frames, every) == np.count_nonzero(keep)


def test_the_crowd_plan_covers_what_a_crowd_allocates() -> None:
    """Checked along another path: numpy's allocations as tracemalloc sees them (peak, over the
    construction and a first update of 20,000 walkers) fit in the planned memory."""
    from surfwalk.motion.crowd import Crowd

    surface = terrain("hills")
    n = 20_000
    planned = CROWD_UPDATE_MARGIN * n * crowd_bytes_per_walker(surface)
    warm = Crowd(surface, 16)  # kernels compiled or loaded outside the measurement
    warm.press("forward", 0.0)
    warm.update(0.5)
    tracemalloc.start()
    try:
        crowd = Crowd(surface, n)
        crowd.press("forward", 0.0)
        crowd.update(0.5)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert 0.3 * planned < peak < planned


def test_a_crowd_too_big_for_the_limit_is_refused_before_anything(tmp_path: Path) -> None:
    surface = terrain("hills")
    with pytest.raises(UsageError, match="--crowd 1000000: needs about"):
        check_crowd_resources(surface, 1_000_000, 1201, 6, scratch=tmp_path, max_memory=10**8)
    # the same crowd fits in 10 GB with its frames on disk, not in 1 GB with them in memory
    check_crowd_resources(surface, 1_000_000, 1201, 6, scratch=tmp_path, max_memory=10**10)
    kept = kept_frame_count(1201, 6) * 1_000_000 * KEPT_BYTES_PER_WALKER
    with pytest.raises(UsageError):
        check_crowd_resources(surface, 1_000_000, 1201, 6, scratch=None, max_memory=kept)
    assert list(tmp_path.iterdir()) == []


def test_kept_frames_in_a_scratch_folder_are_the_same_and_leave_no_file(tmp_path: Path) -> None:
    surface = terrain("hills")
    script = parse_script("w 1s, a 0.5s, w 0.5s")
    in_memory = run_crowd_drive(surface, script, 50, 30.0, every=4)
    mapped = run_crowd_drive(surface, script, 50, 30.0, every=4, scratch=tmp_path)
    assert isinstance(mapped.position, np.memmap) and isinstance(mapped.heading, np.memmap)
    np.testing.assert_array_equal(mapped.position, in_memory.position)
    np.testing.assert_array_equal(mapped.heading, in_memory.heading)
    mapped.write_npz(tmp_path / "crowd.npz")
    with np.load(tmp_path / "crowd.npz") as back:
        np.testing.assert_array_equal(back["position"], in_memory.position)
    assert [p.name for p in tmp_path.iterdir()] == ["crowd.npz"]  # the scratch files are unnamed
