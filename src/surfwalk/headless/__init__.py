"""The headless drive: key scripts fed at exact frame times, trajectories, plots, crowd drives.

No window and no OpenGL (only ``--frames`` renders, offscreen, through ``surfwalk.viewer``).
``surfwalk drive`` is a thin parser over ``run_session``; the API is ``run_drive`` →
``Trajectory`` (``write_csv``), ``run_crowd_drive`` → ``CrowdTrajectory`` (``write_npz``) and
``write_plot``.
"""

from surfwalk.headless.crowd import CrowdTrajectory, run_crowd_drive
from surfwalk.headless.drive import drive_walker, run_drive
from surfwalk.headless.feed import SETTLE_S, feed_events, script_events
from surfwalk.headless.frame_times import frame_times
from surfwalk.headless.trajectory import CSV_COLUMNS, Trajectory

__all__ = [
    "CSV_COLUMNS",
    "SETTLE_S",
    "CrowdTrajectory",
    "Trajectory",
    "drive_walker",
    "feed_events",
    "frame_times",
    "run_crowd_drive",
    "run_drive",
    "script_events",
]
