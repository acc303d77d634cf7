"""Robots written for MuJoCo: ``kinstack.mujoco.robot_from_mjcf(path, tip, base=...)``.

MuJoCo compiles the MJCF file (includes, defaults, ``euler``/``axisangle``/``xyaxes``
orientations and the compiler's angle units all resolved by MuJoCo itself); kinstack reads the
compiled body tree from the root body to ``tip``: each body's placement in its parent
(``body_pos``, ``body_quat``) and each joint's position and axis in its body (``jnt_pos``,
``jnt_axis``). They become the URDF kinstack's loader reads: a joint at ``jnt_pos`` in its body
turns the body about (or slides it along) its axis through that point, which URDF writes as the
joint's origin at the point and a fixed joint back to the body's frame. Several joints in one
body follow one another through intermediate links; the root body's own hinge and slide joints
(the usual MJCF arm) hang from a fixed link ``world``. A free joint on the root body is the
floating base (kinstack's virtual base joints, ``base``); ball joints, free joints further
down, and tendons or equality constraints that couple the chain's joints are refused with a
named error. Names are kept exactly (escaped in the generated URDF). The file is checked as
the URDF loader checks one (a regular file of at most 64 MiB). Links are named after the bodies, so ``frame_pose(...,
"body")`` is MuJoCo's body frame.
"""

from __future__ import annotations


from pathlib import Path

import numpy as np

from kinstack._core import InvalidArgumentError
from kinstack.mujoco.model import _mujoco


def _rpy(q) -> tuple:
    """URDF's roll, pitch, yaw (R = Rz Ry Rx) of the unit quaternion (w, x, y, z)."""
    from kinstack.geometry import rpy_from_rotation

    mj = _mujoco()
    R = np.zeros(9)
    mj.mju_quat2Mat(R, np.asarray(q, dtype=float))
    return tuple(rpy_from_rotation(R.reshape(3, 3)))


def _num(x) -> str:
    return repr(float(x))  # the shortest text that reads back as the same double


def _origin(pos, quat=(1.0, 0.0, 0.0, 0.0)) -> str:
    r = _rpy(quat)
    return f'<origin xyz="{_num(pos[0])} {_num(pos[1])} {_num(pos[2])}" rpy="{_num(r[0])} {_num(r[1])} {_num(r[2])}"/>'


def _chain(mj, model, tip: str, path: Path) -> list[int]:
    tip_id = mj.mj_name2id(model, mj.mjtObj.mjOBJ_BODY, tip)
    if tip_id < 0:
        names = [mj.mj_id2name(model, mj.mjtObj.mjOBJ_BODY, b) for b in range(1, model.nbody)]
        raise InvalidArgumentError(f"{path}: no body {tip!r}; its bodies: {', '.join(n for n in names if n)}")
    chain = [tip_id]
    while model.body_parentid[chain[-1]] != 0:
        chain.append(int(model.body_parentid[chain[-1]]))
    return chain[::-1]


def _name(mj, model, b: int) -> str:
    return mj.mj_id2name(model, mj.mjtObj.mjOBJ_BODY, b) or f"body{b}"


def urdf_of_mjcf(path, tip: str) -> tuple[str, bool, np.ndarray]:
    """The URDF text of the chain from the MJCF file's root body to ``tip``, whether its root
    body has a free joint (a floating base), and the root body's placement in the world (4 x 4;
    the mount of a fixed root)."""
    from kinstack.files import read_text

    mj = _mujoco()
    path = Path(path)
    read_text(path, "MJCF file", 64 << 20)  # a regular file of bounded size (a FIFO would block MuJoCo's reader)
    try:
        model = mj.MjModel.from_xml_path(str(path))
    except Exception as e:  # MuJoCo raises ValueError with its parser's or compiler's message
        raise InvalidArgumentError(f"{path}: MuJoCo cannot load the MJCF file: {e}") from None
    chain = _chain(mj, model, tip, path)
    _refuse_couplings(mj, model, path, chain)
    lines = [f'<robot name="{_attr(path.stem)}">']
    floating = False
    root_joints = _body_joints(model, chain[0])
    free = [j for j in root_joints if int(model.jnt_type[j]) == int(mj.mjtJoint.mjJNT_FREE)]
    if free and len(root_joints) > 1:
        raise InvalidArgumentError(f"{path}: the root body {_name(mj, model, chain[0])!r} has a free joint and other "
                                   "joints; kinstack's floating base is the free joint alone")
    jointed_root = bool(root_joints) and not free
    if jointed_root:
        # The root body moves on joints of its own (the usual MJCF arm: <worldbody><body><joint>):
        # a fixed link for the world carries them, and the body's placement is their origin.
        lines.append(f'  <link name="{WORLD_LINK}"/>')
    floating, parent = bool(free), (WORLD_LINK if jointed_root else None)
    for b in chain:
        name = _name(mj, model, b)
        joints = _body_joints(model, b)
        if parent is not None and any(int(model.jnt_type[j]) == int(mj.mjtJoint.mjJNT_FREE) for j in joints):
            raise InvalidArgumentError(f"{path}: body {name!r} has a free joint below the root; only the root may float")
        _link(lines, name, model, b)
        if parent is None:
            parent = name
            continue
        parent = _joints(lines, mj, model, path, parent, name, b, joints)
    lines.append("</robot>")
    placement = np.eye(4)
    if not jointed_root:
        R = np.zeros(9)
        mj.mju_quat2Mat(R, np.asarray(model.body_quat[chain[0]], dtype=float))
        placement[:3, :3], placement[:3, 3] = R.reshape(3, 3), model.body_pos[chain[0]]
    return "\n".join(lines), floating, placement


WORLD_LINK = "world"  # the fixed link of a chain whose root body has joints (MuJoCo's world body is "world" too)


def _body_joints(model, b: int) -> list[int]:
    return [j for j in range(model.njnt) if model.jnt_bodyid[j] == b]


def _attr(text: str) -> str:
    """``text`` as a URDF attribute value: the loader reads back the same name (``&``, ``<``,
    ``"`` escaped, so a name cannot end the attribute or add elements)."""
    from xml.sax.saxutils import escape

    return escape(text, {'"': "&quot;", "'": "&apos;"})


def _refuse_couplings(mj, model, path, chain) -> None:
    """Tendons and equality constraints that couple the chain's joints or weld its bodies change
    its kinematics, which kinstack's chain cannot say: a named error (elsewhere, a gripper's
    fingers coupled by a tendon, they do not touch the chain and are left to MuJoCo)."""
    bodies = set(int(b) for b in chain)
    joints = {j for j in range(model.njnt) if int(model.jnt_bodyid[j]) in bodies}
    jname = lambda j: mj.mj_id2name(model, mj.mjtObj.mjOBJ_JOINT, j) or f"joint {j}"  # noqa: E731
    for e in range(model.neq):
        kind = int(model.eq_type[e])
        a, b = int(model.eq_obj1id[e]), int(model.eq_obj2id[e])
        if kind == int(mj.mjtEq.mjEQ_JOINT) and ({a, b} & joints):
            j = a if a in joints else b
            raise InvalidArgumentError(f"{path}: an equality constraint couples joint {jname(j)!r} of the chain to "
                                       f"{_other_joint(mj, model, a, b, j)}; kinstack's chains have independent joints")
        objtype = int(model.eq_objtype[e]) if hasattr(model, "eq_objtype") else int(mj.mjtObj.mjOBJ_BODY)
        if kind in (int(mj.mjtEq.mjEQ_CONNECT), int(mj.mjtEq.mjEQ_WELD)) and objtype == int(mj.mjtObj.mjOBJ_BODY) \
                and ({a, b} & bodies):
            raise InvalidArgumentError(f"{path}: an equality constraint (connect or weld) holds body "
                                       f"{_name(mj, model, a if a in bodies else b)!r} of the chain; kinstack's chain "
                                       "cannot model a closed loop")
    for t in range(model.ntendon):
        for w in range(int(model.tendon_adr[t]), int(model.tendon_adr[t]) + int(model.tendon_num[t])):
            if int(model.wrap_type[w]) == int(mj.mjtWrap.mjWRAP_JOINT) and int(model.wrap_objid[w]) in joints:
                name = mj.mj_id2name(model, mj.mjtObj.mjOBJ_TENDON, t) or f"tendon {t}"
                raise InvalidArgumentError(f"{path}: tendon {name!r} couples joint {jname(int(model.wrap_objid[w]))!r} "
                                           "of the chain; kinstack's chains have independent joints")


def _other_joint(mj, model, a: int, b: int, j: int) -> str:
    other = b if j == a else a
    return "a constant" if other < 0 else f"joint {mj.mj_id2name(model, mj.mjtObj.mjOBJ_JOINT, other) or other!r}"


def _link(lines, name, model, b) -> None:
    m = float(model.body_mass[b])
    if m > 0:
        i = model.body_inertia[b]
        ipos = model.body_ipos[b]
        lines.append(f'  <link name="{_attr(name)}"><inertial>{_origin(ipos, model.body_iquat[b])}<mass value="{_num(m)}"/>'
                     f'<inertia ixx="{_num(i[0])}" ixy="0" ixz="0" iyy="{_num(i[1])}" iyz="0" izz="{_num(i[2])}"/></inertial></link>')
    else:
        lines.append(f'  <link name="{_attr(name)}"/>')


def _joints(lines, mj, model, path, parent: str, name: str, b: int, joints: list) -> str:
    """The URDF joints that place body ``b`` (``name``) in ``parent``: its placement, then each
    of its joints about its point, then back to the body's frame."""
    pos, quat = model.body_pos[b], model.body_quat[b]
    if not joints:
        lines.append(f'  <joint name="{_attr(name)}_fixed" type="fixed"><parent link="{_attr(parent)}"/><child link="{_attr(name)}"/>'
                     f'{_origin(pos, quat)}</joint>')
        return name
    here, frame = parent, (pos, quat)  # the body's frame in `here` before its joints move it
    for k, j in enumerate(joints):
        kind = int(model.jnt_type[j])
        hinge, slide = int(mj.mjtJoint.mjJNT_HINGE), int(mj.mjtJoint.mjJNT_SLIDE)
        jname = mj.mj_id2name(model, mj.mjtObj.mjOBJ_JOINT, j) or f"{name}_joint{k}"
        if kind not in (hinge, slide):
            raise InvalidArgumentError(f"{path}: joint {jname!r} of body {name!r} is a ball joint; kinstack's chains "
                                       "take hinge and slide joints")
        # The joint's point and axis in the body frame (MuJoCo), as a URDF joint origin at that
        # point (in the body's unmoved frame) and an axis.
        p, a = model.jnt_pos[j], model.jnt_axis[j]
        R = np.zeros(9)
        mj.mju_quat2Mat(R, np.asarray(frame[1], dtype=float))
        R = R.reshape(3, 3)
        at = np.asarray(frame[0]) + R @ p
        child = f"{name}__{jname}" if k < len(joints) - 1 or np.any(p != 0) else name
        lines.append(f'  <link name="{_attr(child)}"/>' if child != name else "")
        urdf_kind = "prismatic" if kind == slide else (
            "revolute" if model.jnt_limited[j] else "continuous")
        limit = ""
        if model.jnt_limited[j] or urdf_kind == "prismatic":
            lo, hi = (model.jnt_range[j] if model.jnt_limited[j] else (-1e9, 1e9))
            effort = float(np.max(np.abs(model.jnt_actfrcrange[j]))) if model.jnt_actfrclimited[j] else 0.0
            limit = f'<limit lower="{_num(lo)}" upper="{_num(hi)}" effort="{_num(effort)}" velocity="0"/>'
        lines.append(f'  <joint name="{_attr(jname)}" type="{urdf_kind}"><parent link="{_attr(here)}"/><child link="{_attr(child)}"/>'
                     f'{_origin(at, frame[1])}<axis xyz="{_num(a[0])} {_num(a[1])} {_num(a[2])}"/>{limit}</joint>')
        here, frame = child, (-p, (1.0, 0.0, 0.0, 0.0))  # the next joint and the body from this joint's point
        if child == name:
            return name
    lines.append(f'  <joint name="{_attr(name)}_frame" type="fixed"><parent link="{_attr(here)}"/><child link="{_attr(name)}"/>'
                 f'{_origin(frame[0])}</joint>')
    return name


def robot_from_mjcf(path, tip: str, base=None, root=None):
    """A :class:`kinstack.Robot` from an MJCF file (see the module's description). ``base``: the
    base preset or axes (default: ``"floating"`` when the root body has a free joint, else
    ``"fixed"``)."""
    from kinstack._core import Robot

    text, floating, placement = urdf_of_mjcf(path, tip)
    # A floating root's frame is the base frame; a fixed one sits where MuJoCo places it in the world.
    mount = None if floating else placement
    robot = Robot.from_urdf_string(text, tip, root=root, base=base if base is not None else ("floating" if floating else "fixed"),
                                   mount=mount)
    robot.mjcf_path = str(Path(path).resolve())
    return robot



