"""The viewer in a real browser and the exports: headless Chromium draws the robot,
the slider moves it on screen, the scene holds a node per link, obstacle and goal, a robot with
meshes from a pip package is drawn with them; MCAP read back against log.npz; tidy CSV."""

from __future__ import annotations

import json
import socket

import numpy as np
import pytest

import browser
import kinstack
from conftest import example_robot_urdf, require
from kinstack import export as E
from kinstack import runner


@pytest.fixture(scope="module")
def flagship_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("flagship")
    runner.run("flagship", out_dir=out, duration=12.0, plots=False)
    return out


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.browser
def test_the_viewer_draws_the_robot_and_the_slider_moves_it(flagship_run):
    require("viser", "the viewer")
    browser.require()
    from kinstack import viewer

    v = viewer.view(flagship_run, port=free_port(), block=False)
    try:
        robot = E.robot_of(json.loads((flagship_run / "scene.json").read_text()))
        assert v.nodes["links"] == [f"/world/links/{n}" for n in robot.frame_names]
        assert v.nodes["obstacles"] == ["/world/obstacles/rock"] and len(v.nodes["goals"]) == 1
        assert v.nodes["bodies"] and v.nodes["paths"] == ["/world/paths/tip", "/world/paths/base"]
        driver = browser.chrome()
        try:
            driver.get(v.url)
            first = browser.wait_for(driver, lambda img: browser.orange(img).sum() > 30 and img.std() > 10)
            assert first.std() > 10  # not a blank canvas
            # The scene first settles (software WebGL on a loaded CI machine draws slowly): two
            # screenshots a second apart with the same robot pixels, then the slider moves.
            first = browser.wait_for(driver, browser.settled(browser.orange))
            mask = browser.orange(first)
            v.set_time(11.0)  # the vehicle has moved a few metres since t = 0
            moved = browser.wait_for(driver, lambda img: browser.orange(img).sum() > 30 and
                                     (browser.orange(img) != mask).sum() > 50)
            assert abs(v.time.value - 11.0) < 0.1, v.time.value  # nothing moved the slider back
            c0 = np.argwhere(mask).mean(axis=0)
            c1 = np.argwhere(browser.orange(moved)).mean(axis=0)
            assert np.linalg.norm(c1 - c0) > 5.0, (c0, c1)  # the robot's pixels moved on screen
        finally:
            driver.quit()
    finally:
        v.server.stop()


@pytest.mark.browser
def test_a_robot_with_meshes_from_a_pip_package_is_drawn_with_them():
    require("viser", "the viewer")
    browser.require()
    require("collada", "reading the .dae meshes of example-robot-data")
    from pathlib import Path

    import kinstack.viewer as viewer

    urdf = example_robot_urdf("ur_description/urdf/ur5_robot.urdf")
    share = urdf.parents[4]
    robot = kinstack.Robot.from_urdf(urdf, "tool0", root="base_link", base="planar")
    scene = {"robot": {"urdf": str(urdf), "tip": "tool0", "root": "base_link", "base": list(robot.base_axes)}}
    visuals = viewer.urdf_visuals(urdf, [share])
    meshes = [v for link in visuals.values() for v in link if v[0] == "mesh"]
    assert len(meshes) >= 6 and all(m[2][0] is not None and m[2][0].suffix == ".dae" for m in meshes)  # all found
    v = viewer.Viewer(robot, scene, port=free_port(), mesh_search=[share])
    try:
        v.set_state(np.zeros(6), np.array([0.0, -1.2, 1.5, 0.0, 0.5, 0.0]))
        driver = browser.chrome()
        try:
            driver.get(v.url)
            shown = browser.wait_for(driver, lambda img: img.std() > 10, timeout=90.0)
            import time

            time.sleep(3.0)  # the meshes arrive after the grid
            shown = browser.screenshot(driver)
            for frame in v._frames:
                frame.visible = False
            hidden = browser.wait_for(driver, lambda img: np.abs(img.astype(int) - shown).max(axis=2).astype(bool).sum() > 2000,
                                      timeout=30.0)
            changed = np.abs(hidden.astype(int) - shown).max(axis=2) > 30
            assert changed.sum() > 2000  # the UR5's meshes covered that many pixels
        finally:
            driver.quit()
    finally:
        v.server.stop()


def test_mcap_export_reads_back_as_the_log(flagship_run, tmp_path):
    require("mcap", "the MCAP export")
    from mcap.reader import make_reader

    out = E.to_mcap(flagship_run, tmp_path / "run.mcap")
    with np.load(flagship_run / "log.npz") as log:
        t, q, zeta, acts = log["t"], log["q"], log["zeta"], log["activations"]
        tasks = [str(n) for n in log["task_names"]]
        eta = log["eta"]
    with out.open("rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        counts = {c.topic: summary.statistics.channel_message_counts[i] for i, c in summary.channels.items()}
        assert counts == {"/tf": len(t), "/joint_states": len(t), "/zeta": len(t), "/tasks": len(t), "/scene": 1}
        assert {s.name for s in summary.schemas.values()} >= {"foxglove.FrameTransforms", "foxglove.SceneUpdate"}
        seen = {topic: [] for topic in counts}
        for schema, channel, message in reader.iter_messages():
            seen[channel.topic].append((message.log_time, json.loads(message.data)))
    k = len(t) // 2
    time_ns, js = seen["/joint_states"][k]
    assert time_ns == int(round(t[k] * 1e9))
    np.testing.assert_array_equal(js["position"], q[k])
    np.testing.assert_array_equal(seen["/zeta"][k][1]["value"], zeta[k])
    assert [x["name"] for x in seen["/tasks"][k][1]["tasks"]] == tasks
    np.testing.assert_array_equal([x["activation"] for x in seen["/tasks"][k][1]["tasks"]], acts[k])
    tf = seen["/tf"][k][1]["transforms"]
    assert tf[0]["child_frame_id"] == "girona500"
    np.testing.assert_allclose([tf[0]["translation"][a] for a in "xyz"], eta[k, :3], atol=1e-12)
    scene = seen["/scene"][0][1]["entities"]
    assert {e["id"] for e in scene} >= {"rock", "goal[0]", "obstacle[0]"}


def test_csv_export_is_tidy(flagship_run, tmp_path):
    import csv

    out = E.to_csv(flagship_run, tmp_path / "run.csv")
    with out.open() as f:
        rows = list(csv.DictReader(f))
    assert list(rows[0]) == ["t", "series", "name", "value"]
    with np.load(flagship_run / "log.npz") as log:
        q = log["q"]
        names = [str(n) for n in log["joint_names"]]
    qs = [r for r in rows if r["series"] == "q" and r["name"] == names[1]]
    np.testing.assert_array_equal([float(r["value"]) for r in qs], q[:, 1])


def test_export_errors_name_the_run(tmp_path):
    with pytest.raises(kinstack.FileError, match="no log at"):
        E.to_csv(tmp_path)


@pytest.mark.parametrize("name", __import__("kinstack.scenario", fromlist=["list_scenarios"]).list_scenarios())
def test_every_shipped_scenario_has_its_scene_in_the_viewer(name, tmp_path):
    require("viser", "the viewer")
    from kinstack import scenario as S
    from kinstack import viewer

    sc = S.load(name)
    runner.run(sc, out_dir=tmp_path, duration=0.5, plots=False)
    scene = json.loads((tmp_path / "scene.json").read_text())
    v = viewer.view(tmp_path, port=free_port(), block=False)
    try:
        assert v.nodes["links"] == [f"/world/links/{n}" for n in sc.robot.frame_names]
        assert len(v.nodes["obstacles"]) == len(scene["world_shapes"])
        assert len(v.nodes["goals"]) == len(sc.goals)
        assert len(v.nodes["bodies"]) == len(scene["robot_bodies"])
        assert len(v.nodes["cameras"]) == len(scene["cameras"])
        assert v.z_down == sc.z_down
        v.set_time(0.4)
    finally:
        v.server.stop()


def test_a_live_run_shows_while_it_simulates(tmp_path):
    require("viser", "the viewer")
    from kinstack import scenario as S
    from kinstack import viewer

    sc = S.load("obstacle")
    v = viewer.live(sc, port=free_port())
    try:
        seen = []
        original = v.set_state
        v.set_state = lambda eta, q: (seen.append(np.array(q)), original(eta, q))
        import time

        t0 = time.monotonic()
        runner.run(sc, out_dir=tmp_path, duration=0.6, plots=False, on_control=v.on_control)
        assert time.monotonic() - t0 >= 0.5  # paced to real time
        assert len(seen) >= 10 and not np.allclose(seen[0], seen[-1])  # about 30 frames per second, moving
        # The panel said what runs (it used to stay empty until the end), and the camera looks at the robot.
        assert "live run</b>: t = 0.5" in v.panel.content and "obstacle[0]" in v.panel.content
        assert np.linalg.norm(v.home) > 0.1
        live_panel = v.panel
        v.replay(E.load_run(tmp_path)[0])
        assert v.panel is not live_panel and "live run" not in v.panel.content
        v.set_time(0.3)
    finally:
        v.server.stop()
