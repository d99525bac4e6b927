"""Tests of latnav's Python bindings (python/, docs/python.md), run by CTest with Debian's pytest:

    ctest --test-dir build -R python            # or, by hand:
    PYTHONPATH=build/python LATNAV_BIN=build/latnav /usr/bin/python3 -m pytest tests/python

Environment: PYTHONPATH names the build tree's module folder; LATNAV_BIN the latnav CLI of the same
build (plans are compared with its `--json` output); LATNAV_SOURCE_DIR the source tree (default: two
folders up); LATNAV_DATA ../shared/data (tests that need it skip, saying so, without it);
LATNAV_BUILD_DIR, CMAKE_COMMAND and LATNAV_PYTHON_INSTALL_DIR for the installed-tree test. No test asserts wall-clock time.
"""
import json
import math
import os
import pathlib
import subprocess
import sys

import numpy as np
import pytest

import latnav

SOURCE = pathlib.Path(os.environ.get("LATNAV_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
CAMPUS = SOURCE / "examples" / "maps" / "campus.yaml"


def latnav_bin():
    path = os.environ.get("LATNAV_BIN")
    if not path or not os.path.exists(path):
        pytest.skip("LATNAV_BIN is not set to the latnav CLI (CTest sets it)")
    return path


def data_dir():
    path = os.environ.get("LATNAV_DATA")
    if not path or not os.path.isdir(path):
        pytest.skip("LATNAV_DATA is not set (../shared/data): the depot map is not available")
    return pathlib.Path(path)


def cli_plan(*args):
    """`latnav --json plan ARGS` as a dict (exit code 0 required: solved)."""
    r = subprocess.run([latnav_bin(), "--json", "--log-level", "error", "plan", *args], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    # With a baseline profile the CLI prints "planner: NAME" before the JSON object (even with
    # --json); the object is the rest.
    return json.loads(r.stdout[r.stdout.index("{"):])


def astar_profile(tmp_path, source="baseline.yaml"):
    """A copy of a shipped profile whose lattice search is plain A* without a time limit (the same
    optimal cost on any machine), its static map given as an absolute path."""
    text = (SOURCE / "profiles" / source).read_text()
    text = text.replace("../examples/maps/campus.yaml", str(CAMPUS))
    head, _, _ = text.partition("planner:\n")
    path = tmp_path / ("astar_" + source)
    path.write_text(head + "planner:\n  algorithm: astar\n  time_limit_s: 0\n")
    return path


# ------------------------------------------------------------------------------------------------
# Plans: the same problem through Python and through the CLI gives the same result.

def test_lattice_plan_cost_equals_cli(tmp_path):
    profile_file = astar_profile(tmp_path)
    start, goal = (3.0, 3.0, 0.0), (57.0, 37.0, 1.57)
    cli = cli_plan("--profile", str(profile_file), "--start", "3,3,0", "--goal", "57,37,1.57")

    profile = latnav.load_profile(str(profile_file))
    assert profile.planner_kind == "lattice" and profile.planner.algorithm == "astar"
    stack = latnav.build_stack(profile)
    result = stack.plan(start, goal)

    assert result.status == latnav.PlannerStatus.SOLVED and str(result.status) == cli["status"] == "solved"
    assert result.cost == pytest.approx(cli["cost"], rel=1e-12)
    assert result.expansions == cli["expansions"]
    assert result.states.shape == (cli["states"], 3) and result.poses.shape == (cli["states"], 3)
    assert result.poses.dtype == np.float64 and result.states.dtype == np.int32
    np.testing.assert_allclose(result.poses[0, :2], start[:2], atol=profile.footprint.max())  # within a cell of the start
    assert np.hypot(*(result.poses[-1, :2] - goal[:2])) < 0.1
    assert result.cumulative_cost[0] == 0.0 and result.cumulative_cost[-1] == pytest.approx(result.cost)
    assert result.dense_poses.shape[0] > result.poses.shape[0]
    # The pose array views the result's own vector (no copy) and is read-only.
    assert result.poses.base is result and not result.poses.flags.writeable


def test_grid_profile_and_grid_planner_equal_cli():
    start, goal = (3.0, 3.0, 0.0), (57.0, 37.0, 1.57)
    cli = cli_plan("--profile", str(SOURCE / "profiles" / "grid.yaml"), "--start", "3,3,0", "--goal", "57,37,1.57")

    profile = latnav.load_profile(str(SOURCE / "profiles" / "grid.yaml"))
    assert profile.planner_kind == "grid" and profile.planner_name == "grid"
    stack = latnav.build_stack(profile, map_file=str(CAMPUS))
    result = stack.plan(start, goal)
    assert str(result.status) == cli["status"] == "solved"
    assert result.cost == pytest.approx(cli["cost"], rel=1e-12)
    assert result.expansions == cli["expansions"]
    assert result.states.shape == (0, 3)  # the baselines fill poses only

    # The grid planner of baselines/ directly on the stack's master snapshot: the same search.
    planner = latnav.GridPlanner.from_stack(stack)
    direct = planner.plan(start[:2], goal[:2], profile.grid)
    assert direct.cost == pytest.approx(result.cost, rel=1e-12)
    np.testing.assert_array_equal(direct.points, result.poses[:, :2])
    assert planner.path_cost(direct.cells, profile.grid.base_cost_per_m) == pytest.approx(direct.cost)

    # The master costs are a read-only view of the immutable snapshot the planners read.
    master = stack.master_costs()
    assert master.shape == stack.geometry.shape == (400, 600) and master.dtype == np.float32
    assert not master.flags.writeable and np.isinf(master).any()


def test_grid_planner_on_numpy_costs():
    costs = np.zeros((10, 12), dtype=np.float32)  # (height, width), row = y
    planner = latnav.GridPlanner(costs, resolution_m=0.5)
    straight = planner.plan_cells((0, 0), (3, 0))
    assert straight.status == latnav.PlannerStatus.SOLVED
    assert straight.cost == pytest.approx(1.5) and straight.length_m == pytest.approx(1.5)  # 3 cells of 0.5 m
    diagonal = planner.plan_cells((0, 0), (2, 2))
    assert diagonal.cost == pytest.approx(2 * math.sqrt(2) * 0.5)
    np.testing.assert_array_equal(diagonal.cells, [[0, 0], [1, 1], [2, 2]])

    # A wall with one gap: the path goes through the gap; a cell of cost c adds c per metre.
    walled = np.zeros((10, 12), dtype=np.float32)
    walled[:, 5] = np.inf
    walled[8, 5] = 0.0
    r = latnav.GridPlanner(walled).plan_cells((0, 0), (11, 0))
    assert r.status == latnav.PlannerStatus.SOLVED and (r.cells == [5, 8]).all(axis=1).any()
    walled[8, 5] = np.inf
    assert latnav.GridPlanner(walled).plan_cells((0, 0), (11, 0)).status == latnav.PlannerStatus.NO_PATH
    assert latnav.GridPlanner(walled).plan_cells((0, 0), (11, 0)).cost is None


def test_depot_plan_equals_cli():
    depot = data_dir() / "maps" / "depot.yaml"
    ros_map = latnav.read_ros_map(str(depot))
    assert ros_map.geometry.resolution_m == 0.05 and ros_map.mode == latnav.RosMapMode.TRINARY
    occupied, free, unknown = ros_map.count_trinary()
    assert occupied + free + unknown == ros_map.occupancy.size and occupied > 0 and free > 0

    cli = cli_plan("--profile", str(SOURCE / "profiles" / "grid.yaml"), "--map", str(depot), "--start", "2,2,0",
                   "--goal", "25,12,1.57")
    stack = latnav.build_stack(latnav.load_profile(str(SOURCE / "profiles" / "grid.yaml")), map_file=str(depot))
    result = stack.plan((2.0, 2.0, 0.0), (25.0, 12.0, 1.57))
    assert str(result.status) == cli["status"] and result.cost == pytest.approx(cli["cost"], rel=1e-12)


def test_ros_map_views_and_costs(tmp_path):
    occupancy = np.zeros((20, 30), dtype=np.float32)
    occupancy[5, 7] = 1.0
    occupancy[0, :] = np.nan
    latnav.write_ros_map(str(tmp_path / "m.yaml"), occupancy, 0.2, (1.0, -2.0))
    m = latnav.read_ros_map(str(tmp_path / "m.yaml"))
    assert m.geometry == latnav.GridGeometry(30, 20, 0.2, (1.0, -2.0))
    assert m.occupancy.shape == (20, 30) and m.occupancy.base is m and not m.occupancy.flags.writeable
    assert m.occupancy[5, 7] == 1.0 and np.isnan(m.occupancy[0]).all() and m.occupancy[10, 10] == 0.0
    costs = m.to_cost_grid(unknown_cost=7.0)
    assert costs[5, 7] == np.inf and (costs[0] == 7.0).all() and costs[10, 10] == 0.0
    assert m.count_trinary() == (1, 20 * 30 - 30 - 1, 30)


# ------------------------------------------------------------------------------------------------
# Errors: latnav's messages, verbatim, as latnav.Error.

def test_several_scan_logs_fuse_as_their_concatenation(tmp_path):
    # The CARMEN fixture's two scans, split into two logs (each with the header that sets the range).
    lines = (SOURCE / "tests" / "data" / "carmen" / "flaser_small.log").read_text().splitlines(keepends=True)
    header = [l for l in lines if not l.startswith(("FLASER", "ODOM"))]
    scans = [l for l in lines if l.startswith("FLASER")]
    assert len(scans) == 2
    first, second = tmp_path / "first.log", tmp_path / "second.log"
    first.write_text("".join(header + scans[:1]))
    second.write_text("".join(header + scans[1:]))
    profile = latnav.load_profile(str(SOURCE / "profiles" / "baseline.yaml"))
    g = latnav.GridGeometry(160, 80, 0.1, (-7.0, -2.0))  # `latnav map build` of the fixture at 0.1 m
    whole = latnav.build_stack(profile, geometry=g, scans_file=str(SOURCE / "tests" / "data" / "carmen" / "flaser_small.log"))
    parts = latnav.build_stack(profile, geometry=g, scan_files=[str(first), str(second)])
    mixed = latnav.build_stack(profile, geometry=g, scans_file=str(first), scan_files=[str(second)])
    alone = latnav.build_stack(profile, geometry=g, scan_files=[str(first)])
    np.testing.assert_array_equal(parts.master_costs(), whole.master_costs())
    np.testing.assert_array_equal(mixed.master_costs(), whole.master_costs())
    # The second log's scan is not lost: without it the map differs.
    assert not np.array_equal(alone.master_costs(), whole.master_costs())
    with pytest.raises(latnav.Error, match="no_such.log"):
        latnav.build_stack(profile, geometry=g, scan_files=[str(first), str(tmp_path / "no_such.log")])


def test_missing_files_raise_latnav_error_naming_the_file(tmp_path):
    missing = tmp_path / "nowhere.yaml"
    for load in (latnav.read_ros_map, latnav.load_profile, latnav.FeatureSet.load, latnav.Behaviour.load,
                 latnav.DemonstratorParams.load, latnav.read_world):
        with pytest.raises(latnav.Error) as info:
            load(str(missing))
        assert isinstance(info.value, RuntimeError)
        assert str(missing) in str(info.value), (load, str(info.value))
    with pytest.raises(latnav.Error, match="nowhere.yaml: cannot open map YAML"):
        latnav.read_ros_map(str(missing))


def test_error_message_is_the_clis_verbatim(tmp_path):
    missing = tmp_path / "nowhere.yaml"
    r = subprocess.run([latnav_bin(), "plan", "--profile", str(missing), "--start", "1,1,0", "--goal", "2,2,0"],
                       capture_output=True, text=True)
    assert r.returncode == 2
    with pytest.raises(latnav.Error) as info:
        latnav.load_profile(str(missing))
    assert r.stderr.strip() == "latnav: error: " + str(info.value)


def test_bad_arguments():
    with pytest.raises(latnav.Error, match="expected one of astar, wastar, arastar, got 'dijkstra-ish'"):
        latnav.PlannerParams().algorithm = "dijkstra-ish"
    with pytest.raises(ValueError, match=r"expected an \(N, 2\) array"):
        latnav.modified_hausdorff(np.zeros(3), np.zeros((2, 2)))
    with pytest.raises(latnav.Error, match=r"unknown world kind 'atlantis' \(expected intersection, village"):
        latnav.generate_world("atlantis")
    with pytest.raises(ValueError, match="at least one demonstration"):
        latnav.train_max_ent([])


# ------------------------------------------------------------------------------------------------
# Metrics

def test_modified_hausdorff_hand_computed():
    a = np.array([[0.0, 0.0], [2.0, 0.0]])
    b = np.array([[0.0, 1.0], [0.0, 3.0]])
    # h(A, B): (0,0) is 1 from (0,1); (2,0) is sqrt(5) from (0,1): mean (1 + sqrt 5) / 2.
    assert latnav.modified_hausdorff(a, b) == pytest.approx((1.0 + math.sqrt(5.0)) / 2.0, rel=1e-15)
    # h(B, A): (0,1) is 1 from (0,0); (0,3) is 3 from (0,0): mean 2.
    assert latnav.modified_hausdorff(b, a) == pytest.approx(2.0, rel=1e-15)
    assert latnav.symmetric_modified_hausdorff(a, b) == pytest.approx(2.0, rel=1e-15)
    assert latnav.modified_hausdorff(a, a) == 0.0
    # Poses (N, 3): the heading column is ignored; integer arrays are converted.
    assert latnav.modified_hausdorff(np.array([[0, 0, 1.0], [2, 0, -1.0]]), b) == pytest.approx((1 + math.sqrt(5)) / 2)
    assert math.isnan(latnav.modified_hausdorff(np.zeros((0, 2)), b))
    pts = latnav.resample_polyline(np.array([[0.0, 0.0], [1.0, 0.0]]), 0.25)
    np.testing.assert_allclose(pts, [[0, 0], [0.25, 0], [0.5, 0], [0.75, 0], [1, 0]])


# ------------------------------------------------------------------------------------------------
# Feature stacks

ROAD_GRASS_SET = """
name: road_grass
bias: false
maps:
  - source: road
    radii: [2]
  - source: grass
"""

# Training's set: the two terrains alone, so that each weight is the log-cost of one terrain.
ROAD_GRASS_PLAIN_SET = """
name: road_grass_plain
bias: false
maps:
  - source: road
  - source: grass
"""


def road_grass_maps(width=30, height=16):
    """A road that detours (up the left, along the top, down the right) around grass: the straight
    way from (2, 2) to (27, 2) is across grass, the road's three times as long."""
    road = np.zeros((height, width), dtype=np.uint8)
    road[2:13, 1:4] = 1
    road[10:13, 1:29] = 1
    road[2:13, 26:29] = 1
    return {"road": road, "grass": (1 - road).astype(np.uint8)}


def test_feature_stack_is_a_zero_copy_view():
    fs = latnav.FeatureSet.parse(ROAD_GRASS_SET, "road_grass.yaml")
    assert fs.feature_names() == ["road", "road_blur2", "grass"]
    maps = road_grass_maps()
    stack = latnav.build_feature_stack(fs, maps, resolution_m=0.5, origin=(10.0, 20.0))
    assert stack.names == fs.feature_names() and stack.count == 3
    assert stack.geometry == latnav.GridGeometry(30, 16, 0.5, (10.0, 20.0))

    values = stack.values
    assert values.shape == (16, 30, 3) and values.dtype == np.float32
    # The view is the C++ stack's storage: its base is the stack, every access sees the same memory,
    # one feature's strided view lies inside it, and it cannot be written.
    assert values.base is stack
    assert values.__array_interface__["data"][0] == stack.values.__array_interface__["data"][0]
    road = stack.feature("road")
    assert np.shares_memory(values, road) and road.strides == (30 * 3 * 4, 3 * 4)
    assert not values.flags.writeable
    with pytest.raises(ValueError):
        values[0, 0, 0] = 5.0
    # Contents: the binary maps themselves, and the blur in [0, 1] (lower near the map's edge).
    np.testing.assert_array_equal(road, maps["road"])
    np.testing.assert_array_equal(stack.feature(2), maps["grass"])
    blur = stack.feature("road_blur2")
    assert blur.min() >= 0.0 and blur.max() <= 1.0 and 0.0 < blur[11, 5] < 1.0 and blur[5, 15] < 0.05
    np.testing.assert_allclose(blur, latnav.gaussian_blur(maps["road"].astype(np.float32), 2.0), atol=1e-6)
    # The stack outlives the Python name it was built under while a view holds it.
    del stack
    assert values.base.count == 3 and float(values[11, 5, 0]) == 1.0

    with pytest.raises(latnav.Error, match=r"missing binary map\(s\) grass \(given: road\)"):
        latnav.build_feature_stack(fs, {"road": maps["road"]}, resolution_m=0.5)
    assert latnav.build_feature_stack(fs, {"road": maps["road"]}, 0.5, missing_maps_empty=True).feature("grass").max() == 0
    with pytest.raises(latnav.Error, match="all maps need one geometry"):
        latnav.build_feature_stack(fs, {"road": maps["road"], "grass": maps["grass"][:, :10]}, 0.5)
    with pytest.raises(KeyError, match="no feature 'tree'"):
        latnav.build_feature_stack(fs, maps, 0.5).feature("tree")


def test_feature_sets_shipped_load():
    fs = latnav.FeatureSet.load(latnav.resource("features", "edge_of_road.yaml"))
    assert fs.name == "edge_of_road" and fs.feature_count() == 10
    assert fs.sources() == ["obstacle", "road", "grass"] and fs.feature_names()[-1] == "bias"


# ------------------------------------------------------------------------------------------------
# Training

def make_road_demos(stack):
    # Start and goal on the road's two feet; the demonstrator keeps to the road (the long way round).
    cells = [(2, y) for y in range(2, 12)] + [(x, 11) for x in range(3, 27)] + [(27, y) for y in range(11, 1, -1)]
    forward = latnav.make_demonstration_from_cells("forward", np.array(cells), stack)
    # The same way back, as a driven trajectory in metres (cell centres).
    g = stack.geometry
    xy = np.array([g.cell_center(x, y) for x, y in reversed(cells)])
    back = latnav.make_demonstration("back", xy, stack)
    return forward, back


def test_training_gives_the_demonstrated_road_a_lower_weight():
    fs = latnav.FeatureSet.parse(ROAD_GRASS_PLAIN_SET, "road_grass_plain.yaml")
    maps = road_grass_maps()
    stack = latnav.build_feature_stack(fs, maps, resolution_m=0.5)
    forward, back = make_road_demos(stack)
    assert forward.start == (2, 2) and forward.goal == (27, 2) and back.start == (27, 2)
    np.testing.assert_array_equal(back.cells[::-1], forward.cells)
    assert forward.stack is stack and np.shares_memory(forward.stack.values, stack.values)

    theta0 = np.zeros(2)
    before = sum(latnav.evaluate_demonstration(theta0, d).log_likelihood for d in (forward, back))
    result = latnav.train_max_ent([forward, back], theta0, max_iterations=100)
    assert result.status == latnav.TrainStatus.CONVERGED, result.message
    assert str(result.status) == "converged"
    theta = np.asarray(result.theta)
    assert theta.shape == (2,) and np.isfinite(theta).all()
    road, grass = stack.index_of("road"), stack.index_of("grass")
    # From equal weights, the road the demonstrator kept to (the long way round) became the cheaper
    # terrain: its weight went down, the grass's up.
    assert theta[road] < 0.0 < theta[grass]
    # Every accepted step raised the likelihood, from the initial value to the final one.
    assert result.initial_log_likelihood == pytest.approx(before, rel=1e-6)
    assert result.log_likelihood > result.initial_log_likelihood
    lls = [h.log_likelihood for h in result.history]
    assert lls[0] == pytest.approx(result.initial_log_likelihood) and all(b >= a for a, b in zip(lls, lls[1:]))
    assert result.iterations == len(result.history) - 1 > 0

    # At the optimum the gradient has vanished (compared with the start's).
    g0 = sum(latnav.evaluate_demonstration(theta0, d).gradient for d in (forward, back))
    g1 = sum(latnav.evaluate_demonstration(theta, d).gradient for d in (forward, back))
    assert g0[road] < 0 < g0[grass] and np.abs(g1).max() < 1e-2 * np.abs(g0).max()
    # With a ridge penalty l2/2 |theta|^2 the optimum balances it: gradient of the LL = l2 theta.
    ridge = latnav.train_max_ent([forward, back], theta0, max_iterations=100, l2=0.1)
    g = sum(latnav.evaluate_demonstration(ridge.theta, d).gradient for d in (forward, back))
    np.testing.assert_allclose(g, 0.1 * np.asarray(ridge.theta), atol=1e-3 * np.abs(g0).max())

    # The learned cost 3 + exp(theta . phi) is lower on the road than on the grass, and the most
    # likely path under it takes the road.
    cost = latnav.cell_costs(theta, stack)
    assert cost.shape == (16, 30) and cost.min() >= latnav.MIN_STEP_COST
    assert cost[11, 15] == pytest.approx(3 + math.exp(theta[road]), rel=1e-6)
    assert cost[2, 15] == pytest.approx(3 + math.exp(theta[grass]), rel=1e-6)
    cells, path_cost = latnav.most_likely_path(cost, forward.passable, forward.start, forward.goal)
    assert path_cost > 0 and maps["road"][cells[:, 1], cells[:, 0]].mean() > 0.9


def test_rejected_demonstration_names_it():
    fs = latnav.FeatureSet.parse(ROAD_GRASS_SET, "road_grass.yaml")
    stack = latnav.build_feature_stack(fs, road_grass_maps(), resolution_m=0.5)
    with pytest.raises(latnav.Error, match=r"demonstration offmap: pose 1 at \(100, 1\) m is off the map"):
        latnav.make_demonstration("offmap", np.array([[1.0, 1.0], [100.0, 1.0]]), stack)
    with pytest.raises(latnav.Error, match="demonstration too_short: fewer than two distinct cells"):
        latnav.make_demonstration("too_short", np.array([[1.0, 1.0], [1.1, 1.1]]), stack)


def test_behaviour_save_load_roundtrip(tmp_path):
    fs = latnav.FeatureSet.parse(ROAD_GRASS_SET, "road_grass.yaml")
    stack = latnav.build_feature_stack(fs, road_grass_maps(), resolution_m=0.5)
    demos = make_road_demos(stack)
    result = latnav.train_max_ent(list(demos), np.zeros(3), max_iterations=5)
    assert result.status == latnav.TrainStatus.MAX_ITERATIONS and result.iterations == 5
    record = latnav.TrainingRecord.from_result(result, [d.name for d in demos], seconds=1.5, init="zeros")
    b = latnav.Behaviour("road_grass", fs, result.theta, record)
    path = tmp_path / "behaviour.yaml"
    b.save(str(path))
    back = latnav.Behaviour.load(str(path))
    assert back.name == "road_grass" and back.file == str(path)
    assert back.feature_names() == ["road", "road_blur2", "grass"]
    np.testing.assert_array_equal(back.weights, result.theta)  # written with round-trip precision
    assert back.training.demonstrations == ["forward", "back"] and back.training.init == "zeros"
    assert back.training.log_likelihood == pytest.approx(result.log_likelihood)
    assert back.training.iterations == result.iterations
    with pytest.raises(latnav.Error, match="behaviour bad: 2 weights for the 3 features of feature set road_grass"):
        latnav.Behaviour("bad", fs, np.zeros(2))
    with pytest.raises(latnav.Error, match=str(tmp_path / "bad.yaml")):
        (tmp_path / "bad.yaml").write_text(path.read_text().replace("name: road_grass", "name: road_grass\nextra: 1", 1))
        latnav.Behaviour.load(str(tmp_path / "bad.yaml"))


# ------------------------------------------------------------------------------------------------
# Simulator

@pytest.fixture(scope="module")
def world():
    return latnav.generate_world("intersection", seed=3, size_m=60.0, resolution_m=0.25, zone_count=2)


def training_pair(w):
    """The two waypoints farthest apart in the world's training area (where demonstrations are taken)."""
    box = w.training_area
    inside = [p for _, p in sorted(w.waypoints.items()) if box[0] <= p[0] <= box[2] and box[1] <= p[1] <= box[3]]
    assert len(inside) >= 2, (w.waypoints, box)
    pairs = [(a, b) for i, a in enumerate(inside) for b in inside[i + 1:]]
    return max(pairs, key=lambda ab: math.dist(*ab))


def test_world_generation_is_seeded(world):
    again = latnav.generate_world("intersection", seed=3, size_m=60.0, resolution_m=0.25, zone_count=2)
    other = latnav.generate_world(latnav.WorldKind.INTERSECTION, seed=4, size_m=60.0, resolution_m=0.25, zone_count=2)
    assert world.kind == latnav.WorldKind.INTERSECTION and str(world.kind) == "intersection"
    assert world.geometry == latnav.GridGeometry(240, 240, 0.25, world.geometry.origin)
    terrain = world.terrain
    assert terrain.shape == (240, 240) and terrain.dtype == np.uint8 and terrain.base is world
    np.testing.assert_array_equal(terrain, again.terrain)
    assert not np.array_equal(terrain, other.terrain)
    maps = world.ground_truth_maps()
    assert set(maps) == {"road", "grass", "building", "tree", "obstacle", "avoidance"}
    assert maps["road"].any() and maps["grass"].any() and maps["avoidance"].any()
    assert not (maps["road"] & maps["grass"]).any() and not (maps["road"] & maps["obstacle"]).any()
    np.testing.assert_array_equal(maps["road"], np.isin(terrain, [1, 2, 3]))
    x, y = world.geometry.cell_center(10, 20)
    assert int(world.terrain_at(x, y)) == terrain[20, 10] and world.terrain_at(-1e3, 0) is None


def test_demonstrator_drives_a_route(world):
    start, goal = training_pair(world)
    params = latnav.DemonstratorParams.load(latnav.resource("sim", "demonstrator.yaml"))
    plan = latnav.demonstrator_plan(world, "edge_of_road", start, goal, params)
    assert plan.ndim == 2 and plan.shape[1] == 3 and plan.shape[0] > 10
    assert np.hypot(*(plan[0, :2] - start)) < 0.5 and np.hypot(*(plan[-1, :2] - goal)) < 0.5

    drive = latnav.demonstrate(world, latnav.DemoBehaviour.EDGE_OF_ROAD, start, goal, params, seed=7)
    assert drive.reached_goal, drive.status
    traj = drive.trajectory
    assert traj.shape == (drive.times.shape[0], 3) and drive.times[0] == 0.0 and np.all(np.diff(drive.times) > 0)
    assert drive.length_m > np.hypot(*(np.subtract(goal, start))) * 0.9
    assert np.hypot(*(traj[-1, :2] - goal)) < 1.0
    # The drive follows the plan closely, and the same seed drives the same trajectory.
    assert latnav.modified_hausdorff(traj, plan) < 0.5
    np.testing.assert_array_equal(latnav.demonstrate(world, "edge_of_road", start, goal, params, seed=7).trajectory, traj)
    assert not np.array_equal(latnav.drive(world, plan, params.drive, seed=8).trajectory, traj)

    # The drive is a demonstration on the world's ground-truth features.
    fs = latnav.FeatureSet.load(latnav.resource("features", "edge_of_road.yaml"))
    maps = world.ground_truth_maps()
    stack = latnav.build_feature_stack(fs, maps, world.geometry.resolution_m, world.geometry.origin)
    demo = latnav.make_demonstration("drive", traj, stack, lethal=maps["obstacle"])
    assert demo.cells.shape[1] == 2 and demo.lethal_cells_on_path == 0

    with pytest.raises(latnav.Error, match=r"to \(10000, 10000\) lies off the map"):
        latnav.demonstrator_plan(world, "edge_of_road", start, (1e4, 1e4), params)


def test_ioc_profile_plans_with_a_behaviour(world, tmp_path):
    fs = latnav.FeatureSet.load(latnav.resource("features", "edge_of_road.yaml"))
    maps = world.ground_truth_maps()
    g = world.geometry
    stack = latnav.build_feature_stack(fs, maps, g.resolution_m, g.origin)
    weights = np.zeros(fs.feature_count())
    weights[fs.feature_names().index("grass")] = 3.0  # grass expensive, road cheap
    behaviour = latnav.Behaviour("test", fs, weights)
    profile = latnav.load_profile(latnav.resource("profiles", "ioc.yaml"))
    profile.planner.algorithm = "astar"
    profile.time_limit_s = 0.0
    nav = latnav.build_stack(profile, geometry=g, behaviour=behaviour, features=stack)
    nav.set_reward_lethal_mask(maps["obstacle"])
    master = nav.master_costs()
    road = maps["road"].astype(bool)
    assert np.isinf(master[maps["obstacle"].astype(bool)]).all()
    assert np.median(master[road & np.isfinite(master)]) < np.median(master[maps["grass"].astype(bool) & np.isfinite(master)])
    start, goal = training_pair(world)
    result = nav.plan((*start, 0.0), (*goal, 0.0), latnav.PlannerParams())
    assert result.status in (latnav.PlannerStatus.SOLVED,), result.message
    # Cheap road: most of the plan lies on it.
    cells = np.array([g.world_to_cell(x, y) for x, y, _ in result.poses])
    assert road[cells[:, 1], cells[:, 0]].mean() > 0.8
    with pytest.raises(latnav.Error, match="an ioc_reward layer without weights"):
        latnav.build_stack(profile, geometry=g)


# ------------------------------------------------------------------------------------------------
# The installed tree

def test_import_from_installed_tree(tmp_path):
    build, cmake = os.environ.get("LATNAV_BUILD_DIR"), os.environ.get("CMAKE_COMMAND")
    if not build or not cmake:
        pytest.skip("LATNAV_BUILD_DIR and CMAKE_COMMAND are not set (CTest sets them)")
    prefix = tmp_path / "prefix"
    r = subprocess.run([cmake, "--install", build, "--prefix", str(prefix)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    site = prefix / os.environ.get("LATNAV_PYTHON_INSTALL_DIR", "lib/python3/dist-packages")
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "LD_LIBRARY_PATH")}
    env["PYTHONPATH"] = str(site)
    code = ("import latnav, numpy as np; print(latnav.__file__); "
            "print(latnav.modified_hausdorff(np.array([[0.0, 0.0]]), np.array([[3.0, 4.0]])))")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, cwd=str(tmp_path))
    assert r.returncode == 0, r.stderr
    file, mhd = r.stdout.split()
    assert pathlib.Path(file).resolve().is_relative_to(site.resolve()) and float(mhd) == 5.0
