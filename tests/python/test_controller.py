"""TaskPriority and the tasks: targets, gains, custom Python tasks, bad input."""

from __future__ import annotations

import numpy as np
import pytest

import kinstack
from kinstack import tasks as T


@pytest.fixture
def auv():
    return kinstack.load_robot("girona500_arm")


Q0 = np.array([0.0, 0.4, 0.3, 0.0])


def test_equality_task_errors_and_desired_velocities(auv):
    eta = np.array([1.0, 2.0, 3.0, 0.05, -0.04, 0.3])
    T_tip = auv.ee_pose(eta, Q0)
    goal = T_tip[:3, 3] + [0.1, -0.2, 0.3]
    pos = T.Position(goal, gain=2.0)
    pos.feedforward = [0.01, 0.0, 0.0]
    ori = T.Orientation(np.eye(3), gain=0.5)
    pose = T.Pose(np.eye(4), gain=1.0)
    jp = T.JointPosition("arm_joint2", 0.1, gain=3.0)
    cfg = T.Posture(np.zeros(4), gain=1.0)
    bp = T.BasePosition([0.0, 0.0, 0.0], gain=1.0)
    bh = T.BaseHeading(np.pi, gain=1.0)
    ctrl = kinstack.TaskPriority(auv, [pos, ori, pose, jp, cfg, bp, bh])
    ctrl.update(eta, Q0)
    np.testing.assert_allclose(pos.error, [0.1, -0.2, 0.3], atol=1e-12)
    np.testing.assert_allclose(pos.desired_velocity, [0.21, -0.4, 0.6], atol=1e-12)
    J = auv.jacobian(eta, Q0)
    np.testing.assert_allclose(pos.jacobian, J[:3])
    np.testing.assert_allclose(ori.jacobian, J[3:])
    np.testing.assert_allclose(pose.jacobian, J)
    # Orientation error: rotation vector of R_target R^T (world axes).
    R = T_tip[:3, :3]
    Rerr = R.T
    angle = np.arccos((np.trace(Rerr) - 1) / 2)
    axis = np.array([Rerr[2, 1] - Rerr[1, 2], Rerr[0, 2] - Rerr[2, 0], Rerr[1, 0] - Rerr[0, 1]]) / (2 * np.sin(angle))
    np.testing.assert_allclose(ori.error, angle * axis, atol=1e-9)
    np.testing.assert_allclose(pose.error[3:], ori.error, atol=1e-12)
    assert jp.joint_index == 1 and jp.error[0] == pytest.approx(0.1 - 0.4)
    np.testing.assert_allclose(jp.jacobian, np.eye(8)[5:6])  # n_base = 4, joint index 1
    np.testing.assert_allclose(cfg.jacobian, np.eye(8)[4:])
    np.testing.assert_allclose(bp.error, -eta[:3])
    R_body = auv.ee_pose(eta, Q0)  # noqa: F841 (just ensures the state is valid)
    assert np.count_nonzero(bp.jacobian[:, 0]) == 0  # yaw rate does not move the base origin
    assert bh.error[0] == pytest.approx(np.pi - 0.3)
    np.testing.assert_allclose(bh.jacobian, np.eye(8)[0:1])


def test_heading_error_wraps():
    robot = kinstack.load_robot("girona500_arm")
    bh = T.BaseHeading(3.0)
    kinstack.TaskPriority(robot, [bh]).update(np.array([0, 0, 0, 0, 0, -3.0]), Q0)
    assert bh.error[0] == pytest.approx(6.0 - 2 * np.pi)


def test_targets_and_gains_can_change_between_updates(auv):
    pos = T.Position([1.0, 0.0, 1.0])
    ctrl = kinstack.TaskPriority(auv, [pos])
    z1 = ctrl.update(np.zeros(6), Q0)
    pos.target = [2.0, 0.0, 1.0]
    z2 = ctrl.update(np.zeros(6), Q0)
    assert not np.allclose(z1, z2)
    pos.gain = 0.0
    np.testing.assert_allclose(ctrl.update(np.zeros(6), Q0), 0.0, atol=1e-12)
    pos.gain = [1.0, 0.0, 0.0]
    np.testing.assert_allclose(pos.gain, [1.0, 0.0, 0.0])


def test_custom_python_task_in_the_same_stack(auv):
    class Depth(T.Task):
        """Tip depth (world z), 1 row."""

        def __init__(self, z):
            super().__init__(dim=1, name="depth")
            self.z = z

        def compute(self, state):
            err = self.z - state.T_world_tip[2, 3]
            return state.J_world_tip[2:3], np.array([err]), 1.0

    depth = Depth(2.0)
    ctrl = kinstack.TaskPriority(auv, [T.JointLimit(1, 0.05, 0.1), depth, T.Position([1, 1, 1], 0.1)])
    zeta = ctrl.update(np.zeros(6), Q0)
    J = auv.jacobian(np.zeros(6), Q0)
    tip_z = auv.ee_pose(np.zeros(6), Q0)[2, 3]
    assert J[2] @ zeta == pytest.approx(2.0 - tip_z)
    assert ctrl.tasks[1] is depth and depth.name == "depth"
    np.testing.assert_allclose(depth.jacobian, J[2:3])


def test_custom_task_errors_are_clear(auv):
    class Wrong(T.Task):
        def __init__(self):
            super().__init__(dim=2, name="wrong")

        def compute(self, state):
            return np.zeros((3, 8)), np.zeros(2), 1.0

    class Missing(T.Task):
        def __init__(self):
            super().__init__(dim=1, name="missing")

    with pytest.raises(kinstack.ShapeError, match=r"custom task 'wrong': J: expected shape \(2, 8\), received \(3, 8\)"):
        kinstack.TaskPriority(auv, [Wrong()]).update(np.zeros(6), Q0)
    with pytest.raises(kinstack.InvalidArgumentError, match="does not implement compute"):
        kinstack.TaskPriority(auv, [Missing()]).update(np.zeros(6), Q0)


def test_reset_clears_hysteresis():
    robot = kinstack.Robot.from_dh(np.array([[0.0, 0.0, 1.0, 0.0]]), limits=np.array([[-1.0, 1.0]]))
    jl = T.JointLimit(0, 0.1, 0.3)
    ctrl = kinstack.TaskPriority(robot, [jl, T.JointPosition(0, 0.0)])
    ctrl.update(np.zeros(6), np.array([0.95]))
    assert jl.state == -1
    ctrl.update(np.zeros(6), np.array([0.8]))
    assert jl.state == -1
    ctrl.reset()
    ctrl.update(np.zeros(6), np.array([0.8]))
    assert jl.state == 0 and list(ctrl.activations) == [0.0, 1.0]


@pytest.mark.parametrize(
    "make, error, match",
    [
        (lambda: T.Position([0, 0]), kinstack.ShapeError, r"Position target: expected shape \(3,\), received \(2,\)"),
        (lambda: T.Position([0, np.nan, 0]), kinstack.NonFiniteError, "Position target"),
        (lambda: T.Position([0, 0, 0], gain=-1), kinstack.InvalidArgumentError, "gain must be finite and >= 0"),
        (lambda: T.Position([0, 0, 0], gain=float("nan")), kinstack.InvalidArgumentError, "gain"),
        (lambda: T.Orientation(np.ones((3, 3))), kinstack.InvalidArgumentError, "not a rotation"),
        (lambda: T.Pose(np.eye(3)), kinstack.ShapeError, r"expected shape \(4, 4\)"),
        (lambda: T.Pose(np.full((4, 4), np.nan)), kinstack.NonFiniteError, "Pose target"),
        (lambda: T.JointLimit(0, 0.2, 0.1), kinstack.InvalidArgumentError, r"deactivation threshold .* must be greater"),
        (lambda: T.JointLimit(0, 0.2, 0.2), kinstack.InvalidArgumentError, "greater than the activation"),
        (lambda: T.JointLimit(0, -0.1, 0.2), kinstack.InvalidArgumentError, ">= 0"),
        (lambda: T.JointLimit(0, 0.1, float("nan")), kinstack.NonFiniteError, "deactivation"),
        (lambda: T.JointLimit(0, 0.1, 0.2, rate=0), kinstack.InvalidArgumentError, "rate"),
        (lambda: T.JointLimit(1.5, 0.1, 0.2), kinstack.InvalidArgumentError, "index .* or a URDF joint name"),
        (lambda: T.Obstacle([0, 0, 0], -0.1, 0.3, 0.4), kinstack.InvalidArgumentError, "radius must be finite and >= 0"),
        (lambda: T.Obstacle([0, 0, 0], 0.5, 0.3, 0.4), kinstack.InvalidArgumentError, "greater than the radius"),
        (lambda: T.Obstacle([0, 0, 0], 0.1, 0.4, 0.3), kinstack.InvalidArgumentError, "deactivation distance"),
        (lambda: T.Obstacle([0, 0, np.inf], 0.1, 0.3, 0.4), kinstack.NonFiniteError, "obstacle center"),
        (lambda: T.Task(dim=0), kinstack.InvalidArgumentError, "at least one row"),
    ],
)
def test_bad_task_parameters(make, error, match):
    with pytest.raises(error, match=match):
        make()


@pytest.mark.parametrize(
    "stack, error, match",
    [
        (lambda: [], kinstack.InvalidArgumentError, "stack is empty"),
        (lambda: [T.JointPosition(7, 0.0)], kinstack.InvalidArgumentError, r"joint index 7 is out of range; the chain has 4 joints"),
        (lambda: [T.JointPosition("elbow", 0.0)], kinstack.InvalidArgumentError, "unknown joint 'elbow'; the chain's joints are: 'arm_joint1'"),
        (lambda: [T.JointLimit("arm_joint4", 0.1, 0.2)], kinstack.InvalidArgumentError, "continuous joint.*pass lower and upper"),
        (lambda: [T.JointLimit(0, 0.1, 2.0)], kinstack.InvalidArgumentError, "do not fit"),
        (lambda: [T.Posture(np.zeros(3))], kinstack.ShapeError, r"one entry per arm joint\): expected shape \(4,\)"),
    ],
)
def test_bad_stacks(auv, stack, error, match):
    with pytest.raises(error, match=match):
        kinstack.TaskPriority(auv, stack())


def test_base_tasks_need_their_axes():
    arm = kinstack.load_robot("arm7")
    with pytest.raises(kinstack.InvalidArgumentError, match="controlled yaw"):
        kinstack.TaskPriority(arm, [T.BaseHeading(0.0)])
    with pytest.raises(kinstack.InvalidArgumentError, match="controlled linear base axis"):
        kinstack.TaskPriority(arm, [T.BasePosition([0, 0, 0])])


def test_bad_controller_options_and_state(auv):
    with pytest.raises(kinstack.ShapeError, match="max_velocity"):
        kinstack.TaskPriority(auv, [T.Position([0, 0, 0])], max_velocity=[1.0, 2.0])
    with pytest.raises(kinstack.InvalidArgumentError, match="max_velocity"):
        kinstack.TaskPriority(auv, [T.Position([0, 0, 0])], max_velocity=-1.0)
    with pytest.raises(kinstack.InvalidArgumentError, match="damping"):
        kinstack.TaskPriority(auv, [T.Position([0, 0, 0])], damping=-0.1)
    ctrl = kinstack.TaskPriority(auv, [T.Position([0, 0, 0])])
    with pytest.raises(kinstack.ShapeError, match=r"q: expected shape \(4,\), received \(3,\)"):
        ctrl.update(np.zeros(6), np.zeros(3))
    with pytest.raises(kinstack.NonFiniteError, match="eta: entry 5"):
        ctrl.update(np.array([0, 0, 0, 0, 0, np.nan]), Q0)
    with pytest.raises(kinstack.NonFiniteError):
        ctrl.tasks[0].target = [np.nan, 0, 0]


def test_state_may_be_any_array_like_and_out_receives_zeta(auv):
    """The loop's fast path (float64, C-contiguous) and every other input give the same zeta;
    ``out=`` writes into the caller's array and returns it."""
    ctrl = kinstack.TaskPriority(auv, [T.Position([3.0, 1.0, 2.0]), T.BaseHeading(0.2)])
    eta = np.array([0.1, 0.2, 1.5, 0.02, -0.01, 0.3])
    expected = ctrl.update(eta, Q0)
    strided = np.zeros(12)
    strided[::2] = eta
    exact = [
        (eta.tolist(), Q0.tolist()),  # lists
        (strided[::2], Q0),  # a non-contiguous view
        (eta.astype(">f8"), Q0),  # foreign byte order
    ]
    for e, q in exact:
        np.testing.assert_array_equal(ctrl.update(e, q), expected)
    # Another dtype is converted (float32 rounds the state, hence the tolerance).
    np.testing.assert_allclose(ctrl.update(eta.astype(np.float32), Q0.astype(np.float32)), expected, atol=1e-5)
    out = np.full(ctrl.dof, np.nan)
    result = ctrl.update(eta, Q0, out=out)
    assert result is out
    np.testing.assert_array_equal(out, expected)
    out[:] = np.nan
    assert ctrl.update(eta, Q0, out) is out  # positional, as with numpy's out
    np.testing.assert_array_equal(out, expected)
    arm_out = np.zeros(ctrl.dof)
    assert ctrl.update_arm_only(eta, Q0, out=arm_out) is arm_out
    np.testing.assert_array_equal(arm_out, ctrl.update_arm_only(eta, Q0))
    # A returned zeta is the caller's own: the next update does not overwrite it.
    first = ctrl.update(eta, Q0)
    ctrl.update(eta + 0.5, Q0)
    np.testing.assert_array_equal(first, expected)


def test_bad_out_arrays_are_named(auv):
    ctrl = kinstack.TaskPriority(auv, [T.Position([3.0, 1.0, 2.0])])
    eta = np.zeros(6)
    with pytest.raises(kinstack.ShapeError, match=r"out: expected shape \(8,\), received \(7,\)"):
        ctrl.update(eta, Q0, out=np.zeros(7))
    with pytest.raises(kinstack.InvalidArgumentError, match=r"out: .*float64.*dtype float32"):
        ctrl.update(eta, Q0, out=np.zeros(8, dtype=np.float32))
    with pytest.raises(kinstack.InvalidArgumentError, match="out: expected a C-contiguous numpy array"):
        ctrl.update(eta, Q0, out=[0.0] * 8)
    frozen = np.zeros(8)
    frozen.flags.writeable = False
    with pytest.raises(kinstack.InvalidArgumentError, match="read-only"):
        ctrl.update(eta, Q0, out=frozen)


def test_update_arguments_by_position_and_keyword(auv):
    """update is the loop's call (a fast-call method, not pybind11's dispatcher): it takes the
    same arguments in every form and names what is wrong."""
    ctrl = kinstack.TaskPriority(auv, [T.Position([3.0, 1.0, 2.0])])
    eta = np.array([0.1, 0.2, 1.5, 0.02, -0.01, 0.3])
    expected = ctrl.update(eta, Q0)
    np.testing.assert_array_equal(ctrl.update(eta=eta, q=Q0), expected)
    np.testing.assert_array_equal(ctrl.update(eta, q=Q0), expected)
    np.testing.assert_array_equal(ctrl.update(q=Q0, eta=eta, out=None), expected)
    with pytest.raises(TypeError, match="missing required argument 'q'"):
        ctrl.update(eta)
    with pytest.raises(TypeError, match="unexpected keyword argument 'zeta'"):
        ctrl.update(eta, Q0, zeta=np.zeros(8))
    with pytest.raises(TypeError, match="multiple values for argument 'eta'"):
        ctrl.update(eta, Q0, eta=eta)
    with pytest.raises(TypeError, match="at most 3 arguments"):
        ctrl.update(eta, Q0, np.zeros(8), np.zeros(8))
    with pytest.raises(TypeError, match="eta must be an array of numbers, received an object of type str"):
        ctrl.update("eta", Q0)
    with pytest.raises(TypeError):
        kinstack.TaskPriority.update(object(), eta, Q0)  # not a controller
    assert kinstack.TaskPriority.update.__doc__.startswith("update(self, eta:")


def test_the_state_handed_to_compute_may_be_kept(auv):
    # The state is a copy: reading it after the controller is gone is safe (it used to point into
    # the controller's freed workspace).
    import gc

    class Keep(T.Task):
        def __init__(self):
            super().__init__(dim=1, name="keep")

        def compute(self, state):
            self.last = state
            return state.J_world_tip[2:3], np.zeros(1), 1.0

    task = Keep()
    ctrl = kinstack.TaskPriority(auv, [task])
    ctrl.update(np.zeros(6), Q0)
    expected = task.last.J_world_tip.copy()
    del ctrl
    gc.collect()
    junk = [np.ones(1000) for _ in range(100)]  # reuse the freed memory
    np.testing.assert_array_equal(task.last.J_world_tip, expected)
    assert len(junk) == 100


def test_an_update_from_inside_compute_is_refused_clearly(auv):
    class Nested(T.Task):
        def __init__(self):
            super().__init__(dim=1, name="nested")
            self.ctrl = None

        def compute(self, state):
            self.ctrl.update(np.zeros(6), Q0)
            return state.J_world_tip[2:3], np.zeros(1), 1.0

    task = Nested()
    ctrl = kinstack.TaskPriority(auv, [task])
    task.ctrl = ctrl
    with pytest.raises(kinstack.InvalidArgumentError, match="already running an update"):
        ctrl.update(np.zeros(6), Q0)
    task.ctrl = None  # no reference cycle left behind


def test_threads_one_controller_each_and_a_shared_controller(auv):
    # One controller per thread: every result right. One controller shared by threads: every
    # call either gives the right result or refuses with a clear error; never a wrong command.
    import threading
    import time

    class Slow(T.Task):
        def __init__(self, z):
            super().__init__(dim=1, name="slow")
            self.z = z

        def compute(self, state):
            time.sleep(0.0005)  # the interpreter switches threads here
            return state.J_world_tip[2:3], np.array([self.z - state.T_world_tip[2, 3]]), 1.0

    def expected(z, q):
        return kinstack.TaskPriority(auv, [Slow(z)]).update(np.zeros(6), q).copy()

    qs = [Q0 + 0.01 * k for k in range(8)]
    refs = {(z, k): expected(z, qs[k]) for z in (0.5, 1.5) for k in range(8)}
    wrong, refused, right = [], [], []

    def worker(ctrl, z):
        for r in range(40):
            k = r % 8
            try:
                zeta = ctrl.update(np.zeros(6), qs[k]).copy()
            except kinstack.InvalidArgumentError as e:
                refused.append(str(e))
                continue
            (right if np.array_equal(zeta, refs[(z, k)]) else wrong).append(k)

    own = [threading.Thread(target=worker, args=(kinstack.TaskPriority(auv, [Slow(z)]), z)) for z in (0.5, 1.5, 0.5, 1.5)]
    for t in own:
        t.start()
    for t in own:
        t.join()
    assert not wrong and not refused and len(right) == 160
    shared = kinstack.TaskPriority(auv, [Slow(0.5)])
    threads = [threading.Thread(target=worker, args=(shared, 0.5)) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not wrong
    assert refused, "the threads never overlapped: the test did not exercise the shared case"
    assert all("use one controller per thread" in m for m in refused)


def test_only_the_ratios_of_the_weights_matter(auv):
    goal = kinstack.tasks.Position([2.0, 0.5, 1.0], 1.0)
    ctrl = kinstack.TaskPriority(auv, [goal])
    plain = ctrl.update(np.zeros(6), Q0).copy()
    for scale in (1e14, 5e-324, 1e-300, 3.0):
        ctrl.set_weights(np.full(8, scale))
        np.testing.assert_allclose(ctrl.update(np.zeros(6), Q0), plain, rtol=1e-12, atol=1e-15)
    w = np.array([10.0, 10, 10, 10, 1, 1, 1, 1])
    ctrl.set_weights(w)
    ref = ctrl.update(np.zeros(6), Q0).copy()
    ctrl.set_weights(1e-200 * w)
    np.testing.assert_allclose(ctrl.update(np.zeros(6), Q0), ref, rtol=1e-12)
    with pytest.raises(kinstack.InvalidArgumentError, match="more than 1e12 times the smallest"):
        ctrl.set_weights(np.array([1e13, 1, 1, 1, 1, 1, 1, 1]))


def test_a_task_serves_one_controller_at_a_time():
    # A task holds its controller's state (hysteresis, resolved joint, J). Used by a second live
    # controller it is refused (it used to read q out of bounds or write the wrong column); freed
    # when its controller goes; a construction that fails leaves the tasks free.
    import gc

    floating = kinstack.Robot.from_dh(np.array([[0.0, 0.0, 0.5, 0.0]]), base="floating")  # 6 + 1 DOF
    arm = kinstack.load_robot("arm7")  # 7 joints
    shared = kinstack.tasks.JointLimit(0, 0.05, 0.1, lower=-1.0, upper=1.0)
    first = kinstack.TaskPriority(floating, [shared])
    with pytest.raises(kinstack.InvalidArgumentError, match=r"task 'joint_limit\[#0\]' is already used by another controller"):
        kinstack.TaskPriority(arm, [shared])
    assert first.update(np.zeros(6), np.array([0.98]))[6] < 0  # the first controller is intact: pushes off the limit
    del first
    gc.collect()
    second = kinstack.TaskPriority(arm, [shared])  # free again
    assert second.update(np.zeros(6), np.full(7, 0.98))[0] < 0
    del second
    gc.collect()
    fresh = kinstack.tasks.Position([0.3, 0.0, 0.5])
    with pytest.raises(kinstack.InvalidArgumentError, match="appears twice in the stack"):
        kinstack.TaskPriority(arm, [fresh, fresh])
    with pytest.raises(kinstack.InvalidArgumentError, match="max_velocity"):
        kinstack.TaskPriority(arm, [fresh], max_velocity=-1.0)
    ok = kinstack.TaskPriority(arm, [fresh])  # the failed constructions changed nothing
    assert np.isfinite(ok.update(np.zeros(6), np.zeros(7))).all()


def test_none_and_scalar_states_are_named(auv):
    ctrl = kinstack.TaskPriority(auv, [kinstack.tasks.Position([1.0, 0.0, 0.5])])
    with pytest.raises(TypeError, match="eta must be an array of numbers, received an object of type NoneType"):
        ctrl.update(None, Q0)
    with pytest.raises(kinstack.ShapeError, match=r"eta: expected shape \(6,\), received a single number"):
        ctrl.update(np.float64(1.0), Q0)


class _BackReference(kinstack.tasks.Task):
    """A custom task that refers to its own controller (the cycle runs through C++)."""

    def __init__(self, dof):
        super().__init__(dim=1, name="back")
        self.dof = dof

    def compute(self, state):
        J = np.zeros((1, self.dof))
        J[0, -1] = 1.0
        return J, np.array([0.1]), 1.0


def test_a_custom_task_that_refers_to_its_controller_is_collected():
    import gc
    import weakref

    robot = kinstack.load_robot("girona500_arm")
    refs = []
    for _ in range(300):
        task = _BackReference(robot.dof)
        ctrl = kinstack.TaskPriority(robot, [task, kinstack.tasks.Position([1.0, 0.0, 0.0])])
        task.ctrl = ctrl
        ctrl.update(np.zeros(6), np.zeros(4))
        refs.append(weakref.ref(task))
        del task, ctrl
    gc.collect()
    assert sum(r() is not None for r in refs) == 0
    # A controller still in use keeps its task, cycle or not: the collector frees nothing in use.
    kept = []
    for _ in range(50):
        task = _BackReference(robot.dof)
        ctrl = kinstack.TaskPriority(robot, [task])
        task.ctrl = ctrl
        kept.append(ctrl)
        del task, ctrl
    gc.collect()
    for ctrl in kept:
        assert ctrl.update(np.zeros(6), np.zeros(4))[-1] == pytest.approx(0.1)
        assert ctrl.tasks[0].ctrl is ctrl


def test_the_posture_task_is_the_arm_joints_towards_their_target():
    robot = kinstack.load_robot("planar3")
    ctrl = kinstack.TaskPriority(robot, [kinstack.tasks.Posture(np.zeros(3), gain=2.0)])
    q = np.array([0.3, -0.2, 0.1])
    zeta = ctrl.update(np.zeros(6), q)
    np.testing.assert_allclose(zeta[-3:], -2.0 * q, atol=1e-12)
