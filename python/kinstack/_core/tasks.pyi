"""
Tasks of the priority stack: equality tasks and set tasks.
"""
from __future__ import annotations
import kinstack._core
import numpy
import numpy.typing
import typing
__all__: list[str] = ['Altitude', 'AxisAlignment', 'BaseHeading', 'BasePosition', 'Clearance', 'EqualityTask', 'FieldOfView', 'HorizontalAttitude', 'JointLimit', 'JointPosition', 'Manipulability', 'Obstacle', 'Orientation', 'Pose', 'Position', 'Posture', 'Reach', 'ScalarSetTask', 'Task', 'ToolAxisTilt']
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
    
    ``compute(state)`` gets a :class:`kinstack.KinematicsData` and returns ``(J, xdot, a)`` or
    ``(J, xdot, a, error)`` with ``J`` of shape ``(dim, dof)``, ``xdot`` ``(dim,)`` and the
    activation ``a`` (0 skips the task).
    """
    @staticmethod
    def __new__(*args, **kwargs):
        """
        Refused: create the object by calling its class (see the class's docstring).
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
    def damper_band(self) -> float:
        """
        The damper's band [units of sigma]: the activation distance from the edge (NaN without dampers).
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
    def inequality_jacobian(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        Set tasks, ``solver='hqp'``: ``C`` of the damper rows ``lower <= C zeta <= upper`` after the last update, (rows, dof); empty for equality tasks.
        """
    @property
    def inequality_lower(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        The damper rows' lower bounds, ``(rate / band) (lower edge - sigma)`` (-inf for none).
        """
    @property
    def inequality_upper(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        The damper rows' upper bounds, ``(rate / band) (upper edge - sigma)`` (+inf for none).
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
    @staticmethod
    def __new__(*args, **kwargs):
        """
        Refused: create the object by calling its class (see the class's docstring).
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
        target: (3,) desired position [m], world frame.
        gain: K [1/s], >= 0.
        frame: the link whose point is controlled (a name or an index in ``Robot.frame_names``);
            default the tip.
        point: (3,) the controlled point in that frame's coordinates [m]; default its origin.
    """
    @staticmethod
    def __new__(*args, **kwargs):
        """
        Refused: create the object by calling its class (see the class's docstring).
        """
    def __init__(self, target: typing.Any, gain: typing.SupportsFloat | typing.SupportsIndex = 1.0, frame: typing.Any = None, point: typing.Any = None) -> None:
        ...
    @property
    def frame(self) -> str:
        ...
    @property
    def point(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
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
        target: (3, 3) desired rotation ``R_world_frame``.
        gain: K [1/s], >= 0.
        frame: the link whose orientation is controlled; default the tip.
    """
    @staticmethod
    def __new__(*args, **kwargs):
        """
        Refused: create the object by calling its class (see the class's docstring).
        """
    def __init__(self, target: typing.Any, gain: typing.SupportsFloat | typing.SupportsIndex = 1.0, frame: typing.Any = None) -> None:
        ...
    @property
    def frame(self) -> str:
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
        target: (4, 4) desired ``T_world_frame`` (its translation: the point's position).
        gain: K [1/s], >= 0 (a (6,) array sets one gain per row via ``task.gain``).
        frame, point: the controlled link and point, as for :class:`Position`; default the tip's origin.
    """
    @staticmethod
    def __new__(*args, **kwargs):
        """
        Refused: create the object by calling its class (see the class's docstring).
        """
    def __init__(self, target: typing.Any, gain: typing.SupportsFloat | typing.SupportsIndex = 1.0, frame: typing.Any = None, point: typing.Any = None) -> None:
        ...
    @property
    def frame(self) -> str:
        ...
    @property
    def point(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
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
    @staticmethod
    def __new__(*args, **kwargs):
        """
        Refused: create the object by calling its class (see the class's docstring).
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
class Posture(EqualityTask):
    """
    The arm's posture: all arm joints, n_joints rows: ``sigma = q``, ``J = [0 | I]``, error
    ``target - q``.
    
    Args:
        target: (n_joints,) desired joint positions [rad or m].
        gain: K [1/s], >= 0.
    """
    @staticmethod
    def __new__(*args, **kwargs):
        """
        Refused: create the object by calling its class (see the class's docstring).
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
    @staticmethod
    def __new__(*args, **kwargs):
        """
        Refused: create the object by calling its class (see the class's docstring).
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
    @staticmethod
    def __new__(*args, **kwargs):
        """
        Refused: create the object by calling its class (see the class's docstring).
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
        hold: hold the boundary instead of pushing back: armed by the same hysteresis, the task
            stops the joint (``xdot = 0``) only when the command without it would move the joint
            further towards the limit, and lets it go as soon as the tasks below move it away. A
            lower task pushing against the limit then finds the joint at rest at the activation
            threshold, where the push-back makes the discrete mode cycle between the thresholds
            (README, "Smooth task switching"). Beyond the limit it pushes back at ``rate``. Costs
            one more solve per holding task whose boundary the command would cross. Not blended by
            continuous switching (it is on or off).
    """
    @staticmethod
    def __new__(*args, **kwargs):
        """
        Refused: create the object by calling its class (see the class's docstring).
        """
    def __init__(self, joint: typing.Any, activation: typing.SupportsFloat | typing.SupportsIndex, deactivation: typing.SupportsFloat | typing.SupportsIndex, lower: typing.SupportsFloat | typing.SupportsIndex | None = None, upper: typing.SupportsFloat | typing.SupportsIndex | None = None, rate: typing.SupportsFloat | typing.SupportsIndex = 1.0, hold: bool = False) -> None:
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
    def hold(self) -> bool:
        """
        Holds the boundary instead of pushing back (see above).
        """
    @hold.setter
    def hold(self, arg1: bool) -> None:
        ...
    @property
    def hold_direction(self) -> float:
        """
        +1 (-1) while armed to keep q from decreasing (increasing), 0 otherwise.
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
    
    With ``d = norm(p_tip - center)`` and ``n = (p_tip - center) / d``, the task switches on when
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
    @staticmethod
    def __new__(*args, **kwargs):
        """
        Refused: create the object by calling its class (see the class's docstring).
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
        ``norm(p_tip - center)`` after the last update [m].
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
class ScalarSetTask(Task):
    """
    Base of the one-row set tasks that keep a scalar ``sigma`` on one side of a limit.
    
    ``J`` is ``dsigma/dt`` per unit of zeta. A lower bound (``sigma >= limit``) is held with
    ``xdot = +rate``, an upper bound (``sigma <= limit``) with ``xdot = -rate``. Hysteresis: a lower
    bound switches on at ``sigma <= activation`` and off at ``sigma >= deactivation``
    (``limit < activation < deactivation``); an upper bound on at ``sigma >= activation`` and off at
    ``sigma <= deactivation`` (``deactivation < activation < limit``). ``error`` is the margin to the
    limit (>= 0 inside the safe set).
    """
    @staticmethod
    def __new__(*args, **kwargs):
        """
        Refused: create the object by calling its class (see the class's docstring).
        """
    @property
    def activation_threshold(self) -> float:
        ...
    @property
    def bound(self) -> str:
        ...
    @property
    def deactivation_threshold(self) -> float:
        ...
    @property
    def limit(self) -> float:
        ...
    @property
    def rate(self) -> float:
        """
        Speed of sigma away from the limit, > 0.
        """
    @rate.setter
    def rate(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def state(self) -> int:
        """
        Hysteresis state: 0 or 1.
        """
    @property
    def value(self) -> float:
        """
        sigma after the last update.
        """
class Clearance(ScalarSetTask):
    """
    Keeps a robot body clear of an obstacle: ``sigma = d``, the signed surface-to-surface distance
    [m] (exact closest points of the two cores minus the radii; < 0 in contact), kept >= 0.
    
    One row: ``J = n^T (J_pA - J_pB)`` with ``pA``, ``pB`` the witness points of the closest pair and
    ``n`` the unit direction from the obstacle to the body (``J_pB = 0`` for a world obstacle),
    ``xdot = rate`` [m/s]. On at ``d <= activation``, off at ``d >= deactivation``
    (``0 < activation < deactivation``) [m].
    
    Args:
        body: a :class:`kinstack.Sphere` or :class:`kinstack.Capsule` carried by a robot link.
        obstacle: a world Sphere, Capsule or Plane, or another robot body (self-collision).
        activation, deactivation: [m].
        rate: separation speed while active [m/s], > 0.
    """
    @staticmethod
    def __new__(*args, **kwargs):
        """
        Refused: create the object by calling its class (see the class's docstring).
        """
    def __init__(self, body: kinstack._core.Shape, obstacle: kinstack._core.Shape, activation: typing.SupportsFloat | typing.SupportsIndex, deactivation: typing.SupportsFloat | typing.SupportsIndex, rate: typing.SupportsFloat | typing.SupportsIndex = 1.0) -> None:
        ...
    @property
    def body(self) -> kinstack._core.Shape:
        ...
    @property
    def distance(self) -> float:
        """
        Signed surface distance of the last update [m].
        """
    @property
    def normal(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        Unit direction from the obstacle to the body (world) of the last update.
        """
    @property
    def obstacle(self) -> kinstack._core.Shape:
        ...
    @property
    def witness_points(self) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]]:
        """
        Closest points (on the body, on the obstacle), world [m], of the last update.
        """
class Altitude(ScalarSetTask):
    """
    Keeps a body above the seabed: ``sigma = h = n . p - offset`` [m], the height of the point ``p``
    (default: the vehicle body origin) above the seabed plane ``(n, offset)``, kept >= ``minimum``.
    
    One row: ``J = n^T J_p``, ``xdot = rate`` [m/s]. On at ``h <= activation``, off at
    ``h >= deactivation`` (``minimum < activation < deactivation``) [m]. The seabed is a shared
    :class:`kinstack.Plane` (default ``z = 0``, normal ``+z``); :meth:`set_measured_altitude` moves
    it at the next update so that the point is the measured height above it.
    
    Args:
        minimum, activation, deactivation: [m].
        rate: [m/s], > 0.
        body: the link carrying the point (default the root link: the vehicle body).
        point: (3,) in that link's coordinates [m] (default its origin).
        seabed: a :class:`kinstack.Plane`, shared with other tasks if wanted.
    """
    @staticmethod
    def __new__(*args, **kwargs):
        """
        Refused: create the object by calling its class (see the class's docstring).
        """
    def __init__(self, minimum: typing.SupportsFloat | typing.SupportsIndex, activation: typing.SupportsFloat | typing.SupportsIndex, deactivation: typing.SupportsFloat | typing.SupportsIndex, rate: typing.SupportsFloat | typing.SupportsIndex = 1.0, body: typing.Any = None, point: typing.Any = None, seabed: kinstack._core.Plane = None) -> None:
        ...
    def set_measured_altitude(self, altitude: typing.SupportsFloat | typing.SupportsIndex) -> None:
        """
        An altimeter reading [m], applied to the seabed plane at the next update.
        """
    @property
    def seabed(self) -> kinstack._core.Plane:
        ...
class ToolAxisTilt(ScalarSetTask):
    """
    Keeps an axis of a link within ``max_angle`` of a world direction: ``sigma = theta`` [rad], the
    angle between ``c = R_world_frame @ axis`` and ``direction``.
    
    One row: with ``u = (c x d) / |c x d|``, ``J = -u^T J_w(frame)``, ``xdot = -rate`` [rad/s]. On at
    ``theta >= activation``, off at ``theta <= deactivation`` (``deactivation < activation <
    max_angle``) [rad]. Rotation about the axis stays free.
    
    Args:
        max_angle, activation, deactivation: [rad], in [0, pi].
        rate: [rad/s], > 0.
        frame: the link (default the tip).
        axis: (3,) in the frame's coordinates (default z).
        direction: (3,) world direction (default down, -z).
    """
    @staticmethod
    def __new__(*args, **kwargs):
        """
        Refused: create the object by calling its class (see the class's docstring).
        """
    def __init__(self, max_angle: typing.SupportsFloat | typing.SupportsIndex, activation: typing.SupportsFloat | typing.SupportsIndex, deactivation: typing.SupportsFloat | typing.SupportsIndex, rate: typing.SupportsFloat | typing.SupportsIndex = 1.0, frame: typing.Any = None, axis: typing.Any = None, direction: typing.Any = None) -> None:
        ...
    @property
    def axis(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @property
    def direction(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @direction.setter
    def direction(self, arg1: typing.Any) -> None:
        ...
class HorizontalAttitude(ToolAxisTilt):
    """
    Keeps the vehicle level: ``sigma`` = the angle between the body z axis and the world vertical
    [rad], kept <= ``max_tilt`` (a :class:`ToolAxisTilt` on the root link, axis z, direction +z).
    Only for bases whose roll and pitch are controlled (an error naming the base axes otherwise).
    
    Args:
        max_tilt, activation, deactivation: [rad] (``deactivation < activation < max_tilt``).
        rate: [rad/s], > 0.
    """
    @staticmethod
    def __new__(*args, **kwargs):
        """
        Refused: create the object by calling its class (see the class's docstring).
        """
    def __init__(self, max_tilt: typing.SupportsFloat | typing.SupportsIndex, activation: typing.SupportsFloat | typing.SupportsIndex, deactivation: typing.SupportsFloat | typing.SupportsIndex, rate: typing.SupportsFloat | typing.SupportsIndex = 1.0) -> None:
        ...
class Manipulability(ScalarSetTask):
    """
    Keeps the arm away from singular poses: ``sigma = mu = sqrt(det(J_a J_a^T))``, with ``J_a`` the arm
    columns of the tip Jacobian (its position rows, ``rows="position"``: mu in m^3; or all six,
    ``rows="full"``), kept >= ``minimum``.
    
    One row: the analytic gradient ``dmu/dq`` (from the SVD of ``J_a`` and the analytic derivative of
    the geometric Jacobian; zero base columns, since the base does not change mu), ``xdot = rate``.
    On at ``mu <= activation``, off at ``mu >= deactivation`` (``minimum < activation <
    deactivation``).
    """
    @staticmethod
    def __new__(*args, **kwargs):
        """
        Refused: create the object by calling its class (see the class's docstring).
        """
    def __init__(self, minimum: typing.SupportsFloat | typing.SupportsIndex, activation: typing.SupportsFloat | typing.SupportsIndex, deactivation: typing.SupportsFloat | typing.SupportsIndex, rate: typing.SupportsFloat | typing.SupportsIndex = 1.0, rows: str = 'position') -> None:
        ...
    @property
    def rows(self) -> str:
        ...
class FieldOfView(ScalarSetTask):
    """
    Keeps a world point in a camera's view cone: ``sigma = phi`` [rad], the angle between the optical
    axis ``c = R_world_frame @ axis`` and the line of sight ``r = target - p`` (``p`` the frame's
    origin), kept <= ``max_angle``.
    
    One row: with ``u = (c x r^) / sin(phi)``, ``w = r^ x u``, ``J = -u^T J_w + w^T J_v / |r|``,
    ``xdot = -rate`` [rad/s]. On at ``phi >= activation``, off at ``phi <= deactivation``
    (``deactivation < activation < max_angle``) [rad].
    
    Args:
        frame: the camera's link (name or index).
        axis: (3,) optical axis in the frame's coordinates.
        target: (3,) world point [m]; ``task.target = ...`` moves it.
        max_angle, activation, deactivation: [rad], in [0, pi].
        rate: [rad/s], > 0.
    """
    @staticmethod
    def __new__(*args, **kwargs):
        """
        Refused: create the object by calling its class (see the class's docstring).
        """
    def __init__(self, frame: typing.Any, axis: typing.Any, target: typing.Any, max_angle: typing.SupportsFloat | typing.SupportsIndex, activation: typing.SupportsFloat | typing.SupportsIndex, deactivation: typing.SupportsFloat | typing.SupportsIndex, rate: typing.SupportsFloat | typing.SupportsIndex = 1.0) -> None:
        ...
    @property
    def axis(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @property
    def frame_index(self) -> int:
        """
        The camera's frame index once bound, -1 before.
        """
    @property
    def target(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @target.setter
    def target(self, arg1: typing.Any) -> None:
        ...
class Reach(ScalarSetTask):
    """
    Keeps the vehicle within the arm's reach of a work point: ``sigma = rho`` [m], the horizontal
    distance from the body origin to ``target``, kept <= ``max_distance``.
    
    One row: with ``h`` the unit horizontal direction from the body to the target,
    ``J = -h^T J_v(body origin)``, ``xdot = -rate`` [m/s]. On at ``rho >= activation``, off at
    ``rho <= deactivation`` (``deactivation < activation < max_distance``) [m]. Needs a controlled x
    or y base axis.
    """
    @staticmethod
    def __new__(*args, **kwargs):
        """
        Refused: create the object by calling its class (see the class's docstring).
        """
    def __init__(self, target: typing.Any, max_distance: typing.SupportsFloat | typing.SupportsIndex, activation: typing.SupportsFloat | typing.SupportsIndex, deactivation: typing.SupportsFloat | typing.SupportsIndex, rate: typing.SupportsFloat | typing.SupportsIndex = 1.0) -> None:
        ...
    @property
    def target(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @target.setter
    def target(self, arg1: typing.Any) -> None:
        ...
class AxisAlignment(EqualityTask):
    """
    Equality task, 2 rows: an axis of a link points along a world direction, the rotation about it
    left free (a gripper pointing down).
    
    With ``c = R_world_frame @ axis`` and ``(u1, u2)`` an orthonormal basis normal to ``c``:
    ``J = [u1^T; u2^T] J_w(frame)``, error = ``[u1; u2] . theta (c x d)/|c x d|`` [rad] (the
    rotation vector taking ``c`` to ``d``), ``xdot = feedforward + gain * error``.
    
    Args:
        axis: (3,) in the frame's coordinates.
        direction: (3,) world direction.
        gain: K [1/s], >= 0.
        frame: the link (default the tip).
    """
    @staticmethod
    def __new__(*args, **kwargs):
        """
        Refused: create the object by calling its class (see the class's docstring).
        """
    def __init__(self, axis: typing.Any, direction: typing.Any, gain: typing.SupportsFloat | typing.SupportsIndex = 1.0, frame: typing.Any = None) -> None:
        ...
    @property
    def angle(self) -> float:
        """
        Angle between the axis and the direction [rad], last update.
        """
    @property
    def axis(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @property
    def direction(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @direction.setter
    def direction(self, arg1: typing.Any) -> None:
        ...
