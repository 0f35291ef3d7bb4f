"""Why an episode failed: the reasons a result may carry, in one place.

Kept apart from the episode (no MuJoCo import), so that reading results files, which
checks every reason, stays cheap.
"""

from __future__ import annotations

#: Failure reasons of a pick-and-place, each the name of a predicate (``docs/DEFINITIONS.md``).
FAILURE_REASONS = (
    "collision",  # the robot or the held object touched an obstacle
    "demo_collision",  # too many demonstrations touched obstacles while being recorded
    "dropped",  # the object left the gripper before the box
    "spilled",  # a payload case's ball left its cup
    "missed_box",  # the object did not come to rest inside the box
    "unreachable",  # the IK fell more than 2 cm behind its target
    "tracking",  # the simulated tcp strayed beyond the case's tracking tolerance
    "sim_unstable",  # the simulation diverged
    "timeout",  # the simulated-time budget ran out
    "takt",  # every other predicate held, but the cycle took longer than the case's takt time
)
#: Reasons a result may carry: the above, and ``error`` for an exception inside the cell.
RESULT_REASONS = (*FAILURE_REASONS, "error")
