"""Packaging: type stubs, shipped URDFs and the command line stay in step with the code."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import kinstack
from conftest import ROOT, URDF_DIR, load_generator, require


def test_committed_stubs_match_the_module(tmp_path):
    stubgen = shutil.which("pybind11-stubgen", path=str(Path(sys.executable).parent))
    if stubgen is None:
        require("pybind11_stubgen", "the stub generator")  # fails in CI, skips elsewhere
        pytest.skip("pybind11-stubgen is importable but its command is not beside this interpreter")
    subprocess.run([stubgen, "kinstack._core", "--numpy-array-use-type-var", "-o", str(tmp_path)], check=True, capture_output=True)
    generated_dir = tmp_path / "kinstack" / "_core"
    committed_dir = ROOT / "python" / "kinstack" / "_core"
    generated = sorted(p.name for p in generated_dir.glob("*.pyi"))
    assert generated == sorted(p.name for p in committed_dir.glob("*.pyi")), "stub files differ: run scripts/stubs.sh"
    for name in generated:
        assert (generated_dir / name).read_text() == (committed_dir / name).read_text(), f"{name} is stale: run scripts/stubs.sh"


def test_committed_urdfs_match_the_generator():
    gen = load_generator()
    for name, make in gen.ROBOTS.items():
        assert (URDF_DIR / name).read_text() == make(), f"urdf/{name} is stale: run python urdf/generate.py"


def test_shipped_urdfs_are_the_repository_ones():
    for name in kinstack.robots.ROBOTS:
        shipped = kinstack.urdf_path(name)
        assert shipped.read_text() == (URDF_DIR / shipped.name).read_text()


def test_load_robot_and_unknown_name():
    robot = kinstack.load_robot("girona500_arm")
    assert robot.base_axes == ("yaw", "x", "y", "z")
    assert kinstack.load_robot("girona500_arm", base="fixed").dof == 4
    with pytest.raises(kinstack.InvalidArgumentError, match="shipped robots: arm7, bluerov2_alpha, car_arm, girona500_arm, kobuki_swift, multirotor_arm"):
        kinstack.load_robot("nautilus")


def test_cli_demo_prints_pose_and_jacobian():
    out = subprocess.run([sys.executable, "-m", "kinstack.cli", "demo"], check=True, capture_output=True, text=True).stdout
    assert "T_world_tip" in out and "J_world_tip" in out
    robot = kinstack.load_robot("girona500_arm")
    T = robot.ee_pose(np.array([1.0, 2.0, 5.0, 0.05, -0.03, 0.7]), np.full(4, 0.3))
    assert f"{T[0, 3]:.4f}" in out


def test_cli_reports_errors_cleanly():
    proc = subprocess.run([sys.executable, "-m", "kinstack.cli", "demo", "--base", "hovercraft"], capture_output=True, text=True)
    assert proc.returncode == 1
    assert "unknown base preset" in proc.stderr and "Traceback" not in proc.stderr


def test_missing_oracles_fail_in_ci_and_skip_elsewhere(monkeypatch):
    monkeypatch.setenv("KINSTACK_REQUIRE_TEST_DEPS", "1")
    with pytest.raises(pytest.fail.Exception, match="no_such_oracle_module is not installed"):
        require("no_such_oracle_module", "a test")
    monkeypatch.delenv("KINSTACK_REQUIRE_TEST_DEPS")
    with pytest.raises(pytest.skip.Exception):
        require("no_such_oracle_module", "a test")
    assert require("numpy", "a test") is np


def _import_graph() -> dict[str, set[str]]:
    """kinstack's modules (``scenario``, ``scenario.schema``, ...) and the kinstack modules each
    imports, anywhere in its body (imports inside functions count: a cycle through one still
    ties the modules together)."""
    import ast

    package = ROOT / "python" / "kinstack"
    files = {".".join(f.relative_to(package).with_suffix("").parts).removesuffix(".__init__"): f
             for f in package.rglob("*.py")}
    files["kinstack"] = files.pop("__init__")  # the package's face, a module like the others

    def module_of(dotted: str) -> str | None:
        if dotted == "kinstack._core" or dotted.startswith("kinstack._core."):
            return None  # the compiled core: imports nothing of the Python package
        name = dotted.removeprefix("kinstack").removeprefix(".")
        while name and name not in files:
            name = name.rpartition(".")[0]
        return name or "kinstack"

    graph = {}
    for name, f in files.items():
        deps = set()
        for node in ast.walk(ast.parse(f.read_text())):
            if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("kinstack"):
                for a in node.names:  # `from kinstack.scenario import schema` imports the submodule
                    deps.add(module_of(f"{node.module}.{a.name}"))
            elif isinstance(node, ast.Import):
                deps |= {module_of(a.name) for a in node.names if a.name.startswith("kinstack.")}
        graph[name] = {d for d in deps if d and d != name and not name.startswith(d + ".")}
    return graph


def test_the_python_import_graph_has_no_cycle():
    graph = _import_graph()
    assert graph["sim"] >= {"bases", "tasks"} and "sim" in graph["runner"]  # the graph is read
    assert graph["dynamics"] >= {"bases"} and "geometry" in graph["bases"]
    assert graph["scenario.task_tables"] >= {"scenario.schema", "scenario.context", "tasks"}
    done, path = set(), []

    def visit(module):
        if module in path:
            raise AssertionError("import cycle: " + " -> ".join(path[path.index(module):] + [module]))
        if module in done:
            return
        path.append(module)
        for dep in sorted(graph.get(module, ())):
            visit(dep)
        path.pop()
        done.add(module)

    for module in sorted(graph):
        visit(module)
    # the package's face imports the compiled core, the tasks and the robots' loader, and loads
    # the other submodules on first use (so no submodule's import reaches back into it)
    assert graph["kinstack"] == {"tasks", "robots"}, graph["kinstack"]
    # the bottom layer imports nothing of kinstack but itself
    for bottom in ("geometry", "thruster_layouts"):
        assert graph[bottom] == set(), (bottom, graph[bottom])


def test_no_module_adds_methods_to_another_modules_class():
    """Issue #35 item 5: a class's methods are defined where the class is (the compiled core's
    classes in its bindings), not assigned from another module (``Robot.from_mjcf = ...`` made
    the package face import the MuJoCo package, an import circle grimp saw and this graph did not)."""
    import ast

    package = ROOT / "python" / "kinstack"
    assigned = []
    for f in package.rglob("*.py"):
        tree = ast.parse(f.read_text())
        imported = {a.asname or a.name for node in tree.body if isinstance(node, ast.ImportFrom) and node.module
                    and node.module.startswith("kinstack") for a in node.names}
        for node in tree.body:
            targets = node.targets if isinstance(node, ast.Assign) else [node.target] if isinstance(node, ast.AnnAssign) else []
            for t in targets:
                if isinstance(t, ast.Attribute) and isinstance(t.value, ast.Name) and t.value.id in imported:
                    assigned.append(f"{f.relative_to(package)}:{node.lineno}: {t.value.id}.{t.attr}")
    assert assigned == [], assigned


def test_a_users_cmake_build_is_the_libraries_alone(tmp_path):
    """Issue #34 item 20: `cmake -S . -B build && cmake --build build` built every test and example
    (KINSTACK_BUILD_TESTS was on at the top level): 14 minutes. With the defaults, the build's
    targets are the libraries (and what installs them), no test or example."""
    build = tmp_path / "build"
    subprocess.run(["cmake", "-S", str(ROOT), "-B", str(build), "-DCMAKE_BUILD_TYPE=Release"], check=True,
                   capture_output=True, text=True, timeout=300)
    targets = subprocess.run(["cmake", "--build", str(build), "--target", "help"], check=True, capture_output=True,
                             text=True, timeout=120).stdout
    assert "kinstack_core" in targets and "kinstack_sim" in targets
    assert "test_kinematics" not in targets and "test_ros2_cdr" not in targets and "example" not in targets.lower(), targets


def test_the_architecture_page_names_every_folder_and_library_of_the_tree():
    """The architecture page cannot go stale unnoticed (issue #35 item 1): every folder of the
    C++ sources and headers and of the Python package, and every library target of
    cpp/CMakeLists.txt, is named on docs/site/architecture.md."""
    import re

    page = (ROOT / "docs" / "site" / "architecture.md").read_text()
    folders = [p for base in ("cpp/src", "cpp/include/kinstack", "cpp/bindings", "python/kinstack")
               for p in [ROOT / base, *(ROOT / base).rglob("*")] if p.is_dir() and "__pycache__" not in p.parts]
    missing = []
    for f in folders:
        rel = f.relative_to(ROOT).as_posix()
        short = f.name
        if f"`{rel}/`" not in page and f"`{rel}`" not in page and f"`{short}`" not in page and f"{rel}/" not in page:
            missing.append(rel)
    targets = re.findall(r"kinstack_library\(\w+ (\w+)\)", (ROOT / "cpp" / "CMakeLists.txt").read_text())
    assert {"core", "sim", "ros2", "urdf"} <= set(targets)
    missing += [f"kinstack::{t}" for t in targets if f"`kinstack::{t}`" not in page]
    assert not missing, f"docs/site/architecture.md does not name: {missing}"


def test_results_holds_only_what_the_pages_show():
    """results/ in git: the figures the README and the docs pages show (1.5 MB at most in all) and
    the small summaries their numbers come from (and the tuning's best scenario); logs, tables and
    failures are what the commands the docs give produce, not committed."""
    tracked = subprocess.run(["git", "ls-files", "results"], cwd=ROOT, capture_output=True, text=True,
                             check=True).stdout.split()
    assert tracked, "results/ is empty: the pages' figures are missing"
    pages = "\n".join(p.read_text() for p in [ROOT / "README.md", *(ROOT / "docs").rglob("*.md")])
    images = [f for f in tracked if f.endswith((".png", ".gif", ".svg", ".jpg"))]
    shown = [f for f in images if f in pages]
    assert sorted(shown) == sorted(images), f"figures no page shows: {sorted(set(images) - set(shown))}"
    total = sum((ROOT / f).stat().st_size for f in images)
    assert total <= 1.5 * 2**20, f"the figures in results/ take {total / 2**20:.2f} MB (at most 1.5)"
    other = [f for f in tracked if f not in images]
    summaries = [f for f in other if f.endswith((".json", ".md", ".toml")) and "/failures/" not in f
                 and (ROOT / f).stat().st_size < 64 * 1024]
    assert summaries == other, f"results/ holds more than figures and small summaries: {sorted(set(other) - set(summaries))}"


def test_one_optional_import_helper_names_the_extra(monkeypatch):
    """Issue 35 item 4: four helpers imported the extras, each with its own message; one now
    (kinstack.extras.require), whose table of extras is pyproject.toml's."""
    import importlib
    import tomllib

    from kinstack import extras

    extras_in_pyproject = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["optional-dependencies"]
    assert set(extras.EXTRAS) <= set(extras_in_pyproject)
    real = importlib.import_module

    def fake(name, *a, **k):
        if name.split(".")[0] == "viser":
            raise ModuleNotFoundError(f"No module named {name!r}", name=name)
        return real(name, *a, **k)

    monkeypatch.setattr(importlib, "import_module", fake)
    with pytest.raises(kinstack.InvalidArgumentError, match=r"the viewer needs the viser package: pip install 'kinstack\[viewer\]'"):
        extras.require("viser", "the viewer", "viewer")
    with pytest.raises(ValueError, match="does not provide"):
        extras.require("viser", "the viewer", "mujoco")
    # No other module raises an error of its own for a missing extra.
    import re

    own = re.compile(r"Error\([^\n]*pip install")
    for path in (ROOT / "python" / "kinstack").rglob("*.py"):
        if path.name != "extras.py":
            assert not own.search(path.read_text()), path
