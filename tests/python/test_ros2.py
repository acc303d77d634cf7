"""kinstack on ROS 2: the frames on the topics, the controller node against the simulated robot
node over DDS (two processes, as a user runs them) reaching the goals of the in-process run with
the set tasks active and held, the fail-safe zero command on every fault, the rosbag2 export read
back by readers kinstack does not write (rosbags, and rclpy's own CDR deserializer).

Every node runs in a network namespace with only a loopback interface, its own ROS domain and
the discovery range LOCALHOST (ros2_bench.RosBench)."""

from __future__ import annotations

import json
import math
import subprocess
import sys
import time
import warnings

import numpy as np
import pytest

from conftest import require
from kinstack import runner
from kinstack import scenario as S
from kinstack.geometry import rotation_rpy
from kinstack.ros2.frames import ENU_FROM_NED, TopicFrames, quaternion_xyzw, rotation_from_quaternion

ros = pytest.mark.ros2


# -- frames (no ROS needed) ------------------------------------------------------------------

def test_a_ned_pose_is_written_in_enu_with_a_flu_body_and_read_back():
    f = TopicFrames(z_down=True)
    # north 1 m, east 2 m, 3 m deep, heading east (yaw 90 deg in NED): in ENU x = 2 (east),
    # y = 1 (north), z = -3, and the body's x axis points east, its z axis up.
    p, R = f.base_pose_to_topic([1.0, 2.0, 3.0, 0.0, 0.0, math.pi / 2])
    assert np.allclose(p, [2.0, 1.0, -3.0])
    assert np.allclose(R[:, 0], [1.0, 0.0, 0.0], atol=1e-12) and np.allclose(R[:, 2], [0.0, 0.0, 1.0], atol=1e-12)
    assert np.isclose(np.linalg.det(ENU_FROM_NED), 1.0)
    rng = np.random.default_rng(3)
    for _ in range(50):
        eta = np.r_[rng.normal(size=3), rng.uniform(-1.2, 1.2, 2), rng.uniform(-3, 3)]
        p, R = f.base_pose_to_topic(eta)
        back = f.base_pose_from_topic(p, rotation_from_quaternion(*quaternion_xyzw(R)), eta[5])
        assert np.allclose(back, eta, atol=1e-9)
        assert np.allclose(rotation_from_quaternion(*quaternion_xyzw(rotation_rpy(*eta[3:]))), rotation_rpy(*eta[3:]))
    # a body velocity: forward stays forward, starboard (y right) becomes -y (left), down -z
    assert np.allclose(f.body_to_topic([1.0, 2.0, 3.0]), [1.0, -2.0, -3.0])
    native = TopicFrames(z_down=True, convention="native")
    assert np.allclose(native.base_pose_to_topic([1, 2, 3, 0, 0, 0])[0], [1, 2, 3])
    assert not TopicFrames(z_down=False).converts  # the wheeled worlds are ENU already


def test_a_zero_quaternion_is_an_error_naming_it():
    with pytest.raises(Exception, match="not a rotation"):
        rotation_from_quaternion(0.0, 0.0, 0.0, 0.0)


# -- the bag (rosbags; rclpy's deserializer, without a node) ----------------------------------

def _transform_matrix(tr) -> np.ndarray:
    q = tr.rotation
    T = np.eye(4)
    T[:3, :3] = rotation_from_quaternion(q.x, q.y, q.z, q.w)
    T[:3, 3] = [tr.translation.x, tr.translation.y, tr.translation.z]
    return T


def test_the_rosbag2_export_is_read_back_by_rosbags_and_by_rclpy(tmp_path):
    require("rosbags", "reading the ROS 2 bag")
    require("rclpy", "rclpy's CDR deserializer")
    from rclpy.serialization import deserialize_message
    from rosbags.highlevel import AnyReader
    from sensor_msgs.msg import JointState

    from kinstack import export as E
    from kinstack.bases import desired_body_twist
    from kinstack.ros2.bag import to_rosbag2

    runner.run("flagship", out_dir=tmp_path, duration=2.0, plots=False)
    export = to_rosbag2(tmp_path)
    bag = export.path
    assert not export.replaced and export.notes == []
    arrays, scene = E.load_run(tmp_path)
    robot = E.robot_of(scene)
    steps = len(arrays["t"])
    f = TopicFrames(z_down=True)
    seen = {}
    with AnyReader([bag]) as reader:
        for con, stamp, raw in reader.messages():
            k = seen.setdefault(con.topic, 0)
            seen[con.topic] += 1
            msg = reader.deserialize(raw, con.msgtype)
            assert stamp == int(round(arrays["t"][k] * 1e9))
            if con.topic == "/joint_states":
                assert list(msg.name) == [str(n) for n in arrays["joint_names"]]
                assert np.array_equal(msg.position, arrays["q"][k])
                other = deserialize_message(raw, JointState)  # rclpy's C deserializer agrees
                assert list(other.position) == list(arrays["q"][k]) and list(other.name) == list(msg.name)
            elif con.topic == "/odom":
                p = msg.pose.pose.position
                o = msg.pose.pose.orientation
                eta = f.base_pose_from_topic([p.x, p.y, p.z], rotation_from_quaternion(o.x, o.y, o.z, o.w),
                                             arrays["eta"][k, 5])
                assert np.allclose(eta, arrays["eta"][k], atol=1e-9)
            elif con.topic == "/tf":  # one tree (REP 105): odom -> base_link -> every link
                poses = E.link_poses(robot, arrays["eta"][k], arrays["q"][k])
                tf = msg.transforms
                assert [(t.header.frame_id, t.child_frame_id) for t in tf] == \
                    [("odom", "base_link")] + [("base_link", n) for n in robot.frame_names]
                base = _transform_matrix(tf[0].transform)
                for t, P in zip(tf[1:], poses):  # odom -> base_link -> link is the link's world pose
                    np.testing.assert_allclose((base @ _transform_matrix(t.transform))[:3, 3], ENU_FROM_NED @ P[:3, 3],
                                               atol=1e-9)
                    np.testing.assert_allclose((base @ _transform_matrix(t.transform))[:3, :3], ENU_FROM_NED @ P[:3, :3],
                                               atol=1e-9)
            elif con.topic == "/forward_velocity_controller/commands":
                assert np.array_equal(msg.data, arrays["zeta"][k, len(arrays["base_axes"]):])
            elif con.topic == "/cmd_vel":
                nb = len(arrays["base_axes"])
                v, w = desired_body_twist([str(a) for a in arrays["base_axes"]], arrays["zeta"][k, :nb], arrays["eta"][k])
                got = [msg.linear.x, msg.linear.y, msg.linear.z, msg.angular.x, msg.angular.y, msg.angular.z]
                assert np.allclose(got, np.r_[f.body_to_topic(v), f.body_to_topic(w)], atol=1e-12)
            elif con.topic == "/diagnostics":
                for i, s in enumerate(msg.status):
                    a = {kv.key: kv.value for kv in s.values}
                    assert float(a["activation"]) == pytest.approx(arrays["activations"][k, i], abs=1e-8)
            elif con.topic == "/kinstack/markers":
                rock = msg.markers[0].pose.position
                assert np.allclose([rock.x, rock.y, rock.z], ENU_FROM_NED @ np.array(scene["world_shapes"][0]["a"]))
    for topic in ("/joint_states", "/odom", "/tf", "/cmd_vel", "/diagnostics", "/forward_velocity_controller/commands"):
        assert seen[topic] == steps, topic
    assert seen["/kinstack/markers"] == 1
    assert (bag / "metadata.yaml").read_text().count("storage_identifier: mcap") == 1


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "kinstack.cli", *map(str, args)], capture_output=True, text=True,
                          timeout=300)


def test_a_rosbag2_export_never_deletes_a_file_it_did_not_write(tmp_path, monkeypatch):
    """Issue #34 items 17-19: ``--out`` a folder holding a ``metadata.yaml`` and the user's files
    is refused with one line and left whole (it was deleted recursively); a bag kinstack wrote is
    replaced when the folder holds nothing else, and said; with --force beside other files only
    kinstack's are replaced; a symlink or an unwritable parent is one line, not a traceback."""
    require("rosbags", "writing the ROS 2 bag")
    runner.run("youbot", out_dir=tmp_path / "run", duration=0.5, plots=False)
    notes = tmp_path / "notes"
    notes.mkdir()
    (notes / "metadata.yaml").write_text("my: notes\n")
    (notes / "photo.jpg").write_bytes(b"\xff\xd8 a photo")
    r = _cli("export", tmp_path / "run", "--format", "rosbag2", "--out", notes)
    assert r.returncode == 1 and "was not written by kinstack" in r.stderr and "Traceback" not in r.stderr, r.stderr
    assert sorted(p.name for p in notes.iterdir()) == ["metadata.yaml", "photo.jpg"]
    assert (notes / "metadata.yaml").read_text() == "my: notes\n"
    # a bag kinstack wrote, alone in its folder: replaced, and said
    bag = tmp_path / "bag"
    r = _cli("export", tmp_path / "run", "--format", "rosbag2", "--out", bag)
    assert r.returncode == 0 and "replaced" not in r.stdout, r.stderr
    first = sorted(p.name for p in bag.iterdir())
    r = _cli("export", tmp_path / "run", "--format", "rosbag2", "--out", bag)
    assert r.returncode == 0 and "replaced the bag kinstack had written there" in r.stdout, (r.stdout, r.stderr)
    assert sorted(p.name for p in bag.iterdir()) == first
    # the user's file beside it: refused without --force; with it, kept
    (bag / "README.txt").write_text("mine")
    r = _cli("export", tmp_path / "run", "--format", "rosbag2", "--out", bag)
    assert r.returncode == 1 and "README.txt" in r.stderr and "--force" in r.stderr, r.stderr
    r = _cli("export", tmp_path / "run", "--format", "rosbag2", "--out", bag, "--force")
    assert r.returncode == 0 and (bag / "README.txt").read_text() == "mine", r.stderr
    assert sorted(p.name for p in bag.iterdir()) == sorted(first + ["README.txt"])
    # a symlink, an unwritable parent, a file in the way: one line each
    link = tmp_path / "link"
    link.symlink_to(bag)
    (tmp_path / "file").write_text("x")
    for out, says in ((link, "symbolic link"), (tmp_path / "file", "not a folder"),
                      (tmp_path / "missing" / "bag", "does not exist")):
        r = _cli("export", tmp_path / "run", "--format", "rosbag2", "--out", out)
        assert r.returncode == 1 and says in r.stderr and "Traceback" not in r.stderr, (out, r.stderr)
    assert link.is_symlink() and (bag / "README.txt").exists()
    assert not [p for p in tmp_path.iterdir() if p.name.endswith(".tmp")]  # no work folder left
    # a run whose robot file is gone: the bag has no /tf, and says so (issue #34 item 21)
    import json as _json

    scene_file = tmp_path / "run" / "scene.json"
    scene = _json.loads(scene_file.read_text())
    scene["robot"]["urdf"] = str(tmp_path / "gone.urdf")
    scene_file.write_text(_json.dumps(scene))
    r = _cli("export", tmp_path / "run", "--format", "rosbag2", "--out", tmp_path / "no_tf")
    assert r.returncode == 0 and "gone.urdf" in r.stderr and "no /tf" in r.stderr, (r.stdout, r.stderr)
    # an unwritable parent (the tests run as root, who writes anywhere: the refusal is simulated)
    import tempfile

    from kinstack import FileError
    from kinstack.ros2.bag import to_rosbag2

    def refused(*a, **k):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(tempfile, "mkdtemp", refused)
    with pytest.raises(FileError, match="cannot write .*new_bag.*Permission denied"):
        to_rosbag2(tmp_path / "run", tmp_path / "new_bag")


def test_an_interrupted_rosbag2_export_leaves_the_previous_bag_whole(tmp_path, monkeypatch):
    """Issue #34 item 18: Ctrl-C during a re-export deleted the previous bag first and left a
    partial MCAP without metadata.yaml. The new bag is written beside it and moved over it only
    when complete."""
    require("rosbags", "writing the ROS 2 bag")
    from rosbags.highlevel import AnyReader

    from kinstack.ros2 import bag as B

    runner.run("youbot", out_dir=tmp_path / "run", duration=0.5, plots=False)
    out = B.to_rosbag2(tmp_path / "run", tmp_path / "bag").path
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    calls = {"n": 0}
    real = B._step_messages

    def interrupted(b, r, k):
        calls["n"] += 1
        if calls["n"] > 20:
            raise KeyboardInterrupt
        yield from real(b, r, k)

    monkeypatch.setattr(B, "_step_messages", interrupted)
    with pytest.raises(KeyboardInterrupt):
        B.to_rosbag2(tmp_path / "run", tmp_path / "bag")
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert not [p for p in tmp_path.iterdir() if p.name.endswith(".tmp")]
    with AnyReader([out]) as reader:  # still a whole bag
        assert sum(1 for _ in reader.messages()) > 0


def test_the_core_never_imports_ros_and_a_missing_rclpy_says_what_to_install():
    code = ("import sys, kinstack, kinstack.cli, kinstack.runner, kinstack.sim\n"
            "assert not any(m.split('.')[0] in ('rclpy', 'rosbags') for m in sys.modules), 'the core imported ROS'\n"
            "class Block:\n"
            "    def find_spec(self, name, *a):\n"
            "        if name.split('.')[0] == 'rclpy': raise ImportError('no rclpy', name='rclpy')\n"
            "sys.meta_path.insert(0, Block())\n"
            "sys.exit(kinstack.cli.main(['ros2', 'flagship']))\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.returncode == 1, r.stderr
    assert "pip install 'kinstack[ros2]'" in r.stderr and "rclpy" in r.stderr


# -- the nodes over DDS --------------------------------------------------------------------


def _bench():
    require("rclpy", "the ROS 2 nodes")
    import ros2_bench

    return ros2_bench


def _loop_over_ros(name, seconds, tmp_path, ros_args=(), plant="kinematic"):
    rb = _bench()
    with warnings.catch_warnings():  # (MuJoCo's flagship: the hull's mesh replaced, as its tests check)
        warnings.simplefilter("ignore")
        in_process = runner.run(name, plots=False, plant=plant)[1]
    ros_args = ["--ros-args", *ros_args] if ros_args else []
    with rb.RosBench() as bench:
        assert bench.interfaces() == ["lo"]  # nothing the nodes send can leave the machine
        sim = bench.kinstack("ros2-sim", name, "--plant", plant, "--duration", seconds + 8, "--out", tmp_path / "sim",
                             *ros_args)
        # The robot's node up before the controller's starts its clock: on a loaded machine its
        # start (imports, the plant) took over 3 s, which the controller's run then lacked.
        rb.wait_for_line(sim, "kinstack ros2-sim:", timeout=60.0)
        ctrl = bench.kinstack("ros2", name, "--duration", seconds, "--out", tmp_path / "run", *ros_args)
        out = bench.finish(ctrl, timeout=seconds + 60)
        assert ctrl.returncode == 0, out
        sim_out = bench.finish(sim, timeout=30)
        assert sim.returncode == 0, sim_out
    s = json.loads((tmp_path / "run" / "summary.json").read_text())
    s["sim"] = json.loads((tmp_path / "sim" / "sim.json").read_text())
    return in_process, s, out


@ros
# One worker runs these in turn: the SCHED_FIFO and busy-polling controllers take a core each, and
# beside them the MuJoCo robot (a 500 Hz real-time plant) fell behind and its forearm touched the
# rock on CI's two loaded cores.
@pytest.mark.xdist_group("ros2_loop")
# `seconds` of the controller's node: the in-process run's time to converge (flagship 16.2 s, youbot
# 12.8 s, obstacle 6.8 s) and at least 4 s for DDS's discovery and the timing of a loaded machine.
@pytest.mark.parametrize("name, seconds, ros_args, physics", [
    # the controller's thread under SCHED_FIFO (the tests run as root: ip netns)
    ("flagship", 21.0, ("-p", "realtime_priority:=20"), "kinematic"),
    # the mecanum base on geometry_msgs/TwistStamped, its topic remapped as a user would
    ("youbot", 17.0, ("-p", "cmd_vel_stamped:=true", "-p", "cmd_vel_topic:=/base/cmd_vel"), "kinematic"),
    # the robot on the other side is MuJoCo's (compared with the in-process MuJoCo run)
    ("flagship", 21.0, (), "mujoco"),
    # a fixed-base arm: joint states only, no odometry, no base command; the executor polling
    ("obstacle", 11.0, ("-p", "spin:=busy"), "kinematic"),
])
def test_the_loop_over_ros2_reaches_the_goal_of_the_in_process_run_with_the_set_tasks_held(name, seconds, ros_args,
                                                                                            physics, tmp_path):
    if physics == "mujoco":
        require("mujoco", "the MuJoCo robot")
    ref, s, out = _loop_over_ros(name, seconds, tmp_path, ros_args, physics)
    sc = S.load(name)
    assert s["converged"], (s, out)
    assert s["final_position_error"] < sc.tolerance
    # The timing (the log's time starts at the node's first control step, as the in-process
    # run's): the node measures a state up to a plant tick and a DDS hop old, and its timer and
    # the robot's run on two clocks out of phase; on a loaded machine a late cycle holds a
    # command longer and the robot's plant catches up in bursts. So convergence comes within
    # 30 % of the in-process run's time (within 0.75 s on a quiet machine; 1.7 s later was seen
    # for the youbot's 12.8 s with two busy processes beside the test on two cores).
    assert abs(s["time_to_converge"] - ref["time_to_converge"]) < 0.3 * ref["time_to_converge"], \
        (s["time_to_converge"], ref["time_to_converge"])
    assert s["max_joint_limit_violation"] == 0.0
    # Which set tasks switch on depends on the timing: the node acts on states a plant tick and
    # a DDS hop old, on a clock out of phase with the robot's, so the arm passes a few
    # millimetres nearer or farther from a threshold than in-process, and a task near its
    # threshold may switch on in one run and not the other (CI saw clearance[upper_arm|rock]
    # active over ROS 2 only). What timing cannot change: the set tasks that held the robot
    # for 2 s or more in-process (100 control steps) hold it over ROS 2 too, so the margins
    # below are not vacuous, and every margin holds.
    active = {k for k, v in s["set_tasks"].items() if v["active_steps"] > 0}
    long_active = {k for k, v in ref["set_tasks"].items() if v["active_steps"] >= 100}
    assert long_active and active >= long_active, (active, ref["set_tasks"])
    for task, v in s["set_tasks"].items():  # every set task held at the control steps
        assert v["min_margin"] is None or v["min_margin"] > -1e-3, (task, v)
    # The cycles before the first joint state arrived published zero and said why (the robot's
    # process may start a few hundred milliseconds after the controller's).
    assert set(s["faults"]) <= {"not_started", "no_joint_state", "no_odometry"}, s["faults"]
    # The robot's plant ran in real time: a stall of its process is caught up, up to 0.25 s, and
    # what a longer stall leaves out is counted (skipped_s). Stalls are the machine's timing, not
    # the node's: beside two busy processes on two cores a MuJoCo robot (500 Hz) was seen to
    # stall 0.34 s once in 29 s; what it left out stays under 1 % of the run.
    assert s["sim"]["skipped_s"] < 0.01 * s["sim"]["simulated_s"] and s["sim"]["simulated_s"] > seconds, s["sim"]
    if physics == "mujoco":  # MuJoCo's contacts, an independent check: none with the rock, as in-process
        assert s["sim"]["robot_obstacle_contacts"] == ref["robot_obstacle_contacts"] == 0, s["sim"]["contacts"]


@ros
def test_stale_measurements_give_a_zero_command_and_an_error_diagnostic_and_control_resumes(tmp_path):
    rb = _bench()
    with rb.RosBench() as bench:
        obs = bench.probe("observe", tmp_path / "seen.json", 120.0)  # (until interrupted below)
        rb.wait_for_line(obs, "observing", timeout=60.0)  # subscribed before anything happens
        sim = bench.kinstack("ros2-sim", "flagship")
        launched = time.time()
        ctrl = bench.kinstack("ros2", "flagship", "--out", tmp_path / "run")
        # control under way and seen by the observer (a loaded machine takes seconds to start two
        # nodes, and DDS's discovery may wait for its next announcement), then 2 s of it
        rb.wait_for_line(ctrl, "control started", timeout=60.0, anywhere=True)
        rb.wait_for_line(obs, "first joint command", timeout=60.0)
        time.sleep(2.0)
        sim.kill()  # the robot's drivers die: no joint state, no odometry
        sim.wait()
        killed = time.time()
        time.sleep(3.0)
        # No joint state can come before the new robot's process starts: `restart` bounds the dead
        # time from above (its "up" line may be read late on a loaded machine, after it publishes).
        restart = time.time()
        sim = bench.kinstack("ros2-sim", "flagship")  # they come back (the vehicle at its start again)
        rb.wait_for_line(sim, "kinstack ros2-sim:", timeout=60.0)  # its node is up (a loaded machine: seconds)
        back = time.time()
        # control resumes once the controller has discovered the new robot (seconds when loaded)
        out = rb.wait_for_line(ctrl, "control resumed", timeout=60.0, anywhere=True)
        resumed = time.time()  # (no earlier than the controller resumed)
        time.sleep(1.5)
        bench.interrupt(ctrl)  # SIGINT: a zero command, then the node exits
        out += bench.finish(ctrl, timeout=30)
        stopped = time.time()
        assert ctrl.returncode == 0, (ctrl.returncode, out)
        bench.interrupt(obs)
        bench.finish(obs, timeout=30)
        sim.kill()
    seen = json.loads((tmp_path / "seen.json").read_text())
    joints = [(t, np.array(v)) for t, v in seen["joints"]]
    diag = seen["diagnostics"]
    kill_t, back_t, stop_t = killed, back, stopped
    moving = [t for t, v in joints if np.abs(v).max() > 1e-6]
    assert any(t < kill_t for t in moving)  # it was commanding motion before
    # after the timeout (0.25 s, counted from each joint state's reception, so a starved
    # executor's queue does not extend it) and a few cycles: only zero commands, until the new
    # robot's process started
    during = [v for t, v in joints if kill_t + 1.0 < t < restart]
    assert during and all(np.all(v == 0.0) for v in during)
    errors = [(t, d) for t, d in diag if kill_t < t < back_t + 1.0 and d["level"] == 2]
    first = errors[0][1]["message"] if errors else ""  # (whichever went stale first: both stopped)
    assert "old" in first and ("/joint_states" in first or "/odom" in first), errors[:3]
    # the first ERROR within the timeout (0.25 s), the queued joint states and a few cycles of
    # the kill (about 0.3 s on a quiet machine), not seconds later
    assert errors[0][0] - kill_t < 1.5, errors[0][0] - kill_t
    assert any(t > back_t + 0.5 for t in moving)  # control resumed on the new measurements
    assert any(d["level"] == 0 for t, d in diag if t > back_t + 0.5)
    assert np.all(joints[-1][1] == 0.0)  # the last command, at SIGINT: zero
    assert "zero command" in out and "resumed" in out
    # the stale fault logged at once and then once a second while it lasts (from the kill until
    # control resumed), not every cycle (its age changes)
    stale_lines = out.count("zero command: the joint state is")
    assert 1 <= stale_lines <= (resumed - kill_t) + 3, (stale_lines, resumed - kill_t)
    s = json.loads((tmp_path / "run" / "summary.json").read_text())
    # counted by kind (one entry, however many distinct ages its text gave), the wall time said
    assert s["zero_command_cycles"] > 50 and s["faults"]["stale_joint_state"]["cycles"] > 25, s["faults"]
    assert "old" in s["faults"]["stale_joint_state"]["first"]
    assert sum(f["cycles"] for f in s["faults"].values()) == s["zero_command_cycles"]
    # the wall time the node ran (not the scenario's 30 s): from its start to SIGINT
    assert back_t - kill_t + 3.0 < s["duration"] < stop_t - launched + 0.5, (s["duration"], stop_t - launched)
    assert s["scenario_duration"] == S.load("flagship").duration and s["log_rows"] < s["cycles"]
    assert stop_t > back_t


@ros
def test_malformed_joint_states_from_another_node_give_zero_and_an_error_and_control_resumes(tmp_path):
    """Issue #34 item 6: any participant on the domain can publish any bytes on /joint_states.
    Beside the simulated robot, another node publishes malformed joint states (every cut of a
    valid one, a name count of 2^31, random bytes and mutations, a joint named twice) for 3 s:
    the controller stays up, publishes zero with an ERROR naming the cause, logs each kind at
    most once a second, resumes on the robot's good messages once the flood stops, and writes
    its run folder on SIGINT."""
    rb = _bench()
    with rb.RosBench() as bench:
        obs = bench.probe("observe", tmp_path / "seen.json", 120.0)  # (until interrupted below)
        rb.wait_for_line(obs, "observing", timeout=60.0)  # subscribed before anything happens
        sim = bench.kinstack("ros2-sim", "flagship")
        ctrl = bench.kinstack("ros2", "flagship", "--out", tmp_path / "run")
        rb.wait_for_line(ctrl, "control started", timeout=60.0, anywhere=True)
        rb.wait_for_line(obs, "first joint command", timeout=60.0)
        time.sleep(2.0)
        flood_start = time.time()
        flood = bench.probe("malformed", tmp_path / "sent.json", 3.0)
        flood_out = bench.finish(flood, timeout=60)
        assert flood.returncode == 0, flood_out
        flood_end = time.time()
        time.sleep(4.0)
        assert ctrl.poll() is None, bench.finish(ctrl)  # still up
        bench.interrupt(ctrl)
        out = bench.finish(ctrl, timeout=30)
        bench.interrupt(obs)
        bench.finish(obs, timeout=30)
        sim.kill()
    assert ctrl.returncode == 0, out
    # no traceback, and not a line per message: rclpy's deserializer (which prints one to stderr
    # for each message it refuses) is not asked about bytes kinstack's check refuses
    assert "Traceback" not in out and out.count("sequence size exceeds") < 5, out
    sent = json.loads((tmp_path / "sent.json").read_text())["sent"]
    assert sent > 200, sent  # (about 1,500 on a quiet machine: 3 s at 500 Hz)
    seen = json.loads((tmp_path / "seen.json").read_text())
    joints = [(t, np.array(v)) for t, v in seen["joints"]]
    errors = [d["message"] for t, d in seen["diagnostics"] if flood_start < t < flood_end + 0.5 and d["level"] == 2]
    # ERRORs during the flood: the unreadable messages and the joint named twice (one message in
    # twenty), or, when the flood starves the node's executor of the robot's good joint states for
    # longer than the timeout (a soak run beside a CPU load), the staleness it caused; the
    # unreadable message is in the log and the summary (below) whatever the timing.
    assert errors and all(("cannot be read" in e or "twice" in e or " old " in e) for e in errors), errors[:5]
    assert "cannot be read" in out
    assert any(flood_start < t < flood_end and np.all(v == 0.0) for t, v in joints)  # zero during the flood
    assert any(t > flood_end + 1.0 and np.abs(v).max() > 1e-6 for t, v in joints)  # control resumed after
    assert any(d["level"] == 0 for t, d in seen["diagnostics"] if t > flood_end + 1.0)
    # at most one line a second per kind, not one per message (the flood's span includes its
    # process's start, seconds on a loaded machine)
    unreadable = out.count("cannot be read")
    assert 1 <= unreadable <= (flood_end - flood_start) + 2, (unreadable, flood_end - flood_start)
    s = json.loads((tmp_path / "run" / "summary.json").read_text())
    # (a joint named twice is a phase of its own in the faults test: in this flood it is one
    # message in twenty, which a loaded machine's few control steps may not see first)
    assert "unreadable_joint_state" in s["faults"], s["faults"]


def _probe(kind: str, tmp_path) -> dict:
    """Runs ``ros2_probe.py KIND`` in the tests' namespace and returns what it wrote."""
    rb = _bench()
    with rb.RosBench() as bench:
        p = bench.probe(kind, tmp_path / f"{kind}.json")
        out = bench.finish(p, timeout=90)
        assert p.returncode == 0, out
    return json.loads((tmp_path / f"{kind}.json").read_text())


@ros
def test_every_fault_publishes_zero_and_names_its_cause_and_good_data_resumes(tmp_path):
    result = _probe("faults", tmp_path)
    everything = result
    assert everything["body_twist_difference"] < 1e-12
    r = everything["phases"]
    causes = {"missing_joint": "'arm_joint4' is missing from /joint_states", "nan_joint": "'arm_joint4'",
              "stale": "old", "queued": "old", "controller_raises": "RuntimeError: a fault injected by the test",
              "odometry_in_another_frame": "odometry in frame 'map'",  # (issue #34 item 12)
              "duplicate_joint": "names 'arm_joint1' twice"}  # (issue #34 item 7)
    for phase, cause in causes.items():
        got = r[phase]
        assert got["fault"] is not None and cause in got["fault"], (phase, got["fault"])
        assert got["joints"] and all(v == [0.0] * len(v) for v in got["joints"]), phase
        assert got["cmd_vel"] and all(v == [0.0] * 6 for v in got["cmd_vel"]), phase
        assert any(d["level"] == 2 and cause in d["message"] for d in got["diagnostics"]), (phase, got["diagnostics"])
    for phase in ("good", "good_again", "any_order_extra_joint", "resumed", "recovered"):
        got = r[phase]
        assert got["fault"] is None, (phase, got["fault"])
        assert any(any(x != 0.0 for x in v) for v in got["joints"]), phase
        assert any(d["level"] == 0 and d["n"] > 1 for d in got["diagnostics"]), phase  # a status per task too


@ros
def test_a_thruster_vehicle_gets_its_thrusts_an_altimeter_moves_its_seabed_and_a_goal_point_is_taken_in_enu(tmp_path):
    result = _probe("inputs", tmp_path)
    r = result
    sc = S.load("uvms_intervention")
    assert r["fault"] is None
    assert r["thrusts"] and all(len(u) == len(sc.base.actuator_names) for u in r["thrusts"])
    assert any(abs(x) > 1e-6 for u in r["thrusts"] for x in u)
    # the seabed of the scenario's geometry first; then the altimeter's reading (the vehicle held
    # at its start by the test's driver), and a reading beyond the sensor's range changes nothing
    assert abs(r["altitude_before"] - 1.7) > 0.1
    assert r["altitude_measured"] == pytest.approx(1.7, abs=1e-6)  # (Range.range is a float32)
    assert r["altitude_after_out_of_range"] == pytest.approx(r["altitude_measured"], abs=1e-12)
    assert np.allclose(r["goal_target"], [2.0, 1.0, 3.0])  # ENU (1, 2, -3): north 2, east 1, depth 3
    # issue #34 item 12: the same point in base_link is placed through the measured base pose,
    # not taken as a world point; in an unknown frame it is refused (the goal stays)
    assert np.allclose(r["goal_in_base"], r["goal_in_base_expected"], atol=1e-9)
    assert not np.allclose(r["goal_in_base"], r["goal_target"], atol=0.1)
    assert r["goal_after_unknown_frame"] == r["goal_in_base"]
    # issue #34 item 14: another node publishing on a command topic is warned about once, by name
    assert any("kinstack_test_inputs" in w and "/forward_velocity_controller/commands" in w
               for w in r["publisher_warnings"]), r["publisher_warnings"]
    assert r["publisher_warnings_again"] == []


@ros
def test_a_bad_parameter_is_an_error_naming_it():
    rb = _bench()
    with rb.RosBench() as bench:
        p = bench.kinstack("ros2", "flagship", "--ros-args", "-p", "rate:=-5.0")
        out = bench.finish(p, timeout=60)
        q = bench.kinstack("ros2", "flagship", "--ros-args", "-p", "joints:=[arm_joint1,elbow]")
        out2 = bench.finish(q, timeout=60)
        r = bench.kinstack("ros2", "flagship", "--ros-args", "-p", "spin:=fast")
        out3 = bench.finish(r, timeout=60)
        b = bench.kinstack("ros2", "flagship", "--ros-args", "-p", "spin:=busy", "-p", "realtime_priority:=10")
        out4 = bench.finish(b, timeout=60)
    assert p.returncode == 1 and "parameter 'rate' must be a rate in [0.1, 10000] Hz" in out, out
    assert q.returncode == 1 and "'elbow' is not a joint of the robot" in out2, out2
    assert r.returncode == 1 and "parameter 'spin' must be one of ('blocking', 'busy')" in out3, out3
    assert b.returncode == 1 and "spin:=busy with a real-time priority" in out4, out4


@ros
def test_the_solver_parameter_runs_the_hierarchical_qp():
    rb = _bench()
    with rb.RosBench() as bench:
        good = bench.kinstack("ros2", "flagship", "--duration", "1", "--ros-args", "-p", "solver:=hqp")
        out = bench.finish(good, timeout=60)
        bad = bench.kinstack("ros2", "flagship", "--ros-args", "-p", "solver:=qp")
        out2 = bench.finish(bad, timeout=60)
    assert good.returncode == 0 and "solver hqp" in out, out
    assert bad.returncode == 1 and 'parameter \'solver\' must be "recursive" or "hqp"' in out2, out2


@ros
def test_every_bad_parameter_is_one_line_naming_it_and_a_run_time_change_is_applied_or_refused(tmp_path):
    """Issue #34 item 9: 9 of 25 bad start values gave raw tracebacks (an integer rate, 1e-300,
    an empty joint list, topic names rclpy refuses, malformed --ros-args), and ``ros2 param set``
    reported every change as set and then ignored it."""
    s = _probe("parameters", tmp_path)
    raw = [row for row in s["start"] if row[3] is None or row[3].startswith("RAW")]
    assert not raw, raw  # every bad value refused, by kinstack, with a message
    for kind, name, value, message in s["start"]:
        assert f"parameter {name!r}" in message and "\n" not in message, (kind, name, value, message)
    assert len(s["start"]) >= 40
    assert s["accepted"] == {"rate": [100.0, "float"], "timeout": [1.0, "float"], "diagnostics_rate": [20.0, "float"]}
    runtime = {(name, value): (ok, reason, now, timeout) for name, value, ok, reason, now, timeout in s["runtime"]}
    assert runtime[("timeout", "0.5")][:1] == (True,) and runtime[("timeout", "0.5")][3] == 0.5  # applied
    assert runtime[("diagnostics_rate", "2.0")][:3] == (True, "", "2.0")
    for key in (("rate", "-1.0"), ("rate", "200.0"), ("trigger", "'bogus'"), ("joints", "['x']")):
        ok, reason, now, _ = runtime[key]
        assert not ok and "read at start only" in reason, (key, reason)
    for key in (("timeout", "-5.0"), ("diagnostics_rate", "0.0")):
        ok, reason, now, _ = runtime[key]
        assert not ok and f"parameter {key[0]!r} must be" in reason, (key, reason)
    assert runtime[("timeout", "-5.0")][2] == "0.0"  # the refused value was not kept (still the default)
    # issue #34 item 10: a tick 1000 s late ran MAX_CATCH_UP plant steps, skipped the rest, returned
    late = s["late_tick"]
    assert late["dropped"] == pytest.approx(1000.0 - late["most"] * late["dt"], abs=0.01), late
    # (the steps of the 1000 s, and of the wall time between shifting the clock and the tick: a
    # soak run on a loaded machine saw 4 ms of it, 40 steps; 0.1 s allowed)
    assert late["steps"] == pytest.approx(1000.0 / late["dt"], abs=max(2.0, 0.1 / late["dt"])) and late["seconds"] < 10.0, late
    # on the command line: an integer rate runs, a malformed --ros-args is one line
    rb = _bench()
    with rb.RosBench() as bench:
        good = bench.kinstack("ros2", "flagship", "--duration", "1", "--ros-args", "-p", "rate:=100")
        out = bench.finish(good, timeout=60)
        bad = bench.kinstack("ros2", "flagship", "--ros-args", "-p", "rate")
        out2 = bench.finish(bad, timeout=60)
        tiny = bench.kinstack("ros2", "flagship", "--ros-args", "-p", "rate:=1e-300")
        out3 = bench.finish(tiny, timeout=60)
    assert good.returncode == 0 and "at 100.0 Hz" in out, out
    assert bad.returncode == 1 and "--ros-args" in out2 and "Traceback" not in out2, out2
    assert tiny.returncode == 1 and "parameter 'rate' must be a rate in" in out3 and "Traceback" not in out3, out3


def test_the_commands_cdr_bytes_are_rclpys_own_serialization():
    """The joint rates, thrusts and twist go out as CDR bytes that kinstack writes
    (kinstack._core.cdr.Float64Message, publish(bytes)): they are rclpy's serialize_message of
    the same messages, for any length, but for the 4 bytes of alignment padding before the
    values (unspecified by CDR: rclpy's are whatever was in memory, kinstack's zeros), and
    deserialize back to the values."""
    require("rclpy", "ROS 2's Python client")
    from rclpy.serialization import deserialize_message, serialize_message

    from kinstack._core import cdr
    from kinstack.ros2 import messages as M

    T = M.types()
    rng = np.random.default_rng(3)
    for n in (0, 1, 4, 7, 8):
        msg = cdr.Float64Message.float64_multi_array(n)
        for _ in range(3):
            values = rng.normal(size=n)
            data = msg.pack(values)
            ref = serialize_message(T.Float64MultiArray(data=values.tolist()))
            assert len(data) == len(ref) == 20 + 8 * n and data[16:20] == bytes(4), n
            assert data[:16] == ref[:16] and data[20:] == ref[20:], n
            np.testing.assert_array_equal(deserialize_message(data, T.Float64MultiArray).data, values)
    tw = cdr.Float64Message.twist()
    v, w = rng.normal(size=3), rng.normal(size=3)
    msg = T.Twist()
    msg.linear.x, msg.linear.y, msg.linear.z = (float(x) for x in v)
    msg.angular.x, msg.angular.y, msg.angular.z = (float(x) for x in w)
    assert tw.pack(np.concatenate([v, w])) == serialize_message(msg)
    zero = cdr.Float64Message.float64_multi_array(3).pack(0.0)
    assert zero[20:] == bytes(24) and deserialize_message(zero, T.Float64MultiArray).data.tolist() == [0.0] * 3


def _joint_state_bytes(T, names, positions, frame_id="", velocities=()):
    from rclpy.serialization import serialize_message

    msg = T.JointState()
    msg.header.frame_id = frame_id
    msg.header.stamp.sec, msg.header.stamp.nanosec = 1766000000, 5
    msg.name, msg.position, msg.velocity = list(names), [float(x) for x in positions], [float(x) for x in velocities]
    return serialize_message(msg)


def test_a_joint_states_positions_are_read_in_place_from_rclpys_bytes_and_any_other_message_is_none():
    """kinstack._core.cdr.JointStatePositions on rclpy's own serialization of random joint states:
    the learned names' positions in the learned order whatever the frame id, the stamp, the
    velocities; None for other names, their order, fewer positions, a short buffer."""
    require("rclpy", "ROS 2's Python client")
    from kinstack._core import cdr
    from kinstack.ros2 import messages as M

    T = M.types()
    rng = np.random.default_rng(8)
    for trial in range(20):
        n = int(rng.integers(1, 9))
        names = [f"joint_{'x' * int(rng.integers(0, 6))}{i}" for i in range(n)]
        order = rng.permutation(n)[: int(rng.integers(1, n + 1))].tolist()
        r = cdr.JointStatePositions()
        assert r.read(_joint_state_bytes(T, names, np.zeros(n))) is None  # nothing learned
        assert r.learn(_joint_state_bytes(T, names, rng.normal(size=n), "f" * trial), order)
        for frame in ("", "a", "base_link", "x" * int(rng.integers(0, 30))):
            q = rng.normal(size=n)
            data = _joint_state_bytes(T, names, q, frame, velocities=rng.normal(size=n))
            np.testing.assert_array_equal(r.read(data), q[order])
        if n > 1:
            assert r.read(_joint_state_bytes(T, names[::-1], np.zeros(n))) is None
        assert r.read(_joint_state_bytes(T, names[:-1] + ["other"], np.zeros(n))) is None
        assert r.read(_joint_state_bytes(T, names, np.zeros(n - 1))) is None
        good = _joint_state_bytes(T, names, np.zeros(n))
        assert all(r.read(good[:k]) is None for k in (0, 10, len(good) // 2, len(good) - 17))
    assert not cdr.JointStatePositions().learn(b"\x00\x01\x00\x00" + bytes(30), [0])


def test_the_node_reads_joint_states_in_place_and_any_new_names_or_order_through_rclpy():
    """The controller node's measurements from raw joint-state bytes: the first message (and any
    with new names or order, extra joints, a missing one) deserialized and matched by name, the
    next ones with those names read in place; every time q is the robot's joints by name."""
    require("rclpy", "ROS 2's Python client")
    from kinstack.ros2 import messages as M
    from kinstack.ros2.controller_node import Measurements
    from kinstack.ros2.frames import TopicFrames

    T = M.types()
    names = ["a", "b", "c"]
    m = Measurements(names, np.zeros(6), TopicFrames(False))
    rng = np.random.default_rng(4)
    streams = [["c", "a", "b"], ["c", "a", "b"], ["gripper", "b", "a", "c"], ["gripper", "b", "a", "c"], ["a", "b", "c"]]
    for k, order in enumerate(streams):
        values = {n: float(x) for n, x in zip(order, rng.normal(size=len(order)))}
        m.joint_state_cdr(_joint_state_bytes(T, order, [values[n] for n in order]), float(k), T.JointState)
        np.testing.assert_array_equal(m.q, [values[n] for n in names])
        assert m.missing == [] and m.bad is None and m.q_ok and m.joints_at == k
        assert m._cdr.learned
    m.joint_state_cdr(_joint_state_bytes(T, ["a", "c"], [1.0, 2.0]), 9.0, T.JointState)
    assert m.missing == ["b"] and m.fault(9.0, 1.0, "/joint_states", "/odom") == "joint 'b' is missing from /joint_states"
    m.joint_state_cdr(_joint_state_bytes(T, names, [1.0, math.nan, 3.0]), 10.0, T.JointState)  # in place
    assert not m.q_ok and "joint 'b'" in m.fault(10.0, 1.0, "/joint_states", "/odom")
    m.joint_state_cdr(_joint_state_bytes(T, names, [1.0, 2.0, 3.0]), 11.0, T.JointState)
    assert m.fault(11.0, 1.0, "/joint_states", "/odom") is None and m.q.tolist() == [1.0, 2.0, 3.0]


def _malformed_joint_states(T, names, rng, mutations: int):
    """Bytes a joint-state topic may carry from a broken or hostile participant: a 24-byte message
    whose name count is 2^31, every cut of a valid message, a string length past the end, a
    position count past the values, random bytes, and random mutations of a valid message."""
    good = bytes(_joint_state_bytes(T, names, np.arange(len(names), dtype=float), "base_link"))
    out = [b"\x00\x01\x00\x00" + bytes(8) + (1).to_bytes(4, "little") + bytes(4) + (2**31).to_bytes(4, "little")]
    out += [good[:k] for k in range(0, len(good), 3)]
    lying = bytearray(good)
    lying[12:16] = (10**6).to_bytes(4, "little")  # frame_id's length past the end
    out.append(bytes(lying))
    out += [bytes(rng.integers(0, 256, int(rng.integers(1, 200)), dtype=np.uint8)) for _ in range(50)]
    for _ in range(mutations):
        m = bytearray(good)
        for i in rng.integers(4, len(m), int(rng.integers(1, 6))):
            m[i] = int(rng.integers(0, 256))
        out.append(bytes(m))
    return good, out


def test_a_joint_state_that_cannot_be_read_or_names_a_joint_twice_is_a_fault_and_the_next_good_one_resumes():
    """Issue #34 items 6-8: malformed bytes (which rclpy's deserializer raises on) and duplicate
    names are a fault named by its kind, never an exception out of the subscription's callback;
    a name given twice gives no q at all (not the first value on one path and the last on the
    other); a good message afterwards is taken at once."""
    require("rclpy", "ROS 2's Python client")
    from kinstack.ros2 import messages as M
    from kinstack.ros2.controller_node import Measurements
    from kinstack.ros2.frames import TopicFrames

    T = M.types()
    names = ["a", "b", "c"]
    m = Measurements(names, np.zeros(6), TopicFrames(False))
    rng = np.random.default_rng(34)
    good, bad = _malformed_joint_states(T, names, rng, 2000)
    m.joint_state_cdr(good, 0.0, T.JointState)
    assert m._cdr.learned and m.fault(0.0, 1.0, "/js", "/odom") is None
    kinds = set()
    for k, data in enumerate(bad):
        m.joint_state_cdr(data, 1.0 + k, T.JointState)  # never raises
        f = m.fault(1.0 + k, 1.0, "/js", "/odom")
        if f is not None:
            kinds.add(f.kind)
            assert "/js" in str(f)
        else:  # a mutation that is still a well-formed joint state with the robot's three joints
            assert m.q_ok and m.missing == []
        m.joint_state_cdr(good, 1.5 + k, T.JointState)  # and the next good message is taken at once
        assert m.fault(1.5 + k, 1.0, "/js", "/odom") is None and m.q.tolist() == [0.0, 1.0, 2.0]
    assert "unreadable_joint_state" in kinds, kinds
    # a joint named twice: a fault on the first message and on every later one, no q taken
    twice = _joint_state_bytes(T, ["a", "b", "a", "c"], [9.0, 1.0, 1.0, 2.0])
    for k in range(3):
        m.joint_state_cdr(twice, 100.0 + k, T.JointState)
        f = m.fault(100.0 + k, 1.0, "/js", "/odom")
        assert f is not None and f.kind == "duplicate_joint" and "'a' twice" in f, f
    assert m._cdr.read(twice) is None  # the reader never learned the duplicated list


def test_the_command_cycle_is_the_controllers_update_and_the_base_models_twist_in_the_topics_frame():
    """kinstack.CommandCycle (the node's hot path) against the same controller's update and the
    base model's commanded twist, rotated into the topic's base frame, for youbot (a twist) and
    a thruster vehicle (the allocation's thrusts)."""
    from kinstack._core import CommandCycle
    from kinstack.bases import loop_plant
    from kinstack.dynamics import kinematic_model
    from kinstack.ros2.frames import TopicFrames

    for name in ("youbot", "uvms_intervention"):
        sc = S.load(name)
        plant = loop_plant(kinematic_model(sc.base))
        thrusters = len(sc.base.actuator_names) > 0 and name == "uvms_intervention"
        to_topic = TopicFrames(sc.z_down)._b
        joints = list(range(len(sc.robot.joint_names)))[::-1]
        cycle = CommandCycle(sc.controller, loop_plant(sc.base) if thrusters else plant,
                             "actuators" if thrusters else "twist", joints, to_topic)
        eta, q = np.asarray(sc.eta0, float), np.asarray(sc.q0, float)
        eta[:2] -= [2.0, 1.0]  # the goal out of the arm's reach: the base moves
        assert cycle.step(eta, q)
        zeta = sc.controller.update(eta, q)
        nb = len(sc.robot.base_axes)
        np.testing.assert_array_equal(cycle.zeta, zeta)
        np.testing.assert_array_equal(cycle.joint_values, zeta[nb:][joints])
        if thrusters:
            np.testing.assert_array_equal(cycle.base_values, sc.base.command(zeta[:nb], eta))
        else:
            v, w = plant.commanded_twist(zeta[:nb], eta)
            np.testing.assert_allclose(cycle.base_values, np.concatenate([to_topic @ v, to_topic @ w]), rtol=0, atol=1e-15)
        assert np.abs(cycle.base_values).max() > 0
        cycle.zero()
        assert not cycle.joint_values.any() and not cycle.base_values.any()
    with pytest.raises(Exception, match="base_command must be 'none', 'twist' or 'actuators', received 'wheels'"):
        CommandCycle(sc.controller, plant, "wheels", [0], np.eye(3))
    with pytest.raises(Exception, match="eta: expected shape"):
        CommandCycle(sc.controller, plant, "twist", [0], np.eye(3)).step(np.zeros(5), q)


def test_a_realtime_priority_is_set_or_refused_with_what_it_needs():
    """realtime_priority: the thread under SCHED_FIFO at that priority, or (without the
    privilege) an error that names the parameter and what it needs; 0 changes nothing."""
    code = ("import os\nfrom kinstack import ros2\nros2.realtime(0)\nassert os.sched_getscheduler(0) == os.SCHED_OTHER\n"
            "try:\n    ros2.realtime(12)\n    print('fifo', os.sched_getscheduler(0) == os.SCHED_FIFO, "
            "os.sched_getparam(0).sched_priority)\nexcept Exception as e:\n    print('refused', e)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    if out.stdout.startswith("fifo"):
        assert out.stdout.split() == ["fifo", "True", "12"]
    else:
        assert "parameter 'realtime_priority': SCHED_FIFO at 12 was refused" in out.stdout and "CAP_SYS_NICE" in out.stdout


def test_the_nodes_goals_switch_as_the_simulators_loop_switches_them():
    """The node's goals are the simulator loop's C++ GoalSwitch (kinstack.sim.goal_switch): the next goal once the
    error has stayed below the tolerance for the hold time (a larger error starts the hold
    again), the last goal stays; a Pose task takes a (4, 4) goal whole and keeps its orientation
    under a (3,) goal; a goal from a topic replaces the sequence; the error is the goal task's."""
    from kinstack.geometry import rotation_rpy
    from kinstack.sim import goal_switch
    from kinstack.tasks import Pose

    R0 = rotation_rpy(0.1, 0.2, 0.3)
    T0 = np.eye(4)
    T0[:3, :3], T0[:3, 3] = R0, [1.0, 0.0, 0.5]
    task = Pose(T0, 1.0)
    T2 = np.eye(4)
    T2[:3, :3], T2[:3, 3] = rotation_rpy(0.0, 0.0, 1.0), [0.0, 0.0, 2.0]
    sw = goal_switch(task, [np.array([3.0, 1.0, 0.5]), T2], tolerance=0.05)
    np.testing.assert_allclose(np.asarray(task.target)[:3, 3], [3.0, 1.0, 0.5])
    np.testing.assert_allclose(np.asarray(task.target)[:3, :3], R0)  # a position keeps the orientation
    for _ in range(4):
        sw.advance(0.01, 0.1)  # 0.4 s within tolerance: not yet (hold 0.5 s)
    sw.advance(0.2, 0.1)  # out of tolerance: the hold starts again
    assert sw.index == 0 and sw.hold == 0.0
    for _ in range(5):
        sw.advance(0.01, 0.1)
    assert sw.index == 1 and sw.hold == 0.0
    np.testing.assert_allclose(np.asarray(task.target), T2)  # a transform whole
    for _ in range(20):
        sw.advance(0.0, 0.1)
    assert sw.index == 1  # the last goal stays
    g = goal_switch(task, [np.array([0.5, 0.5, 0.5])], tolerance=0.05)  # what the node does with a goal from a topic
    assert g.index == 0
    np.testing.assert_allclose(np.asarray(task.target)[:3, 3], [0.5, 0.5, 0.5])
    sc = S.load("youbot")
    goals = goal_switch(sc.goal_task, sc.goals, sc.tolerance)
    sc.controller.update(np.asarray(sc.eta0, float), np.asarray(sc.q0, float))
    assert goals.error == pytest.approx(float(np.linalg.norm(sc.goal_task.error[:3])), rel=1e-15) and goals.error > 0.01
    none = goal_switch(None, [], 0.01)
    assert math.isnan(none.error) and none.index == 0
    none.advance(none.error, 1.0)
