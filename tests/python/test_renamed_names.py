"""Names renamed in kinstack 0.1 keep working for one release, with a DeprecationWarning that
names the new one: the posture task (formerly Configuration) and KinematicsData (formerly bound
to Python as KinematicsState)."""

from __future__ import annotations

import numpy as np
import pytest

import kinstack
from kinstack import scenario as S

PLANAR = """
robot = "planar3"
[initial]
q = [0.3, 0.2, 0.1]
[[tasks]]
type = "{kind}"
target = [0.0, 0.0, 0.0]
[simulation]
duration = 1.0
"""


def test_the_posture_task_is_the_arm_joints_towards_their_target():
    robot = kinstack.load_robot("planar3")
    ctrl = kinstack.TaskPriority(robot, [kinstack.tasks.Posture(np.zeros(3), gain=2.0)])
    q = np.array([0.3, -0.2, 0.1])
    zeta = ctrl.update(np.zeros(6), q)
    np.testing.assert_allclose(zeta[-3:], -2.0 * q, atol=1e-12)


def test_configuration_is_the_posture_task_with_a_warning():
    with pytest.warns(DeprecationWarning, match="now kinstack.tasks.Posture"):
        cls = kinstack.tasks.Configuration
    assert cls is kinstack.tasks.Posture


def test_kinematics_state_is_kinematics_data_with_a_warning():
    with pytest.warns(DeprecationWarning, match="now kinstack.KinematicsData"):
        cls = kinstack.KinematicsState
    assert cls is kinstack.KinematicsData
    with pytest.raises(AttributeError, match="no attribute 'KinematicsStat'"):
        kinstack.KinematicsStat  # noqa: B018


def test_a_scenario_with_the_old_task_kind_loads_with_a_warning(tmp_path):
    new = tmp_path / "new.toml"
    new.write_text(PLANAR.format(kind="posture"))
    old = tmp_path / "old.toml"
    old.write_text(PLANAR.format(kind="configuration"))
    with pytest.warns(DeprecationWarning, match=r"tasks\[0\].type: 'configuration' is now 'posture'"):
        sc_old = S.load(old)
    sc_new = S.load(new)
    assert type(sc_old.tasks[0]) is type(sc_new.tasks[0]) is kinstack.tasks.Posture
    np.testing.assert_array_equal(sc_old.tasks[0].target, sc_new.tasks[0].target)
