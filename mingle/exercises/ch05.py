"""Chapter 5 exercise: the width of the global state a MAPPO critic reads (GAE is chapter 4's)."""

from __future__ import annotations

from .core import Case, Exercise, register


def state_size(n_robots: int, n_doors: int, n_barriers: int, n_obstacles: int, time_left: bool = True) -> int:
    """Width of the global state a MAPPO critic reads: 8 numbers per robot (x, y in m, cos and
    sin of the heading, speed in m/s, turn rate in rad/s, goal x, y in m), 1 per door (open),
    1 per barrier (offset in m), 2 per obstacle (x, y in m) and, with ``time_left``, 1 for the
    share of the episode still to run."""
    return 8 * n_robots + n_doors + n_barriers + 2 * n_obstacles + int(time_left)


register(
    Exercise(
        "state_size",
        state_size,
        (
            Case((2, 0, 0, 0), "intersection, 2 robots: no doors, barriers or obstacles"),
            Case((4, 2, 0, 0), "doors, 4 robots: two doors"),
            Case((6, 2, 0, 2), "doors_clutter, 6 robots, 2 obstacles: x and y each"),
            Case((3, 0, 1, 0, False), "a barrier, and no time in the state"),
            Case((8, 1, 2, 3, True), "everything at once"),
        ),
        where="mingle.scenario_of(env).state_parts(): each part's size per entity and its count",
        hint="8 per robot, 1 per door, 1 per barrier, 2 per obstacle, and 1 more for the time left when it is on",
    )
)
