"""
Tasks of the priority stack: equality tasks and set tasks.
"""
from __future__ import annotations
import numpy
import numpy.typing
import typing
__all__: list[str] = ['BaseHeading', 'BasePosition', 'Configuration', 'EqualityTask', 'JointLimit', 'JointPosition', 'Obstacle', 'Orientation', 'Pose', 'Position', 'Task']
class Task:
    """
    Base of every task. Subclass it in Python to prototype a task::
    
        class Altitude(kinstack.tasks.Task):
            def __init__(self, z, gain=1.0):
                super().__init__(dim=1, name="altitude")
                self.z, self.gain = z, gain
            def compute(self, state):
                J = state.J_world_tip[2:3]             # (1, dof)
                err = self.z - state.T_world_tip[2, 3]
                return J, np.array([self.gain * err]), 1.0
    
    ``compute(state)`` gets a :class:`kinstack.KinematicsState` and returns ``(J, xdot, a)`` or
    ``(J, xdot, a, error)`` with ``J`` of shape ``(dim, dof)``, ``xdot`` ``(dim,)`` and the
    activation ``a`` (0 skips the task).
    """
    def __init__(self, dim: typing.SupportsInt | typing.SupportsIndex, name: str = 'custom', kind: str = 'equality') -> None:
        ...
    def reset(self) -> None:
        """
        Clear internal (hysteresis) state.
        """
    @property
    def activation(self) -> float:
        """
        Activation after the last update.
        """
    @property
    def desired_velocity(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        xdot after the last update.
        """
    @property
    def dim(self) -> int:
        """
        Number of rows (0 until bound if it depends on the robot).
        """
    @property
    def error(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        Equality tasks: sigma_d - sigma. Set tasks: distance to the border of the safe set.
        """
    @property
    def jacobian(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        J after the last update, (dim, dof).
        """
    @property
    def kind(self) -> str:
        ...
    @property
    def name(self) -> str:
        """
        Name used in logs and plots.
        """
    @name.setter
    def name(self, arg1: str) -> None:
        ...
class EqualityTask(Task):
    """
    Base of the equality tasks: xdot = feedforward + K * error.
    """
    @property
    def feedforward(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        Feed-forward task velocity sigma_dot_d (dim,).
        """
    @feedforward.setter
    def feedforward(self, arg1: typing.Any) -> None:
        ...
    @property
    def gain(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        Gain K [1/s] per row, >= 0 (a number sets every row).
        """
    @gain.setter
    def gain(self, arg1: typing.Any) -> None:
        ...
class Position(EqualityTask):
    """
    Tip position in the world, 3 rows.
    
    ``sigma = p_tip`` [m] (world axes), ``J`` = linear rows of ``J_world_tip``,
    ``xdot = feedforward + gain * (target - p_tip)``.
    
    Args:
        target: (3,) desired tip position [m], world frame.
        gain: K [1/s], >= 0.
    """
    def __init__(self, target: typing.Any, gain: typing.SupportsFloat | typing.SupportsIndex = 1.0) -> None:
        ...
    @property
    def target(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        (3,) [m], world frame.
        """
    @target.setter
    def target(self, arg1: typing.Any) -> None:
        ...
class Orientation(EqualityTask):
    """
    Tip orientation, 3 rows: ``J`` = angular rows of ``J_world_tip``; the error is the rotation vector
    of ``R_target @ R_tip.T`` [rad] in world axes.
    
    Args:
        target: (3, 3) desired rotation ``R_world_tip``.
        gain: K [1/s], >= 0.
    """
    def __init__(self, target: typing.Any, gain: typing.SupportsFloat | typing.SupportsIndex = 1.0) -> None:
        ...
    @property
    def target(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
        ...
    @target.setter
    def target(self, arg1: typing.Any) -> None:
        ...
class Pose(EqualityTask):
    """
    Tip pose, 6 rows ``[position; orientation]``: ``J = J_world_tip``; error =
    ``[target_p - p_tip [m]; rotation vector of R_target R_tip^T [rad]]`` in world axes.
    
    Args:
        target: (4, 4) desired ``T_world_tip``.
        gain: K [1/s], >= 0 (a (6,) array sets one gain per row via ``task.gain``).
    """
    def __init__(self, target: typing.Any, gain: typing.SupportsFloat | typing.SupportsIndex = 1.0) -> None:
        ...
    @property
    def target(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
        ...
    @target.setter
    def target(self, arg1: typing.Any) -> None:
        ...
class JointPosition(EqualityTask):
    """
    One arm joint, 1 row: ``sigma = q_j``, ``J = e_(n_base + j)``.
    
    Args:
        joint: index in q or URDF joint name (checked when the controller is built).
        target: desired position [rad or m].
        gain: K [1/s], >= 0.
    """
    def __init__(self, joint: typing.Any, target: typing.SupportsFloat | typing.SupportsIndex, gain: typing.SupportsFloat | typing.SupportsIndex = 1.0) -> None:
        ...
    @property
    def joint_index(self) -> int:
        """
        Index in q (-1 until bound).
        """
    @property
    def target(self) -> float:
        ...
    @target.setter
    def target(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class Configuration(EqualityTask):
    """
    All arm joints, n_joints rows: ``sigma = q``, ``J = [0 | I]``.
    
    Args:
        target: (n_joints,) desired joint positions [rad or m].
        gain: K [1/s], >= 0.
    """
    def __init__(self, target: typing.Any, gain: typing.SupportsFloat | typing.SupportsIndex = 1.0) -> None:
        ...
    @property
    def target(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @target.setter
    def target(self, arg1: typing.Any) -> None:
        ...
class BasePosition(EqualityTask):
    """
    Base position in the world, 3 rows: ``sigma = eta[:3]`` [m]; only the controlled linear axes
    have non-zero columns (``R_world_body[:, k]``); uncontrollable components are left alone.
    
    Args:
        target: (3,) desired base position [m], world frame.
        gain: K [1/s], >= 0.
    """
    def __init__(self, target: typing.Any, gain: typing.SupportsFloat | typing.SupportsIndex = 1.0) -> None:
        ...
    @property
    def target(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @target.setter
    def target(self, arg1: typing.Any) -> None:
        ...
class BaseHeading(EqualityTask):
    """
    Base yaw, 1 row: ``sigma = eta[5]``, ``J = e_yaw``; the error is wrapped to (-pi, pi].
    
    Args:
        target: desired yaw [rad].
        gain: K [1/s], >= 0.
    """
    def __init__(self, target: typing.SupportsFloat | typing.SupportsIndex, gain: typing.SupportsFloat | typing.SupportsIndex = 1.0) -> None:
        ...
    @property
    def target(self) -> float:
        ...
    @target.setter
    def target(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class JointLimit(Task):
    """
    Joint-limit set task (lecture 4, section 1.2), 1 row: ``J = e_(n_base + j)``, ``xdot = rate``.
    
    The activation follows the lecture's hysteresis: ``a = -1`` once ``q >= upper - activation``,
    ``a = +1`` once ``q <= lower + activation``, back to 0 only when ``q <= upper - deactivation``
    (resp. ``q >= lower + deactivation``). Put joint limits at the top of the stack.
    
    Args:
        joint: index in q or URDF joint name.
        activation: alpha [rad or m], distance from the limit at which the task switches on, >= 0.
        deactivation: delta [rad or m] > alpha, distance at which it switches off (no chatter).
        lower, upper: limits [rad or m]; default: the robot's (required for continuous joints).
        rate: desired joint speed away from the limit [rad/s or m/s], > 0 (the lecture's 1).
    """
    def __init__(self, joint: typing.Any, activation: typing.SupportsFloat | typing.SupportsIndex, deactivation: typing.SupportsFloat | typing.SupportsIndex, lower: typing.SupportsFloat | typing.SupportsIndex | None = None, upper: typing.SupportsFloat | typing.SupportsIndex | None = None, rate: typing.SupportsFloat | typing.SupportsIndex = 1.0) -> None:
        ...
    @property
    def activation_threshold(self) -> float:
        """
        alpha [rad or m] (NaN until bound).
        """
    @property
    def deactivation_threshold(self) -> float:
        """
        delta [rad or m] (NaN until bound).
        """
    @property
    def joint_index(self) -> int:
        ...
    @property
    def lower(self) -> float:
        ...
    @property
    def rate(self) -> float:
        ...
    @rate.setter
    def rate(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def state(self) -> int:
        """
        Hysteresis state: -1, 0 or +1.
        """
    @property
    def upper(self) -> float:
        ...
class Obstacle(Task):
    """
    Sphere obstacle avoidance set task (lecture 4, section 1.3) for the tip.
    
    With ``d = |p_tip - center|`` and ``n = (p_tip - center) / d``, the task switches on when
    ``d <= activation`` and off when ``d >= deactivation`` (``radius < activation < deactivation``).
    
    * three-row form (default, the lecture's): ``J = J_v`` (linear rows of ``J_world_tip``),
      ``xdot = rate * n``. It dictates the whole tip velocity while active.
    * one-row form (``one_row=True``): ``J = n^T J_v``, ``xdot = rate``. Only the approach speed is
      fixed; tangential motion stays free for lower tasks, so the tip slides around the sphere
      towards the goal. Prefer it when the obstacle lies between the tip and the goal.
    
    Args:
        center: (3,) sphere centre [m], world frame.
        radius: sphere radius [m], >= 0.
        activation, deactivation: distances from the centre [m].
        rate: speed away from the centre while active [m/s], > 0.
        one_row: use the one-row (gradient) form.
    """
    def __init__(self, center: typing.Any, radius: typing.SupportsFloat | typing.SupportsIndex, activation: typing.SupportsFloat | typing.SupportsIndex, deactivation: typing.SupportsFloat | typing.SupportsIndex, rate: typing.SupportsFloat | typing.SupportsIndex = 1.0, one_row: bool = False) -> None:
        ...
    @property
    def activation_distance(self) -> float:
        """
        Distance from the centre at which the task switches on [m].
        """
    @property
    def center(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @center.setter
    def center(self, arg1: typing.Any) -> None:
        ...
    @property
    def deactivation_distance(self) -> float:
        """
        Distance from the centre at which the task switches off [m].
        """
    @property
    def distance(self) -> float:
        """
        |p_tip - center| after the last update [m].
        """
    @property
    def one_row(self) -> bool:
        ...
    @property
    def radius(self) -> float:
        ...
    @property
    def rate(self) -> float:
        ...
    @rate.setter
    def rate(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def state(self) -> int:
        """
        Hysteresis state: 0 or 1.
        """
