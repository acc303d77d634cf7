"""The series of a run whose loop is not kinstack's (a node on ROS 2): one row per control
step, the same series as :class:`kinstack.sim.Log`, so that ``summary.json``, the plots, the
viewer and the exports work on it as on any run.

Unlike the simulator's loop, which sees every plant step, a node sees only the states it
receives: margins, clearances and joint-limit margins here are those of the control steps.
"""

from __future__ import annotations

import math

import numpy as np

from kinstack.tasks import Obstacle, ScalarSetTask


class StepRecorder:
    """Rows of the :class:`kinstack.sim.Log` series, appended after each controller update."""

    def __init__(self, robot, controller, base, goal_task):
        self.robot, self.controller, self.base, self.goal_task = robot, controller, base, goal_task
        self.tasks = list(controller.tasks)
        self.obstacles = [t for t in self.tasks if isinstance(t, Obstacle)]
        lim = np.array(robot.joint_limits, dtype=float).reshape(-1, 2)
        self.lower, self.upper = lim[:, 0], lim[:, 1]
        self.rows: dict[str, list] = {}
        self.faults: list[tuple[float, str]] = []  # (t, cause) of each control step that published zero
        self.t0: float | None = None  # the node's time of the first row

    def _put(self, name, value):
        self.rows.setdefault(name, []).append(value)

    def record(self, t, eta, q, zeta, u, goal_index: int) -> None:
        """The row of a control step whose update gave ``zeta`` at (eta, q); the log's time
        starts at the first such step (as a simulated run's at its first step)."""
        c, tasks = self.controller, self.tasks
        if self.t0 is None:
            self.t0 = float(t)
        t = float(t) - self.t0
        tip = np.asarray(self.robot.ee_pose(eta, q))[:3, 3]
        reports = c.report()
        self._put("t", t)
        self._put("eta", np.array(eta, dtype=float))
        self._put("q", np.array(q, dtype=float))
        self._put("zeta", np.array(zeta, dtype=float))
        self._put("actuators", np.array(u, dtype=float))
        self._put("task_errors", [float(np.linalg.norm(x.error)) if x.kind == "equality" else math.nan for x in tasks])
        self._put("activations", np.array(c.activations, dtype=float))
        self._put("tip", tip)
        self._put("clearances", [float(np.linalg.norm(tip - o.center)) - o.radius for o in self.obstacles])
        self._put("limit_margins", np.minimum(q - self.lower, self.upper - q))
        g = self.goal_task
        self._put("goal_error", float(np.linalg.norm(g.error[:3])) if g is not None else math.nan)
        self._put("goal_index", int(goal_index))
        self._put("task_ranks", [r.rank for r in reports])
        self._put("task_residuals", [r.residual for r in reports])
        self._put("task_min_singular_values", [r.min_singular_value for r in reports])
        self._put("task_deficient", [r.deficient for r in reports])
        self._put("task_dropped", [r.saturation == "dropped" for r in reports])
        self._put("task_margins", np.array(c.margins(eta, q), dtype=float))
        self._put("task_values", [x.value if isinstance(x, ScalarSetTask) else math.nan for x in tasks])

    def __len__(self) -> int:
        return len(self.rows.get("t", ()))

    def get(self, name, tail=(), dtype=float) -> np.ndarray:
        """The series ``name`` (steps, *tail) (the protocol of kinstack.sim's recorder)."""
        rows = self.rows.get(name, [])
        if not rows:
            return np.zeros((0, *tail), dtype=dtype)
        a = np.array(rows, dtype=dtype)
        return a.reshape(len(rows), -1) if tail else a.reshape(len(rows))

    def log(self, goals):
        """The :class:`kinstack.sim.Log` of the steps recorded."""
        from kinstack.sim import _make_log

        return _make_log(self.robot, self.controller, self.base, self, [], goals)
