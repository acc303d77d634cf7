"""The Python objects over C++ state: none can exist without its C++ object (``Cls.__new__``),
none reads memory it does not own (the native loop's series), cycles through the controller or
the multi-rate scheduler are collected, and bad values at the boundary (complex numbers, a
diverging integration, a report before any update) are errors that name them. Cases that used
to crash run in a child process, so that a regression fails the test, not the test run."""

from __future__ import annotations

import gc
import weakref

import numpy as np
import pytest

import kinstack
from child import in_child
from kinstack import _core
from kinstack.robots import urdf_path


def bound_classes():
    seen = []

    def walk(module):
        for value in vars(module).values():
            if isinstance(value, type) and value.__module__.startswith("kinstack._core") and value not in seen \
                    and not hasattr(value, "__members__") and not issubclass(value, BaseException):
                seen.append(value)
            elif type(value) is type(_core) and value.__name__.startswith("kinstack._core") and value is not module:
                walk(value)

    walk(_core)
    return seen



def test_every_bound_class_is_found():
    names = {c.__name__ for c in bound_classes()}
    assert {"Robot", "TaskPriority", "MultiRateScheduler", "KinematicsData", "Sphere", "Position", "Task", "ClosedLoop"} <= names


@pytest.mark.parametrize("cls", bound_classes(), ids=lambda c: c.__qualname__)
def test_new_without_init_is_refused(cls):
    # Robot, TaskPriority and MultiRateScheduler used to crash (SIGSEGV) on use after this, and
    # Position.target read uninitialised memory; now no such object can be made.
    out = in_child(
        f"""
        import {cls.__module__} as m
        cls = m.{cls.__qualname__}
        try:
            obj = cls.__new__(cls)
            print("MADE", type(obj))
        except TypeError as e:
            print("TypeError", e)
        """,
        timeout=60,
    )
    assert out.startswith("TypeError") and "__new__() alone makes an object without its C++ state" in out, out


def test_construction_copies_and_python_subclasses_still_work():
    robot = kinstack.Robot.from_urdf(urdf_path("planar3"), "ee")
    assert robot.n_joints == 3

    class Height(kinstack.tasks.Task):  # a custom task: pybind11 builds the Python subclass
        def __init__(self):
            super().__init__(1, "height")

        def compute(self, state):
            return state.J_world_tip[2:3], np.array([0.0]), 1.0

    ctrl = kinstack.TaskPriority(robot, [Height(), kinstack.tasks.Position([0.5, 0.5, 0.0])])
    assert ctrl.update(np.zeros(6), np.array([0.1, 0.2, 0.3])).shape == (3,)
    import copy
    import pickle

    for refuse in (copy.copy, copy.deepcopy, pickle.dumps):
        with pytest.raises(TypeError):
            refuse(robot)


def test_cycles_through_a_multirate_scheduler_are_collected():
    # A custom task that refers to the scheduler that runs it: 2,000 of 2,000 used to stay alive.
    robot = kinstack.Robot.from_urdf(urdf_path("planar3"), "ee")

    class Watcher(kinstack.tasks.Task):
        def __init__(self):
            super().__init__(1, "watcher")
            self.scheduler = None

        def compute(self, state):
            return state.J_world_tip[2:3], np.array([0.0]), 1.0

    refs = []
    for _ in range(300):
        task = Watcher()
        ctrl = kinstack.TaskPriority(robot, [task])
        task.scheduler = kinstack.MultiRateScheduler(ctrl, 10.0, 100.0)
        task.scheduler.step(np.zeros(6), np.zeros(3))
        refs.append((weakref.ref(task), weakref.ref(task.scheduler), weakref.ref(ctrl)))
        del task, ctrl
    gc.collect()
    alive = [r for r in refs if any(x() is not None for x in r)]
    assert not alive, f"{len(alive)} of {len(refs)} cycles alive"


def test_a_scheduler_keeps_its_controller_alive_while_it_is_used():
    robot = kinstack.Robot.from_urdf(urdf_path("planar3"), "ee")
    sched = kinstack.MultiRateScheduler(kinstack.TaskPriority(robot, [kinstack.tasks.Position([0.5, 0.5, 0.0])]), 10.0, 100.0)
    gc.collect()
    for _ in range(20):
        z = sched.step(np.zeros(6), np.array([0.1, 0.2, 0.3]))
    assert np.isfinite(z).all() and sched.controller.tasks[0].name


def test_the_loop_keeps_the_series_it_writes_into():
    # ClosedLoop used to keep raw pointers into the dict's arrays: replacing an entry freed the
    # array under it (SIGSEGV). It holds the arrays themselves now.
    out = in_child(
        """
        import gc
        import numpy as np
        from kinstack import scenario as S, sim
        from kinstack._core import sim as C

        sc = S.load("obstacle")
        plant = sc.base.plant
        steps, sub = 200, 10
        sizes = {"n_joints": sc.robot.n_joints, "dof": sc.robot.dof, "n_tasks": len(sc.controller.tasks),
                 "n_obstacles": 1, "n_actuators": plant.n_actuators}
        arrays = {}
        for name, (cols, dtype) in sim._SERIES.items():
            tail = (sizes[cols],) if isinstance(cols, str) else cols
            arrays[name] = np.zeros((steps, *tail), dtype=dtype)
        goal = np.eye(4).reshape(16).copy()
        goal[[3, 7, 11]] = sc.goals[0]
        loop = C.ClosedLoop(sc.controller, sc.eta0, sc.q0, steps, sc.control_rate, sub, arrays, sc.goal_task,
                            goal.reshape(1, 16), [True], sc.tolerance, None)
        for k in list(arrays):
            if k != "actuators":
                arrays[k] = np.full_like(arrays[k], 7)  # every entry replaced: the old arrays dropped
        gc.collect()
        junk = [np.ones(64) for _ in range(20000)]  # reuse of freed memory, if it were freed
        loop.run(plant, 0, steps, arrays)
        replaced = [k for k in arrays if k != "actuators" and not (arrays[k] == np.full_like(arrays[k], 7)).all()]
        print("ok", replaced)
        """
    )
    assert out.strip() == "ok []"


@pytest.mark.parametrize("call", [
    lambda r, c, eta, q: c.update(eta + 0j, q),
    lambda r, c, eta, q: c.update(eta, q + 1j),
    lambda r, c, eta, q: c.update(list(eta[:5]) + [1j], q),
    lambda r, c, eta, q: r.ee_pose(eta, q.astype(complex)),
    lambda r, c, eta, q: kinstack.tasks.Position([0.1, 0.2, 0.3j]),
])
def test_complex_numbers_are_refused_not_truncated(call):
    robot = kinstack.Robot.from_urdf(urdf_path("planar3"), "ee")
    ctrl = kinstack.TaskPriority(robot, [kinstack.tasks.Position([0.5, 0.5, 0.0])])
    with pytest.raises(kinstack.InvalidArgumentError, match="expected real numbers, received complex values"):
        call(robot, ctrl, np.zeros(6), np.array([0.1, 0.2, 0.3]))


def test_a_custom_tasks_complex_jacobian_is_refused():
    robot = kinstack.Robot.from_urdf(urdf_path("planar3"), "ee")

    class Complex(kinstack.tasks.Task):
        def __init__(self):
            super().__init__(1, "complex")

        def compute(self, state):
            return state.J_world_tip[2:3] * (1 + 1j), np.array([0.0]), 1.0

    ctrl = kinstack.TaskPriority(robot, [Complex()])
    with pytest.raises(kinstack.InvalidArgumentError, match="complex"):
        ctrl.update(np.zeros(6), np.zeros(3))


def test_an_integration_that_overflows_is_an_error_not_nan():
    robot = kinstack.Robot.from_urdf(urdf_path("girona500_arm"), "ee", base="girona500")
    eta, q, zeta = np.zeros(6), np.zeros(robot.n_joints), np.ones(robot.dof)
    with pytest.raises(kinstack.NonFiniteError, match=r"integrate: the state after dt = 1e\+300 s is not finite"):
        robot.integrate(eta, q, zeta, 1e300)
    with pytest.raises(kinstack.InvalidArgumentError, match="dt must be finite"):
        robot.integrate(eta, q, zeta, float("inf"))
    eta1, q1 = robot.integrate(eta, q, zeta, 0.01)
    assert np.isfinite(eta1).all() and np.allclose(q1, 0.01)


def test_a_report_before_any_update_is_an_error():
    robot = kinstack.Robot.from_urdf(urdf_path("planar3"), "ee")
    ctrl = kinstack.TaskPriority(robot, [kinstack.tasks.Position([0.5, 0.5, 0.0])])
    with pytest.raises(kinstack.InvalidArgumentError, match="no update has run yet"):
        ctrl.report()
    ctrl.update(np.zeros(6), np.array([0.1, 0.2, 0.3]))
    assert ctrl.report()[0].rank == 2
    ctrl.reset()
    with pytest.raises(kinstack.InvalidArgumentError, match="no update has run yet"):
        ctrl.report()


@pytest.mark.parametrize("make, name", [
    (lambda: kinstack.Sphere(0.05, frame="bluerov2"), "bluerov2:sphere"),
    (lambda: kinstack.Sphere(0.05, frame=3), "#3:sphere"),
    (lambda: kinstack.Capsule(0.05, [0, 0, 0], [1, 0, 0], frame="link2"), "link2:capsule"),
    (lambda: kinstack.Sphere(0.05), "sphere"),
    (lambda: kinstack.Sphere(0.05, frame="a", name="mine"), "mine"),
])
def test_a_body_shape_is_named_after_its_link(make, name):
    # The default name used to say "tip:" for any link (the frame was moved out before it was read).
    assert make().name == name
