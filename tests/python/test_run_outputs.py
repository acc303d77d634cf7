"""What a run writes and what reads it back, on hostile input: no scenario file can move a write
outside the folder the user chose, a full disk is a clear error and leaves no partial result, a
corrupt, foreign or diverged run folder gives ``kinstack: error: ...`` in ``view`` and ``export``
(never a traceback), and an export never overwrites the run's own files."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from kinstack import export as E
from kinstack import scenario as S
from kinstack.runner import run as run_scenario

ROOT = Path(__file__).resolve().parents[2]


def cli(*args, timeout=120, cwd=None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "kinstack.cli", *map(str, args)], capture_output=True, text=True,
                          timeout=timeout, cwd=cwd)


def shipped(name: str) -> str:
    return (S.SCENARIO_DIR / f"{name}.toml").read_text()


def with_name(text: str, name: str) -> str:
    lines = [line for line in text.splitlines() if not line.startswith("name =")]
    return f"name = {json.dumps(name)}\n" + "\n".join(lines) + "\n"


@pytest.mark.parametrize("name", ["/tmp/kinstack_escape_abs", "../../escape", "a/b", ".", "..", ".hidden", "a\\b", "x" * 101, "a\x00b"])
def test_a_scenario_name_is_a_plain_file_name(tmp_path, name):
    # name = "/an/absolute/dir" or "../../../x" used to decide where `kinstack run` wrote.
    (tmp_path / "work").mkdir()
    scenario = tmp_path / "sc.toml"
    scenario.write_text(with_name(shipped("obstacle"), name).replace("\x00", "\\u0000"))
    proc = cli("run", scenario, "--no-plots", "--duration", "0.1", cwd=tmp_path / "work")
    assert proc.returncode == 1 and "name: expected a plain name" in proc.stderr, proc.stderr
    assert not Path("/tmp/kinstack_escape_abs").exists() and not (tmp_path.parent / "escape").exists()
    assert list((tmp_path / "work").iterdir()) == []  # nothing written anywhere


def test_a_plain_scenario_name_names_the_default_output_folder(tmp_path):
    scenario = tmp_path / "sc.toml"
    scenario.write_text(with_name(shipped("obstacle"), "my_run-2.v1"))
    proc = cli("run", scenario, "--no-plots", "--duration", "0.1", cwd=tmp_path)
    assert proc.returncode == 1 and "PROBLEM: did not converge" in proc.stdout and not proc.stderr  # 0.1 s: too short
    assert sorted(p.name for p in (tmp_path / "out" / "my_run-2.v1").iterdir()) == ["log.npz", "scene.json", "summary.json"]


def test_toml_integers_beyond_a_double_name_their_key(tmp_path):
    scenario = tmp_path / "sc.toml"
    text = shipped("obstacle")
    for big, match in (("1" + "0" * 400, "controller.max_velocity: an integer of 1329 bits is too large"), ("1" + "0" * 5000, "invalid TOML")):
        scenario.write_text(text.replace("max_velocity = 1.0", f"max_velocity = {big}", 1))
        proc = cli("run", scenario, "--no-plots")
        assert proc.returncode == 1 and "kinstack: error:" in proc.stderr and match in proc.stderr, proc.stderr
        assert "Traceback" not in proc.stderr


@pytest.mark.parametrize("out, match", [("afile", "exists and is not a folder"), ("/proc/kinstack_out", "cannot be written")])
def test_an_output_folder_that_cannot_be_written_is_named(tmp_path, out, match):
    (tmp_path / "afile").write_text("x")
    proc = cli("run", "obstacle", "--no-plots", "--out", out, cwd=tmp_path)
    assert proc.returncode == 1 and match in proc.stderr and "Traceback" not in proc.stderr, proc.stderr


def full_disk(tmp_path: Path, command: str, size="160k") -> subprocess.CompletedProcess:
    """`command` in a private mount namespace (unshare: no root needed, nothing leaks) with a tiny
    tmpfs at tmp_path/disk, the disk that fills up."""
    assert shutil.which("unshare"), "unshare (util-linux) is needed"
    disk = tmp_path / "disk"
    disk.mkdir()
    script = f"mount -t tmpfs -o size={size} tmpfs {disk} && exec {command}"
    return subprocess.run(["unshare", "-rm", "sh", "-c", script], capture_output=True, text=True, timeout=120)


def test_stream_onto_a_full_disk_is_an_error_not_sigbus(tmp_path):
    # The memory-mapped .npy files used to be sparse: the first page written past the free space
    # killed the run with SIGBUS. Their blocks are reserved up front now.
    proc = full_disk(tmp_path, f"{sys.executable} -m kinstack.cli run obstacle --stream --no-plots --out {tmp_path}/disk/run")
    assert proc.returncode == 1, (proc.returncode, proc.stderr[-2000:])
    assert "kinstack: error: cannot write" in proc.stderr and "no space left on device" in proc.stderr
    assert "Traceback" not in proc.stderr


def test_a_full_disk_leaves_no_partial_log(tmp_path):
    # obstacle's log.npz has about 900 kB: it cannot fit; no truncated log.npz may remain.
    proc = full_disk(tmp_path, f"sh -c '{sys.executable} -m kinstack.cli run obstacle --no-plots --out {tmp_path}/disk/run; "
                               f"echo rc=$?; ls -A {tmp_path}/disk/run'", size="400k")
    assert "kinstack: error: cannot write" in proc.stderr and "log.npz': no space left on device" in proc.stderr, proc.stderr
    assert "rc=1" in proc.stdout and proc.stdout.split("rc=1")[1].split() == []  # nothing left in the folder


@pytest.fixture(scope="module")
def good_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("run")
    run_scenario("obstacle", out_dir=out, duration=1.0, plots=False)
    return out


def corrupt(good: Path, into: Path, change) -> Path:
    shutil.copytree(good, into)
    change(into)
    return into


def rewrite_log(folder: Path, edit):
    with np.load(folder / "log.npz") as data:
        arrays = {k: data[k] for k in data.files}
    edit(arrays)
    np.savez(folder / "log.npz", **arrays)


CORRUPTIONS = {
    "truncated": (lambda d: (d / "log.npz").write_bytes((d / "log.npz").read_bytes()[:5000]), "not a readable kinstack run log"),
    "random": (lambda d: (d / "log.npz").write_bytes(np.random.default_rng(0).bytes(4000)), "not a readable kinstack run log"),
    "empty": (lambda d: (d / "log.npz").write_bytes(b""), "not a readable kinstack run log"),
    "a plain npy": (lambda d: np.save(d / "log.npy", np.zeros(3)) or (d / "log.npy").rename(d / "log.npz"), "not a .npz archive"),
    "missing series": (lambda d: rewrite_log(d, lambda a: a.pop("eta")), "it has no 'eta' series"),
    "zero steps": (lambda d: rewrite_log(d, lambda a: a.update({k: v[:0] for k, v in a.items() if v.ndim and len(v) == len(a["t"])})),
                   "'t' must hold at least one time"),
    "reversed time": (lambda d: rewrite_log(d, lambda a: a.update(t=a["t"][::-1].copy())), "strictly increasing"),
    "wrong shape": (lambda d: rewrite_log(d, lambda a: a.update(q=a["q"][:, :1].copy())), "'q' has shape"),
    "object arrays": (lambda d: rewrite_log(d, lambda a: a.update(eta=a["eta"].astype(object))), "not a readable kinstack run log"),
    "bad scene json": (lambda d: (d / "scene.json").write_text("{not json"), "is not valid JSON"),
    "scene not an object": (lambda d: (d / "scene.json").write_text("[1, 2]"), "expected a JSON object"),
    "bad goals": (lambda d: (d / "scene.json").write_text(json.dumps({**json.loads((d / "scene.json").read_text()), "goals": [[1, "x"]]})),
                  "'goals' must be a list of [x, y, z] points"),
    "bad shape": (lambda d: (d / "scene.json").write_text(json.dumps({**json.loads((d / "scene.json").read_text()),
                                                                     "world_shapes": [{"type": "sphere", "name": "s", "a": [0, 0]}]})),
                  "world_shapes[0] (sphere): 'a' is missing"),
    "bad robot": (lambda d: (d / "scene.json").write_text(json.dumps({**json.loads((d / "scene.json").read_text()), "robot": {"urdf": 3}})),
                  "'robot' must be an object"),
    "bad bodies": (lambda d: (d / "scene.json").write_text(json.dumps({**json.loads((d / "scene.json").read_text()),
                                                                      "robot_bodies": [{"frame": 1, "type": "sphere"}]})),
                   "robot_bodies[0]"),
}


@pytest.mark.parametrize("what", sorted(CORRUPTIONS))
@pytest.mark.parametrize("command", [["export", "--format", "csv"], ["export", "--format", "mcap"], ["view", "--port", "0"]])
def test_a_corrupt_run_folder_is_a_clear_error_in_every_reader(good_run, tmp_path, what, command):
    change, match = CORRUPTIONS[what]
    folder = corrupt(good_run, tmp_path / "run", change)
    proc = cli(command[0], folder, *command[1:], timeout=60)
    assert proc.returncode == 1, (proc.returncode, proc.stderr[-2000:])
    assert "kinstack: error:" in proc.stderr and match in proc.stderr and "Traceback" not in proc.stderr, proc.stderr


def test_a_diverged_run_can_still_be_viewed_and_exported(good_run, tmp_path):
    from mcap.reader import make_reader

    from kinstack import viewer

    folder = corrupt(good_run, tmp_path / "run", lambda d: rewrite_log(d, lambda a: (a["eta"].__setitem__(slice(5, None), np.nan),
                                                                                     a["q"].__setitem__(slice(5, None), np.nan))))
    out = E.to_mcap(folder)
    with out.open("rb") as f:
        tf = [json.loads(m.data) for _, c, m in make_reader(f).iter_messages() if c.topic == "/tf"]
    assert len(tf[0]["transforms"]) > 0 and tf[-1]["transforms"] == []  # finite steps posed, the NaN ones empty
    with out.open("rb") as f:
        joints = [json.loads(m.data) for _, c, m in make_reader(f).iter_messages() if c.topic == "/joint_states"]
    assert joints[-1]["position"] == [None] * len(joints[-1]["position"])  # valid JSON: null, not NaN
    assert E.to_csv(folder).is_file()
    v = viewer.view(folder, port=0, block=False)
    try:
        v.set_time(float(np.load(folder / "log.npz")["t"][-1]))  # a NaN state: the robot stays where it was
    finally:
        v.server.stop()


@pytest.mark.parametrize("name", ["log.npz", "scene.json", "summary.json"])
def test_an_export_never_overwrites_the_runs_own_files(good_run, tmp_path, name):
    folder = corrupt(good_run, tmp_path / "run", lambda d: None)
    before = (folder / name).read_bytes()
    for fmt in ("csv", "mcap"):
        proc = cli("export", folder, "--format", fmt, "--out", folder / name)
        assert proc.returncode == 1 and "is one of the run's own files" in proc.stderr, proc.stderr
    assert (folder / name).read_bytes() == before


def test_every_export_draws_a_world_shape_as_the_same_primitives():
    """kinstack.export.shape_primitives, which the MCAP scene and the ROS 2 markers and bags
    share: a sphere at its centre, a capsule as a cylinder along its axis between two end
    spheres, a plane as a thin slab whose z is its normal on its border; an unknown type is a
    named error."""
    (kind, p, R, size), = E.shape_primitives({"type": "sphere", "a": [1.0, 2.0, 3.0], "radius": 0.25})
    assert kind == "sphere" and p.tolist() == [1.0, 2.0, 3.0] and size == [0.5, 0.5, 0.5]
    a, b = np.array([0.0, 0.0, 1.0]), np.array([0.3, 0.4, 1.0])
    prims = E.shape_primitives({"type": "capsule", "a": a, "b": b, "radius": 0.1})
    assert [k for k, *_ in prims] == ["cylinder", "sphere", "sphere"]
    _, p, R, size = prims[0]
    np.testing.assert_allclose(p, (a + b) / 2)
    np.testing.assert_allclose(R[:, 2], (b - a) / 0.5, atol=1e-12)  # the cylinder's axis along the capsule's
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
    assert size == pytest.approx([0.2, 0.2, 0.5])
    np.testing.assert_allclose([prims[1][1], prims[2][1]], [a, b])
    (kind, p, R, size), = E.shape_primitives({"type": "plane", "normal": [0.0, -1.0, 0.0], "offset": -0.47})
    assert kind == "cube" and size == [E.PLANE_SIZE, E.PLANE_SIZE, E.PLANE_THICKNESS]
    np.testing.assert_allclose(p, [0.0, 0.47, 0.0])  # n . p = offset: on the plane
    np.testing.assert_allclose(R[:, 2], [0.0, -1.0, 0.0], atol=1e-12)
    with pytest.raises(E.InvalidArgumentError, match="world shape 'cone': unknown type 'cone'"):
        E.shape_primitives({"type": "cone", "name": "cone"})


def _kinstack(*args, stdin=None, shell=None):
    if shell is not None:
        return subprocess.run(shell, shell=True, capture_output=True, text=True, timeout=300)
    return subprocess.run([sys.executable, "-m", "kinstack", *map(str, args)], capture_output=True, text=True, timeout=300)


def test_the_command_lines_small_things(tmp_path):
    """Issue #34 item 21: ``python -m kinstack`` failed (no __main__); ``kinstack list | head``
    ended with a BrokenPipeError traceback; ``--help`` left rosbag2 out of export; the summary
    printed ``min obstacle clearance: n/a`` when clearance tasks hold the obstacles."""
    r = _kinstack("--help")
    assert r.returncode == 0 and "mcap|rosbag2|csv" in r.stdout, r.stderr
    head = _kinstack(shell=f"{sys.executable} -m kinstack list | head -n 1")
    assert head.stdout.strip() and "Traceback" not in head.stderr and "BrokenPipe" not in head.stderr, head.stderr
    r = _kinstack("run", "uvms_intervention", "--duration", "1", "--no-plots", "--out", tmp_path / "uvms")
    line = next(x for x in r.stdout.splitlines() if "min obstacle clearance" in x)
    assert "n/a" not in line and "(clearance tasks)" in line, line


def test_the_set_task_plot_keeps_each_curves_nearest_approach_in_view(tmp_path, monkeypatch):
    """Issue #34 item 21: set_tasks.png fixed a long approach's y axis near the limit, so a curve
    that stayed farther away showed nothing."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from kinstack import plots

    log, _ = run_scenario("uvms_intervention", out_dir=None, duration=2.0, plots=False)
    limits = {}
    real_save = plots._save

    def keep(fig, path):
        limits.update({ax.get_title(): ax.get_ylim() for ax in fig.axes if ax.get_title()})
        return real_save(fig, path)

    monkeypatch.setattr(plots, "_save", keep)
    plots.plot_set_tasks(log, tmp_path / "set_tasks.png")
    index = {n: i for i, n in enumerate(log.task_names)}
    checked = 0
    for name, (bound, limit, on, off) in log.set_task_thresholds.items():
        m = log.task_margins[:, index[name]]
        sigma = limit + m if bound == "lower" else limit - m
        if not np.isfinite(sigma).any():
            continue
        near = np.nanmin(sigma) if bound == "lower" else np.nanmax(sigma)
        lo, hi = limits[name]
        assert lo <= near <= hi, (name, near, (lo, hi))
        checked += 1
    assert checked >= 3
    plt.close("all")
