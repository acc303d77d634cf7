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
__all__: list[str] = ['BasePlant', 'ClosedLoop', 'car_like', 'differential_drive', 'first_order_lag', 'fixed_base', 'girona500', 'in_current', 'mass_damping', 'mecanum', 'multirotor', 'pinv', 'thrusters', 'unicycle']
class BasePlant:
    """
    A base model of :mod:`kinstack.bases` in C++ (built by ``kinstack.sim`` from the Python object's
    parameters and state): the same ``command``, ``twist`` and ``step``, and ``state`` / ``set_state``
    for the models that carry state (the car's steering angle; the multirotor's velocity).
    """
    @staticmethod
    def __new__(*args, **kwargs):
        """
        Refused: create the object by calling its class (see the class's docstring).
        """
    def command(self, zeta_base: typing.Any, eta: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    def set_noise(self, rows: typing.Any) -> None:
        """
        The velocity feedback noise of the coming plant steps, one row per step (drawn in Python).
        """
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
    def state(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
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
    def run(self, plant: BasePlant, k0: typing.SupportsInt | typing.SupportsIndex, k1: typing.SupportsInt | typing.SupportsIndex, arrays: dict) -> None:
        ...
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
def car_like(wheelbase: typing.SupportsFloat | typing.SupportsIndex, max_speed: typing.SupportsFloat | typing.SupportsIndex, max_steering: typing.SupportsFloat | typing.SupportsIndex, max_steering_rate: typing.SupportsFloat | typing.SupportsIndex, min_speed: typing.SupportsFloat | typing.SupportsIndex) -> BasePlant:
    ...
def differential_drive(track: typing.SupportsFloat | typing.SupportsIndex, max_wheel_speed: typing.SupportsFloat | typing.SupportsIndex) -> BasePlant:
    ...
def first_order_lag(inner: BasePlant, time_constants: typing.Any, noise: typing.SupportsFloat | typing.SupportsIndex, bias: typing.Any, current: typing.Any) -> BasePlant:
    ...
def fixed_base() -> BasePlant:
    ...
def girona500(max_linear: typing.SupportsFloat | typing.SupportsIndex, max_yaw_rate: typing.SupportsFloat | typing.SupportsIndex) -> BasePlant:
    ...
def in_current(inner: BasePlant, current: typing.Any) -> BasePlant:
    ...
def mass_damping(vehicle: BasePlant, index: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], mass: typing.Any, damping: typing.Any, kp: typing.SupportsFloat | typing.SupportsIndex, ki: typing.SupportsFloat | typing.SupportsIndex, noise: typing.SupportsFloat | typing.SupportsIndex, bias: typing.Any, current: typing.Any) -> BasePlant:
    ...
def mecanum(inverse: typing.Any, forward: typing.Any, max_wheel_speed: typing.SupportsFloat | typing.SupportsIndex) -> BasePlant:
    ...
def multirotor(max_speed: typing.SupportsFloat | typing.SupportsIndex, max_vertical_speed: typing.SupportsFloat | typing.SupportsIndex, max_yaw_rate: typing.SupportsFloat | typing.SupportsIndex, max_tilt: typing.SupportsFloat | typing.SupportsIndex, velocity_time_constant: typing.SupportsFloat | typing.SupportsIndex, attitude_time_constant: typing.SupportsFloat | typing.SupportsIndex, gravity: typing.SupportsFloat | typing.SupportsIndex) -> BasePlant:
    ...
def pinv(A: typing.Any, rcond: typing.SupportsFloat | typing.SupportsIndex = 1e-15) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
    """
    Moore-Penrose pseudo-inverse of ``A`` (singular values above ``rcond`` times the largest kept),
    by Eigen's Jacobi SVD: the same bits on every x86-64 CPU, where numpy's ``linalg.pinv`` follows
    the LAPACK kernel of the machine. The base models use it for their fixed allocation matrices.
    """
def thrusters(axes: collections.abc.Sequence[str], B: typing.Any, allocation: typing.Any, damping: typing.Any, healthy: typing.Any, max_thrust: typing.SupportsFloat | typing.SupportsIndex) -> BasePlant:
    ...
def unicycle(max_speed: typing.SupportsFloat | typing.SupportsIndex, max_turn_rate: typing.SupportsFloat | typing.SupportsIndex) -> BasePlant:
    ...
