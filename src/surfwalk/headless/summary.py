"""What a finished drive tells its user: the lines ``surfwalk drive`` prints."""

from __future__ import annotations

from pathlib import Path

from surfwalk.headless.crowd import CrowdTrajectory, median_tick_ms
from surfwalk.headless.trajectory import Trajectory
from surfwalk.motion.walker import STATUS_OK


def drive_summary(
    traj: Trajectory,
    terrain: str,
    written: list[Path],
    frames: list[Path] | None = None,
    crowd: CrowdTrajectory | None = None,
) -> list[str]:
    """Lines for a drive: what ran, the files written (the CSV first), distance, end, height
    error, frames without ground and the refused steps."""
    info = traj.info
    timing = "per frame" if info.get("per_frame") else "time-based"
    lines = [
        f"surfwalk drive: {terrain}, mode {info.get('mode', traj.mode[0])} ({timing}), "
        f"{traj.t[-1]:.2f} s at {info.get('fps', float('nan')):g} fps, {len(traj)} frames"
    ]
    if written:
        lines.append(f"  wrote {written[0]} ({len(traj)} rows)")
        lines += [f"  wrote {p}" for p in written[1:]]
    if frames:
        gifs = [f for f in frames if f.suffix.lower() == ".gif"]
        folder = frames[0].parent
        lines.append(
            f"  wrote {len(frames) - len(gifs)} frames in {folder}"
            + "".join(f", {g}" for g in gifs)
        )
    end = traj.position[-1]
    lines.append(
        f"  distance travelled {traj.distance_travelled:.2f} m, "
        f"end at x={end[0]:.2f} y={end[1]:.2f} z={end[2]:.2f}, "
        f"max |height error| {traj.max_abs_height_error:.3g} m"
    )
    if crowd is not None:
        lines.append(
            f"  crowd of {crowd.info['n']:,}: {crowd.t.shape[0]} kept frames, "
            f"median tick {median_tick_ms(crowd):.2f} ms"
        )
    if traj.frames_without_ground:
        lines.append(
            f"  {traj.frames_without_ground} frames found no ground under the object "
            "(height error NaN there)"
        )
    refused = [st for st in traj.status if st != STATUS_OK]
    if refused:
        lines.append(
            f"  {len(refused)} frames with a refused step: {'; '.join(sorted(set(refused)))}"
        )
    return lines
