"""kinstack's controllers on the MuJoCo physics engine (the extra ``kinstack[mujoco]``; the core
never imports this package).

``kinstack.simulate(..., plant="mujoco")`` (a scenario's ``[simulation] plant = "mujoco"``,
``kinstack run SCENARIO --plant mujoco``) runs the same controller in the same closed loop
(``kinstack::sim::ClosedLoop``) on a MuJoCo model of the robot instead of kinstack's kinematic
plants: the controller reads ``eta`` and ``q`` from MuJoCo's ``qpos`` (in kinstack's
conventions), its command goes through the base model's allocation to MuJoCo's actuators, and
MuJoCo steps at the plant rate with rigid-body dynamics, buoyancy and hydrodynamic damping in
water, actuator saturation and contacts. MuJoCo's own contact list is an independent check of
the clearance figures, which kinstack's geometry computes.

- :func:`build_scene` builds the MuJoCo model of a robot, its base and the world of its tasks.
- :class:`PhysicsOptions` holds the physical parameters (the scenario's ``[mujoco]`` table).
- :class:`MujocoPlant` is the plant the closed loop steps.
- :func:`contacts_along` poses MuJoCo's model along any run's log and reads its contacts.
- :func:`robot_from_mjcf` (:mod:`kinstack.mujoco.mjcf`) reads a robot written for MuJoCo.
"""

from kinstack.mujoco.mjcf import robot_from_mjcf
from kinstack.mujoco.model import PhysicsOptions, RobotScene, build_scene, mujoco_version
from kinstack.mujoco.plant import MujocoPlant, contacts_along

__all__ = ["MujocoPlant", "contacts_along", "PhysicsOptions", "RobotScene", "build_scene", "mujoco_version",
           "robot_from_mjcf"]
