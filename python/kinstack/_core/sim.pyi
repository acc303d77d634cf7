"""
The simulator's fast path (kinstack.sim): base models and the closed loop in C++. Used by kinstack.sim.simulate.
"""
from __future__ import annotations
import collections.abc
import kinstack._core
import kinstack._core.tasks
import numpy
import numpy.typing
import typing
__all__: list[str] = ['BasePlant', 'CarLikePlant', 'ClosedLoop', 'DynamicsPlant', 'EnginePlant', 'EngineStepper', 'FirstOrderLagPlant', 'FixedPlant', 'Girona500Plant', 'GoalSwitch', 'InCurrentPlant', 'MassDampingPlant', 'MecanumPlant', 'MultirotorPlant', 'PythonModelPlant', 'PythonRobotPlant', 'RobotPlant', 'RotorLoop', 'ThrusterPlant', 'UnicyclePlant', 'VehicleForces', 'WaterCurrent', 'pinv']
class BasePlant:
    """
    A base model of kinstack::sim in C++, the one implementation of its arithmetic: ``command``,
    ``twist``, ``step``, ``reset``, and ``state`` / ``set_state`` (a flat vector) for the models that
    carry state. The classes of :mod:`kinstack.bases` and :mod:`kinstack.dynamics` hold one each
    (their ``plant``); :class:`PythonModelPlant` runs a model written in Python.
    """
    @staticmethod
    def __new__(*args, **kwargs):
        """
        Refused: create the object by calling its class (see the class's docstring).
        """
    def command(self, zeta_base: typing.Any, eta: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    def commanded_twist(self, zeta_base: typing.Any, eta: typing.Any) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]]:
        """
        The body twist (v [m/s], w [rad/s], body axes) the base part of zeta asks for: the controlled body velocities, the rates of the controlled RPY angles as body rates, the rest zero.
        """
    def reset(self) -> None:
        ...
    def set_state(self, arg0: typing.Any) -> None:
        ...
    def step(self, u: typing.Any, dt: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    def twist(self, u: typing.Any, eta: typing.Any) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]]:
        ...
    @property
    def n_actuators(self) -> int:
        ...
    @property
    def n_base(self) -> int:
        ...
    @property
    def state(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
class FixedPlant(BasePlant):
    @staticmethod
    def __new__(*args, **kwargs):
        """
        Refused: create the object by calling its class (see the class's docstring).
        """
    def __init__(self) -> None:
        ...
class Girona500Plant(BasePlant):
    @staticmethod
    def __new__(*args, **kwargs):
        """
        Refused: create the object by calling its class (see the class's docstring).
        """
    def __init__(self, max_linear: typing.SupportsFloat | typing.SupportsIndex, max_yaw_rate: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class MultirotorPlant(BasePlant):
    @staticmethod
    def __new__(*args, **kwargs):
        """
        Refused: create the object by calling its class (see the class's docstring).
        """
    def __init__(self, max_speed: typing.SupportsFloat | typing.SupportsIndex, max_vertical_speed: typing.SupportsFloat | typing.SupportsIndex, max_yaw_rate: typing.SupportsFloat | typing.SupportsIndex, max_tilt: typing.SupportsFloat | typing.SupportsIndex, velocity_time_constant: typing.SupportsFloat | typing.SupportsIndex, attitude_time_constant: typing.SupportsFloat | typing.SupportsIndex, gravity: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def velocity(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
class MecanumPlant(BasePlant):
    @staticmethod
    def __new__(*args, **kwargs):
        """
        Refused: create the object by calling its class (see the class's docstring).
        """
    def __init__(self, wheel_radius: typing.SupportsFloat | typing.SupportsIndex, half_length: typing.SupportsFloat | typing.SupportsIndex, half_width: typing.SupportsFloat | typing.SupportsIndex, max_wheel_speed: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def forward_map(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def inverse_map(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
class UnicyclePlant(BasePlant):
    """
    A unicycle (track 0: actuators v, w) or a differential drive (track > 0: rim speeds).
    """
    @staticmethod
    def __new__(*args, **kwargs):
        """
        Refused: create the object by calling its class (see the class's docstring).
        """
    def __init__(self, limit0: typing.SupportsFloat | typing.SupportsIndex, limit1: typing.SupportsFloat | typing.SupportsIndex, track: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> None:
        ...
class CarLikePlant(BasePlant):
    @staticmethod
    def __new__(*args, **kwargs):
        """
        Refused: create the object by calling its class (see the class's docstring).
        """
    def __init__(self, wheelbase: typing.SupportsFloat | typing.SupportsIndex, max_speed: typing.SupportsFloat | typing.SupportsIndex, max_steering: typing.SupportsFloat | typing.SupportsIndex, max_steering_rate: typing.SupportsFloat | typing.SupportsIndex, min_speed: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def steering(self) -> float:
        ...
class ThrusterPlant(BasePlant):
    @staticmethod
    def __new__(*args, **kwargs):
        """
        Refused: create the object by calling its class (see the class's docstring).
        """
    def __init__(self, axes: collections.abc.Sequence[str], positions: typing.Any, directions: typing.Any, damping: typing.Any, weights: typing.Any, max_thrust: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    def allocate(self, tau: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    def fail(self, index: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def generalized_force(self, u: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def allocation(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def configuration(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def damping(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def full_configuration(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def healthy(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
class WaterCurrent:
    """
    c(t) = steady + amplitude / n sum_k sin(2 pi t / T_k + phase_(axis, k)), world axes [m/s].
    """
    @staticmethod
    def __new__(*args, **kwargs):
        """
        Refused: create the object by calling its class (see the class's docstring).
        """
    def __init__(self, steady: typing.Any, amplitude: typing.SupportsFloat | typing.SupportsIndex, periods: typing.Any, phases: typing.Any) -> None:
        ...
    def velocity(self, t: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
class InCurrentPlant(BasePlant):
    @staticmethod
    def __new__(*args, **kwargs):
        """
        Refused: create the object by calling its class (see the class's docstring).
        """
    def __init__(self, inner: BasePlant, current: WaterCurrent) -> None:
        ...
    @property
    def time(self) -> float:
        ...
class DynamicsPlant(BasePlant):
    @staticmethod
    def __new__(*args, **kwargs):
        """
        Refused: create the object by calling its class (see the class's docstring).
        """
    def set_noise(self, rows: typing.Any) -> None:
        """
        The velocity feedback noise of the coming plant steps, one row per step.
        """
    @property
    def last_pose(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        ...
    @property
    def time(self) -> float:
        ...
    @property
    def velocity(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        ...
class FirstOrderLagPlant(DynamicsPlant):
    @staticmethod
    def __new__(*args, **kwargs):
        """
        Refused: create the object by calling its class (see the class's docstring).
        """
    def __init__(self, inner: BasePlant, time_constants: typing.Any, noise: typing.SupportsFloat | typing.SupportsIndex, bias: typing.Any, current: WaterCurrent) -> None:
        ...
class MassDampingPlant(DynamicsPlant):
    @staticmethod
    def __new__(*args, **kwargs):
        """
        Refused: create the object by calling its class (see the class's docstring).
        """
    def __init__(self, vehicle: ThrusterPlant, index: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], mass: typing.Any, damping: typing.Any, kp: typing.SupportsFloat | typing.SupportsIndex, ki: typing.SupportsFloat | typing.SupportsIndex, noise: typing.SupportsFloat | typing.SupportsIndex, bias: typing.Any, current: WaterCurrent) -> None:
        ...
    @property
    def commanded_velocity(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def integral(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def thrusts(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
class PythonModelPlant(BasePlant):
    """
    A base model written in Python, as a plant of the C++ loop: each ``command``, ``twist``, ``step``
    and ``reset`` calls the Python object's method (at Python speed), and checks what it returns
    (the actuator count, a pair of 3-vectors, finite values).
    """
    @staticmethod
    def __new__(*args, **kwargs):
        """
        Refused: create the object by calling its class (see the class's docstring).
        """
    def __init__(self, model: typing.Any, axes: collections.abc.Sequence[str], n_actuators: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
class RobotPlant:
    """
    A plant that simulates the whole robot, base and arm, and measures its state (a physics engine):
    the closed loop takes the state it measures after each plant step (``kinstack::sim::RobotPlant``).
    """
    @staticmethod
    def __new__(*args, **kwargs):
        """
        Refused: create the object by calling its class (see the class's docstring).
        """
    def advance(self, u: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], dt: typing.SupportsFloat | typing.SupportsIndex, states: typing.Any) -> None:
        """
        len(states) plant steps of dt [s] under u; row s of states receives [eta, q] after step s.
        """
    def command(self, zeta: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], eta: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[6, 1]"], q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        The actuator commands for zeta at the measured state (eta, q).
        """
    @property
    def n_actuators(self) -> int:
        ...
class PythonRobotPlant(RobotPlant):
    """
    A whole-robot plant written in Python: ``plant.command(zeta, eta, q)`` returns the actuator
    commands (``n_actuators`` of them) for the controller's zeta at the measured state;
    ``plant.advance(u, dt, states)`` runs ``len(states)`` plant steps of ``dt`` [s] under ``u`` and
    writes the state measured after each, ``[eta (6), q]``, into the rows of ``states``. Both are
    checked (count, finite values; errors name the plant and the method).
    """
    @staticmethod
    def __new__(*args, **kwargs):
        """
        Refused: create the object by calling its class (see the class's docstring).
        """
    def __init__(self, plant: typing.Any, n_actuators: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
class VehicleForces:
    """
    The forces on a vehicle that a physics engine does not model (sim::VehicleForces).
    """
    current: WaterCurrent
    rotors: ...
    water: bool
    @staticmethod
    def __new__(*args, **kwargs):
        """
        Refused: create the object by calling its class (see the class's docstring).
        """
    def __init__(self) -> None:
        ...
    @property
    def center_of_mass(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @center_of_mass.setter
    def center_of_mass(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
    @property
    def linear(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        ...
    @linear.setter
    def linear(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[6, 1]"]) -> None:
        ...
    @property
    def quadratic(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        ...
    @quadratic.setter
    def quadratic(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[6, 1]"]) -> None:
        ...
class RotorLoop:
    """
    A multirotor's flight controller before every engine step (sim::RotorLoop): set-points (forward,
    left, up [m/s] in the heading frame, yaw rate [rad/s]) -> acceleration (a PI loop:
    velocity_time_constant and integral_time [s]) -> tilt within max_tilt [rad] and collective thrust -> roll/pitch PID (kp, kd, attitude_integral_time [s])
    and a yaw-rate loop (yaw_gain [N m s/rad]) -> rotor thrusts = mixer @ [thrust; torques], each in
    [0, max_thrust] [N], written to the engine's ctrl at the indices ``ctrl``. A z-up world.
    """
    enabled: bool
    @staticmethod
    def __new__(*args, **kwargs):
        """
        Refused: create the object by calling its class (see the class's docstring).
        """
    def __init__(self) -> None:
        ...
    @property
    def attitude_integral_time(self) -> float:
        ...
    @attitude_integral_time.setter
    def attitude_integral_time(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def ctrl(self) -> list[int]:
        ...
    @ctrl.setter
    def ctrl(self, arg0: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex]) -> None:
        ...
    @property
    def gravity(self) -> float:
        ...
    @gravity.setter
    def gravity(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def integral_time(self) -> float:
        ...
    @integral_time.setter
    def integral_time(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def kd(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        ...
    @kd.setter
    def kd(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 1]"]) -> None:
        ...
    @property
    def kp(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        ...
    @kp.setter
    def kp(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 1]"]) -> None:
        ...
    @property
    def mass(self) -> float:
        ...
    @mass.setter
    def mass(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_thrust(self) -> float:
        ...
    @max_thrust.setter
    def max_thrust(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_tilt(self) -> float:
        ...
    @max_tilt.setter
    def max_tilt(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def mixer(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
        ...
    @mixer.setter
    def mixer(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[4, 4]"]) -> None:
        ...
    @property
    def velocity_time_constant(self) -> float:
        ...
    @velocity_time_constant.setter
    def velocity_time_constant(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def yaw_gain(self) -> float:
        ...
    @yaw_gain.setter
    def yaw_gain(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class EngineStepper:
    """
    The plant steps of a physics engine in C++ (kinstack.mujoco's: ``mj_step`` by its address, and
    numpy views of the engine's ``qpos``, ``qvel``, the vehicle's ``xfrc_applied`` row and
    ``sensordata``): before each step the forces of :class:`VehicleForces`, after it the state
    ``[eta, q]``, the contact sensors ``(found, dist)`` indices of sensordata and the peak of
    ``actuator_force``; it stops once ``warned[0]`` is set (by the engine's warning handler). For kinstack.mujoco;
    wrong addresses crash the process.
    """
    @staticmethod
    def __new__(*args, **kwargs):
        """
        Refused: create the object by calling its class (see the class's docstring).
        """
    def __init__(self, step: typing.SupportsInt | typing.SupportsIndex, model: typing.Any, data: typing.Any, model_address: typing.SupportsInt | typing.SupportsIndex, data_address: typing.SupportsInt | typing.SupportsIndex, qpos: typing.Any, qvel: typing.Any, wrench: typing.Any, sensordata: typing.Any, base_qpos: typing.SupportsInt | typing.SupportsIndex, base_qvel: typing.SupportsInt | typing.SupportsIndex, planar: bool, joint_qpos: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], forces: VehicleForces, contacts: collections.abc.Sequence[tuple[typing.SupportsInt | typing.SupportsIndex, typing.SupportsInt | typing.SupportsIndex]], fixed_eta: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], warned: typing.Any = None, actuator_force: typing.Any = None, ctrl: typing.Any = None) -> None:
        ...
    def contacts(self) -> list:
        """
        (first step or -1, steps in contact, deepest penetration [m]) per contact sensor
        """
    def eta(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    def run(self, dt: typing.SupportsFloat | typing.SupportsIndex, states: typing.Any) -> None:
        """
        len(states) engine steps of dt [s]; row s of states receives [eta, q] after step s.
        """
    def set_yaw(self, yaw: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def engine_seconds(self) -> float:
        """
        Wall time [s] spent inside the engine's step function so far.
        """
    @property
    def peak_force(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        The largest absolute force of each engine actuator so far.
        """
    @property
    def steps(self) -> int:
        ...
    @property
    def time(self) -> float:
        ...
class EnginePlant(RobotPlant):
    """
    The whole robot in a physics engine as the closed loop's plant, in C++ end to end
    (``sim::EnginePlant``): per control step the base model's C++ plant turns the base part of zeta
    into its commands, which reach the engine's base actuators as ``drive`` says (``"thrusters"``:
    the thrusts, a failed thruster giving nothing; ``"base_twist"``: an autopilot's velocity targets,
    the base model's body twist for them, body DOF ``base_dof``; ``"rotors"``: the set-points of
    the stepper's rotor loop (a multirotor, :class:`RotorLoop`); ``"linear"``: ``map @ u``, a wheeled base's wheel speeds [rad/s]; ``"none"``: a fixed
    base), and the joint rates the servos ``arm``; then the stepper's
    plant steps. ``ctrl`` is a numpy view of the engine's array. ``velocity_gain`` (body [v; w],
    [N s/m] x3, [N m s/rad] x3; ``"thrusters"`` only) closes a velocity loop on the engine's measured
    body twist: thrusts = allocation(D nu_cmd + K (nu_cmd - nu)); zero: the open-loop allocation.
    """
    @staticmethod
    def __new__(*args, **kwargs):
        """
        Refused: create the object by calling its class (see the class's docstring).
        """
    def __init__(self, stepper: EngineStepper, base: BasePlant, drive: str, arm: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], base_actuators: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], base_dof: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], map: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"], ctrl: typing.Any, velocity_gain: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[6, 1]"] = ...) -> None:
        ...
class ClosedLoop:
    """
    The closed loop of one :func:`kinstack.sim.simulate` call in C++: ``run(plant, k0, k1, arrays)``
    runs control steps ``k0 .. k1 - 1`` (the Python loop's steps, events excepted: they run in
    Python between calls) and writes one row per step into the numpy arrays of ``arrays``.
    """
    @staticmethod
    def __new__(*args, **kwargs):
        """
        Refused: create the object by calling its class (see the class's docstring).
        """
    def __init__(self, controller: kinstack._core.TaskPriority, eta0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], q0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], steps: typing.SupportsInt | typing.SupportsIndex, control_rate: typing.SupportsFloat | typing.SupportsIndex, substeps: typing.SupportsInt | typing.SupportsIndex, arrays: dict, goal_task: kinstack._core.tasks.Task, goals: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], goal_position_only: collections.abc.Sequence[bool], goal_tolerance: typing.SupportsFloat | typing.SupportsIndex, scheduler: kinstack._core.MultiRateScheduler = None) -> None:
        ...
    @typing.overload
    def run(self, plant: BasePlant, k0: typing.SupportsInt | typing.SupportsIndex, k1: typing.SupportsInt | typing.SupportsIndex, arrays: dict) -> None:
        ...
    @typing.overload
    def run(self, plant: RobotPlant, k0: typing.SupportsInt | typing.SupportsIndex, k1: typing.SupportsInt | typing.SupportsIndex, arrays: dict) -> None:
        """
        Control steps k0 .. k1 - 1 with a whole-robot plant (a RobotPlant): the loop takes its measured states.
        """
    def set_step(self, step: typing.Any) -> None:
        """
        A callable step(eta, q) -> zeta that runs at each control step in place of the controller's update (None: the update).
        """
    @property
    def eta(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def goal_index(self) -> int:
        ...
    @property
    def hold(self) -> float:
        ...
    @property
    def q(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
class GoalSwitch:
    """
    A run's goals in turn on its goal task (kinstack::sim::GoalSwitch, the simulator loop's own): the
    first set at once, the next once the task's position error has stayed below ``tolerance`` [m] for
    ``hold`` [s]; a position-only goal of a Pose task keeps its orientation target. The ROS 2 node
    switches goals with it.
    
    Args:
        goal_task: the Position or Pose task, or None (nothing to switch).
        goals: (n, 16) homogeneous transforms, row-major (kinstack.sim's goal rows).
        position_only: one flag per goal.
    """
    @staticmethod
    def __new__(*args, **kwargs):
        """
        Refused: create the object by calling its class (see the class's docstring).
        """
    def __init__(self, goal_task: kinstack._core.tasks.Task, goals: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], position_only: collections.abc.Sequence[bool], tolerance: typing.SupportsFloat | typing.SupportsIndex, hold: typing.SupportsFloat | typing.SupportsIndex = 0.5) -> None:
        ...
    def advance(self, goal_error: typing.SupportsFloat | typing.SupportsIndex, dt: typing.SupportsFloat | typing.SupportsIndex) -> None:
        """
        After a control step of ``dt`` [s] whose goal error is ``goal_error`` [m]: the time within tolerance and, past the hold time, the next goal.
        """
    @property
    def error(self) -> float:
        """
        The goal task's position error now [m] (NaN without a goal task).
        """
    @property
    def goal_count(self) -> int:
        """
        How many goals it switches between.
        """
    @property
    def hold(self) -> float:
        """
        How long [s] the error has been within tolerance.
        """
    @property
    def index(self) -> int:
        """
        The goal the task holds now.
        """
def pinv(A: typing.Any, rcond: typing.SupportsFloat | typing.SupportsIndex = 1e-15) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
    """
    Moore-Penrose pseudo-inverse of ``A`` (singular values above ``rcond`` times the largest kept),
    by Eigen's Jacobi SVD, as the base models compute their fixed matrices: the same bits on every
    x86-64 CPU, where numpy's ``linalg.pinv`` follows the LAPACK kernel of the machine.
    """
