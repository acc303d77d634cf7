"""
kinstack native core: robot models, kinematics and the task-priority solver.
"""
from __future__ import annotations
from kinstack import Error
from kinstack import FileError
from kinstack import InvalidArgumentError
from kinstack import ModelError
from kinstack import NonFiniteError
from kinstack import ShapeError
import numpy
import numpy.typing
import typing
__all__: list[str] = ['Error', 'FileError', 'InvalidArgumentError', 'ModelError', 'NonFiniteError', 'Robot', 'ShapeError']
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
    def from_urdf(path: str, tip: str, root: typing.Any = None, base: typing.Any = 'fixed') -> Robot:
        """
        Load the chain from link ``root`` to link ``tip`` of a URDF file.
        
        Args:
            path: URDF file. Visual and collision geometry is ignored, so meshes need not exist.
            tip: the end-effector link; its origin is the point whose velocity the Jacobian gives.
            root: first link of the chain (default: the URDF's root link, taken as the body frame {B}).
            base: a preset (``"fixed"``, ``"unicycle"``, ``"planar"``, ``"girona500"``, ``"floating"``)
                or a sequence of controlled base axes in canonical order, a subset of
                ``("yaw", "pitch", "roll", "x", "y", "z")``.
        
        Raises:
            FileError: the file is missing or unreadable.
            ModelError: malformed XML, unknown link, unsupported joint on the chain, no degree of freedom.
            InvalidArgumentError: unknown base preset or axis.
        """
    def __repr__(self) -> str:
        ...
    def ee_pose(self, eta: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
        """
        Pose of the tip link in the world frame.
        
        Args:
            eta: ``(6,)`` base pose ``[x, y, z, roll, pitch, yaw]`` [m, rad].
            q: ``(n_joints,)`` joint positions [rad or m].
        
        Returns:
            ``(4, 4)`` homogeneous transform ``T_world_tip``.
        """
    def jacobian(self, eta: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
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
    @property
    def base_axes(self) -> tuple:
        """
        Controlled base axes, in zeta order (a subset of yaw, pitch, roll, x, y, z).
        """
    @property
    def dof(self) -> int:
        """
        Length of zeta: n_base + n_joints.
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
__version__: str = '0.1.0'
