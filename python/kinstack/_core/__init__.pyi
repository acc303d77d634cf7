"""
kinstack native core: robot models, kinematics and the task-priority solver.
"""
from __future__ import annotations
import collections.abc
from kinstack import Error
from kinstack import FileError
from kinstack import InvalidArgumentError
from kinstack import ModelError
from kinstack import NonFiniteError
from kinstack import ShapeError
import numpy
import numpy.typing
import typing
from . import tasks
from . import sim
from . import cdr
__all__: list[str] = ['Batch', 'Capsule', 'CommandCycle', 'Error', 'FileError', 'HierarchicalSolver', 'InvalidArgumentError', 'KinematicsData', 'LevelReport', 'ModelError', 'MultiRateScheduler', 'NonFiniteError', 'Plane', 'Robot', 'Shape', 'ShapeError', 'Sphere', 'TaskPriority', 'align_z', 'cdr', 'exp_so3', 'export_model_header', 'integrate_pose', 'log_so3', 'quaternion_wxyz', 'rotation_from_wxyz', 'rotation_rpy', 'rpy_from_rotation', 'rpy_rates_to_body_rates', 'sim', 'solve', 'tasks']
class Robot:
    """
    A vehicle-manipulator system: an immutable chain model plus its own kinematics workspace.
    
    Frames and conventions (see README, "Conventions"):
    
    * ``eta = [x, y, z, roll, pitch, yaw]`` is the pose of the base body frame {B} in the world
      frame {W}, in [m] and [rad], with ``R_world_body = Rz(yaw) @ Ry(pitch) @ Rx(roll)``.
    * ``q`` holds the arm joint positions in chain order, [rad] (revolute) or [m] (prismatic).
    * ``zeta = [base rates in base_axes order; joint rates]`` is the quasi-velocity vector of length
      ``dof``: yaw, pitch and roll rates [rad/s] (rates of the RPY angles), then the body-frame linear
      velocities v_x, v_y, v_z [m/s], only for the controlled axes, then the joint rates.
    
    Build one with :meth:`from_urdf` or :meth:`from_dh`.
    """
    @staticmethod
    def __new__(*args, **kwargs):
        """
        Refused: create the object by calling its class (see the class's docstring).
        """
    @staticmethod
    def from_dh(dh: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], base: typing.Any = 'fixed', mount: typing.Any = None, limits: typing.Any = None) -> Robot:
        """
        An all-revolute arm from standard Denavit-Hartenberg parameters.
        
        Args:
            dh: ``(n, 4)`` rows ``(d [m], theta_offset [rad], a [m], alpha [rad])``; link ``i`` is
                ``Tz(d) Rz(q_i + theta_offset) Tx(a) Rx(alpha)``, as in the lecture.
            base: base preset or axes, as in :meth:`from_urdf`.
            mount: ``4x4`` transform ``B_T_0`` from the body frame to the arm's base frame
                (default: identity).
            limits: ``(n, 2)`` joint limits ``[lower, upper]`` [rad]; default unlimited.
        
        Joints are named ``joint1`` ... ``jointn``; the tip is called ``ee``.
        """
    @staticmethod
    def from_urdf(path: typing.Any, tip: str, root: typing.Any = None, base: typing.Any = 'fixed', mount: typing.Any = None) -> typing.Any:
        """
        Load the chain from link ``root`` to link ``tip`` of a URDF file.
        
        Args:
            path: URDF file (str or os.PathLike); a regular file of at most 64 MiB. Visual and collision
                geometry is ignored, so meshes need not exist.
            tip: the end-effector link; its origin is the point whose velocity the Jacobian gives.
            root: first link of the chain (default: the URDF's root link, taken as the body frame {B}).
            base: a preset (``"fixed"``, ``"unicycle"``, ``"planar"``, ``"girona500"``, ``"floating"``)
                or a sequence of controlled base axes in canonical order, a subset of
                ``("yaw", "pitch", "roll", "x", "y", "z")``.
            mount: ``4x4`` transform ``B_T_root``: the pose of the URDF's root link in the body frame,
                to put an arm URDF on a vehicle without editing it (default: the root link is the body
                frame). With a mount, ``frame_names[0]`` is ``"body"``, the vehicle body itself.
        
        Raises:
            FileError: the file is missing, unreadable, a directory, not a regular file or too large.
            ModelError: malformed or too deeply nested XML, joints that do not form a tree (a link
                joined to itself, a link with two parents, a cycle), unknown link, unsupported joint on
                the chain, no degree of freedom.
            InvalidArgumentError: unknown base preset or axis.
        """
    @staticmethod
    def from_urdf_string(xml: str, tip: str, root: typing.Any = None, base: typing.Any = 'fixed', mount: typing.Any = None) -> typing.Any:
        """
        As :meth:`from_urdf`, from the URDF's XML text.
        """
    def __repr__(self) -> str:
        ...
    def ee_pose(self, eta: numpy.typing.ArrayLike, q: numpy.typing.ArrayLike) -> numpy.typing.NDArray[numpy.float64]:
        """
        Pose of the tip link in the world frame.
        
        Args:
            eta: ``(6,)`` base pose ``[x, y, z, roll, pitch, yaw]`` [m, rad].
            q: ``(n_joints,)`` joint positions [rad or m].
        
        Returns:
            ``(4, 4)`` homogeneous transform ``T_world_tip``.
        """
    def frame_index(self, frame: typing.Any) -> int:
        """
        Index of a frame (name or index) in ``frame_names`` (raises InvalidArgumentError listing them).
        """
    def frame_jacobian(self, eta: numpy.typing.ArrayLike, q: numpy.typing.ArrayLike, frame: typing.Any, point: typing.Any = None) -> numpy.typing.NDArray[numpy.float64]:
        """
        Geometric Jacobian of a point rigidly attached to a link frame.
        
        Args:
            eta, q: the state, as for :meth:`frame_pose`.
            frame: a link name or an index in :attr:`frame_names`.
            point: ``(3,)`` the point in the frame's coordinates [m]; default its origin.
        
        Returns:
            ``(6, dof)`` array ``J`` with ``[v; w] = J @ zeta``: the point's linear velocity [m/s] and
            the frame's angular velocity [rad/s], both in world axes (Pinocchio's
            ``LOCAL_WORLD_ALIGNED``). Joints after the frame have zero columns; the root link (vehicle
            body) has base columns only.
        """
    def frame_part(self, frame: typing.Any) -> int:
        """
        The rigid part that carries a frame: the index of the last arm joint before it, -1 for the vehicle body.
        """
    def frame_pose(self, eta: numpy.typing.ArrayLike, q: numpy.typing.ArrayLike, frame: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
        """
        Pose of a link frame in the world.
        
        Args:
            eta: ``(6,)`` base pose ``[x, y, z, roll, pitch, yaw]`` [m, rad].
            q: ``(n_joints,)`` joint positions [rad or m].
            frame: a link name or an index in :attr:`frame_names`.
        
        Returns:
            ``(4, 4)`` homogeneous transform ``T_world_frame``.
        """
    def integrate(self, eta: numpy.typing.ArrayLike, q: numpy.typing.ArrayLike, zeta: numpy.typing.ArrayLike, dt: typing.SupportsFloat | typing.SupportsIndex) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64]]:
        """
        The state after ``dt`` [s] of the constant command ``zeta`` (what the simulator does; Pink's
        ``Configuration.integrate_inplace``).
        
        The base quasi-velocities (rates of the controlled RPY angles [rad/s], body-frame linear
        velocities [m/s]; uncontrolled ones zero) become a body twist at the current roll and pitch,
        integrated exactly with the SE(3) exponential; yaw stays continuous; ``q' = q + qdot dt``.
        
        Returns:
            ``(eta, q)``: new ``(6,)`` and ``(n_joints,)`` arrays.
        """
    def jacobian(self, eta: numpy.typing.ArrayLike, q: numpy.typing.ArrayLike) -> numpy.typing.NDArray[numpy.float64]:
        """
        Geometric Jacobian of the tip.
        
        Returns:
            ``(6, dof)`` array ``J`` with ``[v; w] = J @ zeta``: ``v`` the linear velocity of the tip's
            origin [m/s] and ``w`` its angular velocity [rad/s], both in world axes.
        """
    def joint_index(self, name: str) -> int:
        """
        Index of the joint called ``name`` in q (raises InvalidArgumentError listing the names).
        """
    def link_points(self, eta: numpy.typing.ArrayLike, q: numpy.typing.ArrayLike) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]"]:
        """
        ``(n_joints + 2, 3)`` world positions [m]: body origin, each joint origin, tip (for drawing).
        """
    def velocity_limits(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        ``max_velocity`` per DOF, ``(dof,)``: inf for the base axes, then each joint's ``<limit
        velocity>`` [rad/s] or [m/s] from the URDF (inf where it gives none, or 0); all inf for a robot
        not loaded from a URDF. What ``TaskPriority(..., max_velocity="urdf")`` and a scenario's
        ``max_velocity = "urdf"`` bound the command by.
        """
    @property
    def base_axes(self) -> tuple:
        """
        Controlled base axes, in zeta order (a subset of yaw, pitch, roll, x, y, z).
        """
    @property
    def dof(self) -> int:
        """
        Length of zeta, n_base + n_joints.
        """
    @property
    def frame_names(self) -> list[str]:
        """
        Every link frame on the chain, in chain order: the root link (the vehicle body) first, the tip last.
        """
    @property
    def joint_limits(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 2]"]:
        """
        ``(n_joints, 2)`` array of [lower, upper] limits [rad] or [m]; -inf, inf for continuous joints.
        """
    @property
    def joint_names(self) -> list[str]:
        """
        Arm joint names in chain order.
        """
    @property
    def joint_types(self) -> list[str]:
        """
        Arm joint types in chain order: 'revolute' or 'prismatic'.
        """
    @property
    def n_base(self) -> int:
        """
        Number of controlled base axes.
        """
    @property
    def n_joints(self) -> int:
        """
        Number of movable arm joints.
        """
    @property
    def root_link(self) -> str:
        """
        First link of the chain.
        """
    @property
    def tip_link(self) -> str:
        """
        End-effector link.
        """
class Shape:
    """
    Base of the collision shapes used by :class:`kinstack.tasks.Clearance`: a core (point, segment
    or plane) swollen by a radius. A shape with ``frame=None`` is fixed in the world (world
    coordinates) and may be moved every cycle; with a frame (a link name or an index in
    ``Robot.frame_names``) it is a robot body, its points in that link's coordinates.
    """
    @staticmethod
    def __new__(*args, **kwargs):
        """
        Refused: create the object by calling its class (see the class's docstring).
        """
    def __repr__(self) -> str:
        ...
    @property
    def frame(self) -> typing.Any:
        """
        The carrying link (its name or index, as given), or None for a world shape.
        """
    @property
    def name(self) -> str:
        """
        Name used in task names, logs and plots.
        """
    @name.setter
    def name(self, arg1: str) -> None:
        ...
    @property
    def radius(self) -> float:
        """
        Radius [m] (0 for a plane).
        """
    @property
    def type(self) -> str:
        ...
class Sphere(Shape):
    """
    Sphere of ``radius`` [m] around ``point``.
    
    Args:
        radius: [m], >= 0.
        frame: None (fixed in the world; ``point`` in world coordinates) or the carrying link.
        point: ``(3,)`` centre [m], in the frame's coordinates (world for ``frame=None``).
        name: for task names and plots (default ``"<frame>:sphere"`` or ``"sphere"``).
    """
    @staticmethod
    def __new__(*args, **kwargs):
        """
        Refused: create the object by calling its class (see the class's docstring).
        """
    def __init__(self, radius: typing.SupportsFloat | typing.SupportsIndex, frame: typing.Any = None, point: typing.Any = None, name: typing.Any = None) -> None:
        ...
    def set_center(self, center: typing.Any) -> None:
        """
        Moves the sphere (e.g. from a sonar detection).
        """
    @property
    def center(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        (3,) centre [m] (frame coordinates, or world).
        """
    @center.setter
    def center(self, arg1: typing.Any) -> None:
        ...
    @property
    def radius(self) -> float:
        """
        Radius [m], >= 0.
        """
    @radius.setter
    def radius(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class Capsule(Shape):
    """
    Capsule: the points within ``radius`` [m] of the segment ``a``-``b`` (a link, a hull, a pipe).
    
    Args:
        radius: [m], >= 0.
        a, b: ``(3,)`` segment ends [m], in the frame's coordinates (world for ``frame=None``).
        frame: None (fixed in the world) or the carrying link.
        name: for task names and plots.
    """
    @staticmethod
    def __new__(*args, **kwargs):
        """
        Refused: create the object by calling its class (see the class's docstring).
        """
    def __init__(self, radius: typing.SupportsFloat | typing.SupportsIndex, a: typing.Any, b: typing.Any, frame: typing.Any = None, name: typing.Any = None) -> None:
        ...
    def set_segment(self, a: typing.Any, b: typing.Any) -> None:
        """
        Moves the segment.
        """
    @property
    def a(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @property
    def b(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @property
    def radius(self) -> float:
        """
        Radius [m], >= 0.
        """
    @radius.setter
    def radius(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class Plane(Shape):
    """
    A plane in the world (a seabed, a wall): the free side is ``normal . x >= offset``.
    
    Args:
        normal: ``(3,)`` non-zero (normalised here), pointing into the free side.
        offset: [m].
        name: for task names and plots.
    """
    @staticmethod
    def __new__(*args, **kwargs):
        """
        Refused: create the object by calling its class (see the class's docstring).
        """
    def __init__(self, normal: typing.Any, offset: typing.SupportsFloat | typing.SupportsIndex, name: typing.Any = None) -> None:
        ...
    def set_plane(self, normal: typing.Any, offset: typing.SupportsFloat | typing.SupportsIndex) -> None:
        """
        Moves the plane (e.g. from a sonar or an altimeter).
        """
    @property
    def normal(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        Unit normal (world).
        """
    @property
    def offset(self) -> float:
        """
        [m]
        """
class KinematicsData:
    """
    The kinematics of the current state, handed to custom tasks (a copy, so it may be kept after
    compute() returns).
    
    Attributes are copies: ``eta`` (6,), ``q`` (n_joints,), ``T_world_body`` and ``T_world_tip``
    (4, 4), ``J_world_tip`` (6, dof) with rows [v; w] in world axes.
    """
    @staticmethod
    def __new__(*args, **kwargs):
        """
        Refused: create the object by calling its class (see the class's docstring).
        """
    @property
    def J_world_tip(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def T_world_body(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
        ...
    @property
    def T_world_tip(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
        ...
    @property
    def eta(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def q(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
class LevelReport:
    """
    One level of the conflict report (:meth:`TaskPriority.report`).
    
    Its fields: ``name`` (the task's name), ``active`` (taken into account: ``a != 0``),
    ``activation`` (``a`` as returned), ``rows`` (``m``), ``rank`` (rank of ``J P``, 0 when skipped),
    ``min_singular_value`` (smallest kept singular value of ``J P``; a certified lower bound on the
    fast paths), ``requested`` (``(m,)``: ``a xdot``), ``achieved`` (``(m,)``: ``J zeta``),
    ``residual`` (``norm(requested - achieved)``, 0 when inactive), ``method`` (the solver path:
    ``"skipped"``, ``"cholesky"``, ``"eigen"`` or ``"svd"``) and ``saturation`` (with
    ``saturation="priority"``: ``"scaled"`` for the level whose increment was scaled to fit the
    velocity bounds, ``"dropped"`` for the active levels below it, left out for the cycle, whose rank 0
    is the cut and not a conflict; ``"none"`` otherwise). With ``solver="hqp"`` also ``slack`` (the
    violation of the level's rows: equality rows ``norm(J zeta - xdot)``, a set task's damper rows how
    far they are outside their bounds) and ``active_inequalities`` (the level's inequality rows held at
    a bound); a set task is then ``active`` when it holds one, its ``requested`` is zero and its
    ``residual`` the slack.
    """
    @staticmethod
    def __new__(*args, **kwargs):
        """
        Refused: create the object by calling its class (see the class's docstring).
        """
    def __repr__(self) -> str:
        ...
    @property
    def achieved(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def activation(self) -> float:
        ...
    @property
    def active(self) -> bool:
        ...
    @property
    def active_inequalities(self) -> int:
        ...
    @property
    def deficient(self) -> bool:
        """
        The level lost rank to the levels above (active, solved, rank below its rows and dof): the one rule of the log's task_deficient and the node's diagnostics.
        """
    @property
    def method(self) -> str:
        ...
    @property
    def min_singular_value(self) -> float:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def rank(self) -> int:
        ...
    @property
    def requested(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def residual(self) -> float:
        ...
    @property
    def rows(self) -> int:
        ...
    @property
    def saturation(self) -> str:
        ...
    @property
    def slack(self) -> float:
        ...
class TaskPriority:
    """
    Task-priority controller of a robot.
    
    Args:
        robot: a :class:`kinstack.Robot` (its model is shared, not copied).
        tasks: tasks in priority order (first = highest); set tasks (joint limits, obstacles) belong
            at the top.
        damping: lambda >= 0 of the velocity update (see :func:`kinstack.solve`).
        max_velocity: None, one bound for every DOF, one per DOF ([rad/s] or [m/s]) or ``"urdf"``
            (:meth:`Robot.velocity_limits`: each joint's ``<limit velocity>``, none on the base
            axes; as a scenario's ``max_velocity = "urdf"``); when any component of zeta would exceed its bound, zeta is scaled down uniformly, which keeps its
            direction and the priorities.
        tolerance: singular values <= tolerance count as zero.
        switching: ``"discrete"`` (the lecture's activation functions) or ``"continuous"``: set-task
            activations ramp smoothly (smoothstep) across the band between their activation and
            deactivation thresholds, and with t tasks in transition (``0 < abs(a) < 1``) the command is a
            blend of t + 1 discrete solves (the j most active on, coefficients given by the sorted
            activations), so the command does not jump when a task switches and the cost grows
            linearly with t.
        solver: ``"recursive"`` (default: the lecture's extended recursive algorithm, set tasks switched
            on by their activations, ``max_velocity`` met by scaling) or ``"hqp"`` (the hierarchical
            QP, :class:`kinstack.HierarchicalSolver`: level 0, hard, ``|zeta_j| <= max_velocity_j`` and
            ``|zeta - zeta_prev| <= max_acceleration dt``; each task one level in stack order, an
            equality task ``J zeta = xdot``, a set task its velocity-damper rows
            ``J_sigma zeta >= (rate / band) (edge - sigma)``; solved lexicographically, ``zeta`` the
            minimum-norm vector among the optima; never infeasible, never scaled).
        max_acceleration: ``solver="hqp"`` only: None, one bound or one per DOF ([rad/s^2] or
            [m/s^2]) on ``|zeta - zeta_prev| / dt``, hard; where the previous command lies too far
            outside ``max_velocity`` for both, ``max_velocity`` wins (:attr:`acceleration_overridden`).
        dt: the control period [s] for ``max_acceleration``.
        saturation: what ``max_velocity`` does to a command beyond a bound: ``"uniform"`` (default,
            the whole zeta scaled down; keeps its direction, so a low level that asks for too much
            slows the set tasks' push too) or ``"priority"`` (the levels above the first one whose
            command would exceed a bound keep their solution exactly, that level's increment is
            scaled to fit, the levels below it are dropped for the cycle; see
            :attr:`saturated_level`).
    
    Each :meth:`update` refreshes every task's Jacobian, desired velocity and activation from the
    current state, then runs the recursion.
    """
    @staticmethod
    def __new__(*args, **kwargs):
        """
        Refused: create the object by calling its class (see the class's docstring).
        """
    def __init__(self, robot: Robot, tasks: collections.abc.Sequence[tasks.Task], damping: typing.SupportsFloat | typing.SupportsIndex = 0.0, max_velocity: typing.Any = None, tolerance: typing.SupportsFloat | typing.SupportsIndex = 1e-06, switching: str = 'discrete', saturation: str = 'uniform', solver: str = 'recursive', max_acceleration: typing.Any = None, dt: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> None:
        ...
    def clear_reach_weighting(self) -> None:
        ...
    def clear_slowdown(self) -> None:
        ...
    def clear_weights(self) -> None:
        ...
    def margins(self, eta: numpy.typing.ArrayLike, q: numpy.typing.ArrayLike) -> numpy.typing.NDArray[numpy.float64]:
        """
        The margin of every task at the state ``(eta, q)``: for a set task the signed distance to the
        border of its safe set (>= 0 inside: the joint's distance to its limit, a clearance, altitude
        above its minimum, ...), NaN for an equality task. Evaluated without touching the tasks or the
        last command, so a simulator can check safety between control steps.
        
        Returns:
            ``(n_tasks,)`` array.
        """
    def report(self) -> list[LevelReport]:
        """
        The conflict report of the last update: one :class:`kinstack.LevelReport` per task, in stack
        order, saying what each level asked for (``requested = a xdot``), what it got (``achieved = J
        zeta``, with the recursion's command before the uniform velocity scaling), the residual norm, the
        rank and smallest kept singular value of ``J P`` and the solver path. A level whose residual is
        large while ``rank < rows`` lost to the levels above it. Raises InvalidArgumentError before the
        first update (there is no cycle to report).
        """
    def reset(self) -> None:
        """
        Clear the hysteresis state of every task and the last command.
        """
    def set_previous_command(self, zeta: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None:
        """
        The command the next update's ``max_acceleration`` starts from (``zeta`` until then): the measured velocity when the controller takes over a moving robot.
        """
    def set_reach_weighting(self, goal_task: typing.Any, inner: typing.SupportsFloat | typing.SupportsIndex, outer: typing.SupportsFloat | typing.SupportsIndex, base_weight: typing.SupportsFloat | typing.SupportsIndex = 100.0) -> None:
        """
        Remedy (c): weighted pseudo-inverse (minimum ``||W^1/2 zeta||``) with the base DOF at weight
        ``base_weight`` when the goal task's target is within ``inner`` [m] of the arm's first joint, 1 beyond
        ``outer`` [m], and a smooth blend between, so the arm does the fine work and the base only moves when
        it must.
        """
    def set_slowdown(self, goal_task: typing.Any, distance: typing.SupportsFloat | typing.SupportsIndex, min_scale: typing.SupportsFloat | typing.SupportsIndex = 0.2) -> None:
        """
        Remedy (b): scale zeta by ``min_scale + (1 - min_scale) * min(1, d / distance)``, with ``d`` the
        position error [m] of ``goal_task``: a Position or Pose task of the stack, or its index.
        """
    def set_weights(self, weights: typing.Any) -> None:
        """
        Static weights per DOF (> 0) of the weighted pseudo-inverse.
        """
    def update(self, eta: numpy.typing.ArrayLike, q: numpy.typing.ArrayLike, out: numpy.typing.NDArray[numpy.float64] | None = None) -> numpy.typing.NDArray[numpy.float64]:
        """
        One control cycle.
        
        Args:
            eta: (6,) measured base pose [m, rad]. q: (n_joints,) measured joint positions.
            out: optional (dof,) float64 array to write zeta into (and return), so that a loop
                allocates nothing per cycle.
        
        Returns:
            zeta (dof,): base rates in ``robot.base_axes`` order, then joint rates.
        """
    def update_arm_only(self, eta: numpy.typing.ArrayLike, q: numpy.typing.ArrayLike, out: numpy.typing.NDArray[numpy.float64] | None = None, base_velocity: typing.Any = None) -> numpy.typing.NDArray[numpy.float64]:
        """
        Multi-rate fast update (lecture 4, section 3.2): the same tasks, refreshed at the measured state,
        solved over the arm joints only. The base entries of the result are exactly zero.
        
        Args:
            base_velocity: None (the lecture's: the base treated as fixed), or the base's ``(n_base,)``
                quasi-velocities (the held command, or the measured ones) as a known motion: the two-pass
                scheme, whose arm part together with ``base_velocity`` meets the tasks as a full update.
        """
    @property
    def acceleration_overridden(self) -> bool:
        """
        ``solver='hqp'`` with ``max_acceleration``: whether ``max_velocity`` won over the acceleration bound for some DOF in the last update (the previous command was too far outside it).
        """
    @property
    def activations(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        Activation of each task after the last update.
        """
    @property
    def damping(self) -> float:
        ...
    @damping.setter
    def damping(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def dof(self) -> int:
        ...
    @property
    def first_rank_deficient(self) -> typing.Any:
        """
        Index of the first active task that was rank deficient in the last update, or None.
        """
    @property
    def saturated_level(self) -> typing.Any:
        """
        saturation='priority': the index of the level whose increment was scaled in the last update (the levels below it were dropped), or None.
        """
    @property
    def saturated_level_fraction(self) -> float:
        """
        saturation='priority': the fraction in [0, 1] of the saturated level's increment kept.
        """
    @property
    def saturation(self) -> str:
        """
        'uniform' (the whole zeta scaled down) or 'priority' (the levels above the first that exceeds a bound keep their solution).
        """
    @saturation.setter
    def saturation(self, arg1: str) -> None:
        ...
    @property
    def solver(self) -> str:
        """
        ``"recursive"`` (the lecture's recursion) or ``"hqp"`` (the hierarchical QP).
        """
    @property
    def solver_iterations(self) -> int:
        """
        ``solver='hqp'``: the active-set iterations (recursions) of the last update; 1 for the recursion.
        """
    @property
    def status(self) -> str:
        """
        Outcome of the last update: 'ok', 'rank_deficient', 'saturated', ...
        """
    @property
    def status_detail(self) -> str:
        """
        The status, and for 'rank_deficient' the first rank-deficient level (task, rank, rows).
        """
    @property
    def switching(self) -> str:
        """
        'discrete' (the lecture's activation functions) or 'continuous' (smooth activations; a set task in transition blends the stack solved with it on and off).
        """
    @switching.setter
    def switching(self, arg1: str) -> None:
        ...
    @property
    def tasks(self) -> list[tasks.Task]:
        """
        The tasks, in priority order.
        """
    @property
    def velocity_scale(self) -> float:
        """
        Uniform scale (<= 1) applied by max_velocity in the last update.
        """
    @property
    def velocity_scale_setting(self) -> float:
        """
        Remedy (a): constant factor in (0, 1] on zeta (slows the whole system down).
        """
    @velocity_scale_setting.setter
    def velocity_scale_setting(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def weights(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        Weights per DOF used in the last update.
        """
    @property
    def zeta(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        zeta of the last update.
        """
class MultiRateScheduler:
    """
    Multi-rate control (lecture 4, section 3.2): call :meth:`step` at ``arm_rate`` [Hz] with the state
    measured at that rate. Every ``arm_rate / full_rate``-th call (the first included) runs the full
    update (base and arm); the others run :meth:`TaskPriority.update_arm_only`. The returned command
    holds the base part of the last full update and the arm part of the current call.
    
    ``arm_tick="locked_base"`` (default, the lecture's) solves the arm for a fixed base and adds the
    held base command on top; ``"known_base_motion"`` solves the arm with the held base command as a
    known motion (two-pass), so that the whole command meets the tasks.
    """
    @staticmethod
    def __new__(*args, **kwargs):
        """
        Refused: create the object by calling its class (see the class's docstring).
        """
    def __init__(self, controller: TaskPriority, full_rate: typing.SupportsFloat | typing.SupportsIndex, arm_rate: typing.SupportsFloat | typing.SupportsIndex, arm_tick: str = 'locked_base') -> None:
        ...
    def reset(self) -> None:
        ...
    def step(self, eta: numpy.typing.ArrayLike, q: numpy.typing.ArrayLike, out: numpy.typing.NDArray[numpy.float64] | None = None) -> numpy.typing.NDArray[numpy.float64]:
        """
        One tick: ``zeta`` (dof,), written into ``out`` when given (see :meth:`TaskPriority.update`).
        """
    @property
    def arm_tick(self) -> str:
        """
        "locked_base" (the lecture's) or "known_base_motion" (two-pass).
        """
    @property
    def arm_updates(self) -> int:
        ...
    @property
    def controller(self) -> TaskPriority:
        """
        The controller it runs.
        """
    @property
    def full_updates(self) -> int:
        ...
    @property
    def last_was_full(self) -> bool:
        ...
    @property
    def ticks_per_full_update(self) -> int:
        ...
class Batch:
    """
    ``n`` independent copies of one priority stack on one shared robot model, updated in one call.
    
    Args:
        robot: a :class:`kinstack.Robot` (its model is shared by every copy, not copied).
        tasks: the stack, as for :class:`kinstack.TaskPriority`; every task is cloned for every
            copy (its target, gains, thresholds and rates; the shapes of clearances are shared, so
            moving one moves it in every copy), the given objects stay
            unbound and can serve a controller of their own. A task written in Python cannot be
            cloned (InvalidArgumentError).
        n: the number of copies (>= 1).
        threads: worker threads (>= 1), or None for the machine's cores; never more than ``n``.
        damping, max_velocity, tolerance, switching, saturation: as for :class:`kinstack.TaskPriority`,
            the same for every copy.
    
    Each copy is a :class:`kinstack.TaskPriority` of its own (:meth:`controller`), so row ``i`` of
    :meth:`update` is, bit for bit, what that controller returns for row ``i`` of the state, whatever
    the number of threads. The work runs in C++ on a pool of threads with the GIL released; nothing is
    allocated per call when ``out`` is given.
    """
    STATUS: typing.ClassVar[dict] = {0: 'ok', 1: 'rank_deficient', 2: 'saturated', 3: 'rank_deficient_and_saturated', -1: 'invalid_input', -2: 'non_finite_result'}
    @staticmethod
    def __new__(*args, **kwargs):
        """
        Refused: create the object by calling its class (see the class's docstring).
        """
    def __init__(self, robot: Robot, tasks: collections.abc.Sequence[tasks.Task], n: typing.SupportsInt | typing.SupportsIndex, *, threads: typing.Any = None, damping: typing.SupportsFloat | typing.SupportsIndex = 0.0, max_velocity: typing.Any = None, tolerance: typing.SupportsFloat | typing.SupportsIndex = 1e-06, switching: str = 'discrete', saturation: str = 'uniform', solver: str = 'recursive', max_acceleration: typing.Any = None, dt: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> None:
        ...
    def __len__(self) -> int:
        ...
    def controller(self, i: typing.SupportsInt | typing.SupportsIndex) -> TaskPriority:
        """
        Copy ``i``'s :class:`kinstack.TaskPriority` (its report, remedies, weights), owned by the batch.
        """
    def errors(self, task: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
        """
        ``(n, dim)``: the error of ``task`` (its stack index or the task itself) in every copy after
        the last update: ``sigma_d - sigma`` for an equality task (a ``Pose``: position [m], then
        orientation [rad], world frame), the signed distance to the border of its safe set for a set task.
        A rollout reads it to see which copies have reached their goal.
        """
    def integrate(self, eta: typing.Any, q: typing.Any, zeta: typing.Any, dt: typing.SupportsFloat | typing.SupportsIndex) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64]]:
        """
        The state of every copy after ``dt`` [s] of constant ``zeta`` (the robot's own integration,
        :meth:`kinstack.Robot.integrate`, row by row on the pool).
        
        Returns:
            ``(eta, q)``: ``(n, 6)`` and ``(n, n_joints)``. A row with a non-finite entry is returned
            unchanged (its update has failed already: see :attr:`status`).
        """
    def reset(self, mask: typing.Any = None) -> None:
        """
        Clears the copies where ``mask`` ``(n,)`` is true (all copies without a mask): hysteresis, last command, status.
        """
    def set_targets(self, task: typing.Any, values: typing.Any) -> None:
        """
        Sets one task's target for every copy, one row per copy.
        
        Args:
            task: one of the tasks the batch was made from, or its index in the stack.
            values: ``Position``, ``BasePosition``, ``FieldOfView``, ``Reach``: ``(n, 3)`` [m] (world);
                ``Obstacle``: its centre, ``(n, 3)`` [m]; ``Pose``: ``(n, 4, 4)`` homogeneous matrices;
                ``Orientation``: ``(n, 3, 3)`` rotations; ``Posture``: ``(n, n_joints)``;
                ``JointPosition``, ``BaseHeading``: ``(n,)``.
        
        Every row is checked (finite; a rotation) before any copy changes: an error names the row and
        leaves every target as it was.
        """
    def update(self, eta: typing.Any, q: typing.Any, out: typing.Any = None) -> numpy.typing.NDArray[numpy.float64]:
        """
        One control cycle of every copy.
        
        Args:
            eta: ``(n, 6)`` base poses [m, rad], one row per copy. q: ``(n, n_joints)`` joint positions.
            out: optional writeable C-contiguous float64 ``(n, dof)`` array to write zeta into (and return).
        
        Returns:
            zeta ``(n, dof)``. A row whose update fails (a NaN in its state) is zero and its
            :attr:`status` negative; the other rows are unaffected.
        """
    @property
    def activations(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        ``(n, tasks)``: every task's activation in every copy after the last update.
        """
    @property
    def dof(self) -> int:
        ...
    @property
    def n(self) -> int:
        """
        The number of copies.
        """
    @property
    def status(self) -> numpy.typing.NDArray[numpy.int8]:
        """
        ``(n,)`` int8: each copy's status code after the last update (``kinstack.Batch.STATUS``
        names them: 0 ok, 1 rank_deficient, 2 saturated, 3 both; negative: a failed row, zero command).
        """
    @property
    def tasks(self) -> list[tasks.Task]:
        """
        The tasks the copies were cloned from (stack order).
        """
    @property
    def threads(self) -> int:
        """
        The number of threads of the pool.
        """
class HierarchicalSolver:
    """
    Strict priorities over equalities and inequalities: the hierarchical QP on explicit rows.
    
    Unknowns ``zeta`` (``dof``). Level 0, hard: ``lower <= zeta <= upper``. Level ``k >= 1``:
    ``lower_k <= A_k zeta <= upper_k`` (``lower == upper``: an equality row; ``+-inf``: no bound on that
    side). Solved lexicographically: level ``k`` minimises the squared violation of its rows among the
    ``zeta`` that keep every level above at its optimum; last, ``zeta`` is the minimum-norm vector
    among the optima. Only level 0 is hard, so the problem is never infeasible.
    
    A primal active-set method whose equality subproblem is the lecture's recursion
    (:func:`kinstack.solve`), warm-started from the previous solve's working set. This is the solver
    behind ``TaskPriority(..., solver="hqp")``; on its own it takes rows built by the caller.
    
    Args:
        dof: number of unknowns (>= 1).
        level_rows: rows of each level below level 0 (each >= 0).
        tolerance: singular values <= tolerance count as zero (rank decision), default 1e-6.
        max_iterations: active-set iterations per solve before status ``"iteration_limit"``.
    """
    @staticmethod
    def __new__(*args, **kwargs):
        """
        Refused: create the object by calling its class (see the class's docstring).
        """
    def __init__(self, dof: typing.SupportsInt | typing.SupportsIndex, level_rows: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], tolerance: typing.SupportsFloat | typing.SupportsIndex = 1e-06, max_iterations: typing.SupportsInt | typing.SupportsIndex = 200) -> None:
        ...
    def active_inequalities(self, level: typing.SupportsInt | typing.SupportsIndex) -> int:
        """
        Inequality rows of level ``k`` held at a bound (level 0: bounds on ``zeta``).
        """
    def rank(self, level: typing.SupportsInt | typing.SupportsIndex) -> int:
        """
        Rank of level ``k``'s held rows in what the levels above leave.
        """
    def reset_working_set(self) -> None:
        """
        Forgets the working set: the next solve starts cold.
        """
    def row_state(self, level: typing.SupportsInt | typing.SupportsIndex, row: typing.SupportsInt | typing.SupportsIndex) -> int:
        """
        -1 held at its lower bound, +1 at its upper, 2 an equality, 0 free.
        """
    def slack_norm(self, level: typing.SupportsInt | typing.SupportsIndex) -> float:
        """
        ``|w_k|``: how far ``zeta`` violates level ``k``'s rows (0: all met; level 0 is always 0).
        """
    def solve(self, lower: typing.Any, upper: typing.Any, levels: collections.abc.Sequence) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        Solves the hierarchy; returns ``zeta`` (dof,).
        
        Args:
            lower, upper: (dof,) bounds on ``zeta`` (level 0, hard).
            levels: one ``(A, lower, upper)`` per level in priority order, ``A`` of shape ``(m_k, dof)``.
        
        Raises ShapeError for a wrong shape, InvalidArgumentError for ``lower > upper`` (naming the level
        and row), NonFiniteError for a NaN or infinite ``A``. ``status`` tells whether the iteration
        limit was reached (then ``zeta`` is the last iterate: the bounds hold, no inequality it met is
        violated).
        """
    @property
    def dof(self) -> int:
        ...
    @property
    def iterations(self) -> int:
        """
        Active-set iterations (recursions) of the last solve.
        """
    @property
    def num_levels(self) -> int:
        ...
    @property
    def status(self) -> str:
        """
        Status of the last solve: ``ok``, ``rank_deficient`` or ``iteration_limit``.
        """
class CommandCycle:
    """
    One control cycle of a controller node on serialized messages: ``step(eta, q)`` runs the
    controller's update at the measured state and writes the commands in place, as the bytes a ROS 2
    publisher sends (``publish(bytes)``): the joint rates as a ``std_msgs/Float64MultiArray`` in the
    order of ``joints`` (for ros2_control's forward_command_controller), and the base's part as a
    ``geometry_msgs/Twist`` in the topic's base frame (``base_command="twist"``: the base model's
    commanded twist, rotated by ``to_topic``) or as a Float64MultiArray of the base model's actuator
    commands (``"actuators"``: a thruster allocation). After construction nothing allocates in C++.
    
    Args:
        controller: the :class:`TaskPriority` to run.
        base: the base model's C++ plant (``kinstack.bases.loop_plant(model)``), None for a fixed base.
        base_command: "none" (a fixed base), "twist" or "actuators".
        joints: for each entry of the joint command, the index of the robot's joint (its
            ``joint_names`` order).
        to_topic: (3, 3) rotation from body axes to the topic's base frame (identity; the FRD to
            FLU flip of a z-down world).
    """
    @staticmethod
    def __new__(*args, **kwargs):
        """
        Refused: create the object by calling its class (see the class's docstring).
        """
    def __init__(self, controller: TaskPriority, base: sim.BasePlant, base_command: str, joints: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], to_topic: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 3]"]) -> None:
        ...
    def step(self, eta: numpy.typing.ArrayLike, q: numpy.typing.ArrayLike) -> bool:
        """
        The update at (eta, q) and both commands written: True; False when the command is not finite (both commands then zero). Raises as TaskPriority.update.
        """
    def zero(self) -> None:
        """
        Both commands zero (a fault; the shutdown).
        """
    @property
    def base_command(self) -> bytes:
        """
        The base command's bytes (Twist, or Float64MultiArray of the actuators; an empty array for none).
        """
    @property
    def base_values(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        The base command's values (the twist's six, or the actuators'), a new array.
        """
    @property
    def joint_command(self) -> bytes:
        """
        The joint command's bytes (Float64MultiArray).
        """
    @property
    def joint_values(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        The joint command's values, a new array.
        """
    @property
    def zeta(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        zeta of the last step, a new array.
        """
def align_z(direction: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
    """
    A rotation whose z axis is along direction (kinstack.geometry.align_z).
    """
def exp_so3(w: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
    """
    exp([w]) of a rotation vector w [rad] (kinstack.geometry.exp_so3).
    """
def export_model_header(robot: Robot, name: str, provenance: str = '') -> str:
    """
    C++ source of a header that builds ``robot``'s model from constants, for firmware without a URDF.
    
    The header defines ``inline kinstack::RobotModel kinstack_models::NAME()`` and needs only
    ``kinstack::core`` (Eigen): the base axes, the arm mount, every joint (name, type, fixed
    transform, axis, limits), the tip transform and every link frame, written with 17 significant
    digits, so the model it builds is bit-identical to this one (same poses and Jacobians).
    ``kinstack export-model`` writes it to a file.
    
    Args:
        robot: the model to export (its kinematics workspace is not part of it).
        name: the C++ function name, an identifier that is not a keyword.
        provenance: lines for the header's opening comment (the URDF, the command).
    
    Raises:
        InvalidArgumentError: ``name`` is not a C++ identifier.
    """
def integrate_pose(eta: typing.Any, v_body: typing.Any, w_body: typing.Any, dt: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
    """
    eta after dt [s] under a constant body twist, with the SE(3) exponential (kinstack.geometry.integrate_pose).
    """
def log_so3(R: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
    """
    log(R): the rotation vector [rad], angle in [0, pi] (kinstack.geometry.log_so3).
    """
def quaternion_wxyz(R: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 1]"]:
    """
    Unit quaternion (w, x, y, z), w >= 0, of a rotation matrix (kinstack.geometry.quaternion_wxyz).
    """
def rotation_from_wxyz(w: typing.SupportsFloat | typing.SupportsIndex, x: typing.SupportsFloat | typing.SupportsIndex, y: typing.SupportsFloat | typing.SupportsIndex, z: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
    """
    Rotation matrix of a quaternion, normalised first (kinstack.geometry.rotation_from_wxyz).
    """
def rotation_rpy(roll: typing.SupportsFloat | typing.SupportsIndex, pitch: typing.SupportsFloat | typing.SupportsIndex, yaw: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
    """
    R = Rz(yaw) Ry(pitch) Rx(roll) [rad] (kinstack.geometry.rotation_rpy).
    """
def rpy_from_rotation(R: typing.Any, yaw_hint: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> tuple[float, float, float]:
    """
    (roll, pitch, yaw) [rad] of R, yaw within pi of yaw_hint (kinstack.geometry.rpy_from_rotation).
    """
def rpy_rates_to_body_rates(roll: typing.SupportsFloat | typing.SupportsIndex, pitch: typing.SupportsFloat | typing.SupportsIndex, rates: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
    """
    Body angular velocity [p, q, r] from RPY rates for R = Rz(yaw) Ry(pitch) Rx(roll) (kinstack.geometry.rpy_rates_to_body_rates).
    """
def solve(tasks: collections.abc.Sequence, damping: typing.SupportsFloat | typing.SupportsIndex = 0.0, tolerance: typing.SupportsFloat | typing.SupportsIndex = 1e-06) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
    """
    The extended recursive task-priority algorithm (lecture 4, section 1.4) on explicit tasks.
    
    Args:
        tasks: sequence of ``(J, xdot, a)`` in priority order (first = highest), ``J`` of shape
            ``(m_i, n)``, ``xdot`` ``(m_i,)``, activation ``a`` (0 omits the task).
        damping: lambda >= 0. 0: Moore-Penrose pseudo-inverse of the truncated SVD. > 0: damped
            least squares ``V_r diag(s / (s^2 + lambda^2)) U_r^T`` over the kept singular values in
            the velocity update, while the null-space projector stays exact (strict priority).
        tolerance: singular values <= tolerance count as zero (default 1e-6).
    
    The rank decision and the result are those of a truncated SVD of each ``J_i P_(i-1)``, to
    rounding, at any scale and conditioning (fast Gram-matrix paths are used only where a
    rounding-aware certificate proves them exact; otherwise a Jacobi SVD).
    
    Returns:
        ``zeta`` (n,) with ``zeta_i = zeta_(i-1) + pinv(J_i P_(i-1)) (a_i xdot_i - J_i zeta_(i-1))``,
        ``P_i = P_(i-1) - pinv(J_i P_(i-1)) J_i P_(i-1)``.
    """
__version__: str = '0.1.0'
