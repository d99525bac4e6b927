#!/usr/bin/env python3
"""Learn a behaviour from simulated demonstrations and plan with it, through latnav's Python API.

A small procedural world (environment A: a paved intersection in grass and woods) is generated;
the simulated demonstrator, whose preferences are its own costs (keep to the road, near its edge),
drives two or three routes in the world's training area; MaxEnt IOC learns the weights of the
edge-of-road feature set (features/edge_of_road.yaml) on the world's ground-truth maps; the IOC
profile (profiles/ioc.yaml) then plans a route outside the training area with the learned cost,
and the demonstrator drives the same route for comparison (modified Hausdorff distance).
The picture: the world with the demonstrations (left), the learned cost with the plan (right).

    PYTHONPATH=build/python /usr/bin/python3 examples/python/train_and_plan.py out/train_and_plan.png

(Debian's /usr/bin/python3 with python3-numpy and python3-matplotlib; see docs/python.md.)
"""
import argparse
import itertools
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.colors import ListedColormap  # noqa: E402
from matplotlib.patches import Circle, Rectangle  # noqa: E402

import latnav  # noqa: E402

# Terrain colours in latnav.Terrain order: grass, paved, gravel, dirt, building, tree, obstacle.
TERRAIN_COLOURS = ["#8cc36a", "#5f5f5f", "#a89f91", "#9b7653", "#b03a2e", "#1e5631", "#222222"]


def parse_args():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("png", help="the picture to write")
    p.add_argument("--seed", type=int, default=3, help="world, demonstrations and training seed (default 3)")
    p.add_argument("--size", type=float, default=80.0, help="side of the square world [m] (default 80)")
    p.add_argument("--resolution", type=float, default=0.25, help="cell size [m] (default 0.25)")
    return p.parse_args()


def routes(world):
    """Demonstration routes (up to three pairs of waypoints inside the training area at least 10 m
    apart, longest first, directions alternating) and a test route (the two waypoints outside it
    farthest apart)."""
    x0, y0, x1, y1 = world.training_area
    inside = sorted(n for n, (x, y) in world.waypoints.items() if x0 <= x <= x1 and y0 <= y <= y1)
    outside = sorted(n for n in world.waypoints if n not in inside)
    dist = lambda ab: math.dist(world.waypoint(ab[0]), world.waypoint(ab[1]))  # noqa: E731
    pairs = sorted((p for p in itertools.combinations(inside, 2) if dist(p) >= 10.0), key=dist, reverse=True)[:3]
    train = [p if i % 2 == 0 else p[::-1] for i, p in enumerate(pairs)]
    if not train:
        sys.exit(f"the training area has no two waypoints 10 m apart: {inside}")
    test = max(itertools.combinations(outside, 2), key=dist)
    return train, test


def main():
    args = parse_args()
    world = latnav.generate_world("intersection", seed=args.seed, size_m=args.size, resolution_m=args.resolution,
                                  zone_count=2)
    g = world.geometry
    params = latnav.DemonstratorParams.load(latnav.resource("sim", "demonstrator.yaml"))
    train_routes, test_route = routes(world)

    # Features: the edge-of-road set on the world's ground truth (the experiments use the robot's
    # sensed maps instead; see experiments/Experiment.hpp). Solid cells are lethal in training and planning.
    feature_set = latnav.FeatureSet.load(latnav.resource("features", "edge_of_road.yaml"))
    maps = world.ground_truth_maps()
    stack = latnav.build_feature_stack(feature_set, maps, g.resolution_m, g.origin)
    lethal = maps["obstacle"]

    demos, drives = [], []
    for i, (a, b) in enumerate(train_routes):
        drive = latnav.demonstrate(world, "edge_of_road", world.waypoint(a), world.waypoint(b), params, seed=args.seed + i)
        if not drive.reached_goal:
            sys.exit(f"demonstration {a}-{b}: {drive.status}")
        drives.append((f"{a}-{b}", drive.trajectory))
        demos.append(latnav.make_demonstration(f"{a}-{b}", drive.trajectory, stack, lethal=lethal))
        print(f"demonstration {a}-{b}: {drive.trajectory.shape[0]} poses, {drive.length_m:.1f} m")

    result = latnav.train_max_ent(demos, seed=args.seed, l2=0.1, max_iterations=100)
    print(f"training: {result.status} after {result.iterations} iterations, log-likelihood "
          f"{result.initial_log_likelihood:.1f} -> {result.log_likelihood:.1f}")
    for name, w in zip(stack.names, result.theta):
        print(f"  {name:>16s} {w:+.3f}")
    behaviour = latnav.Behaviour("edge_of_road_py", feature_set, result.theta,
                                 latnav.TrainingRecord.from_result(result, [d.name for d in demos], seed=args.seed))

    # Plan the test route with the IOC profile over the learned cost (lethal: the solid cells).
    profile = latnav.load_profile(latnav.resource("profiles", "ioc.yaml"))
    nav = latnav.build_stack(profile, geometry=g, behaviour=behaviour, features=stack)
    nav.set_reward_lethal_mask(lethal)
    a, b = test_route
    start, goal = world.waypoint(a), world.waypoint(b)
    heading = math.atan2(goal[1] - start[1], goal[0] - start[0])
    plan = nav.plan((*start, heading), (*goal, heading))
    print(f"IOC plan {a}-{b}: {plan.status}, cost {plan.cost}, {plan.expansions} expansions")
    truth = latnav.demonstrate(world, "edge_of_road", start, goal, params, seed=args.seed + 100)
    mhd = latnav.modified_hausdorff(latnav.resample_polyline(plan.dense_poses, 0.1),
                                    latnav.resample_polyline(truth.trajectory, 0.1)) if plan.cost is not None else math.nan
    print(f"MHD of the plan to the demonstrator's drive: {mhd:.2f} m")

    # The picture.
    extent = g.extent
    fig, (left, right) = plt.subplots(1, 2, figsize=(13, 6.2), constrained_layout=True)
    left.imshow(world.terrain, origin="lower", extent=extent, cmap=ListedColormap(TERRAIN_COLOURS),
                vmin=-0.5, vmax=6.5, interpolation="nearest")
    x0, y0, x1, y1 = world.training_area
    left.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, fill=False, ec="white", ls="--", lw=1.5,
                             label="training area"))
    for (x, y, r) in world.zones:
        left.add_patch(Circle((x, y), r, fill=False, ec="red", lw=1.5))
    for (name, traj), colour, width in zip(drives, ["#00e5ff", "#ffea00", "#ff6ec7"], [4.5, 2.5, 1.2]):
        left.plot(traj[:, 0], traj[:, 1], color=colour, lw=width, label=f"demonstration {name}")
    for name, (x, y) in world.waypoints.items():
        left.annotate(name, (x, y), color="white", fontsize=9, ha="center", va="bottom")
    left.set_title(f"world (intersection, seed {args.seed}) and demonstrations")
    left.legend(loc="lower left", fontsize=8)

    cost = np.asarray(latnav.cell_costs(result.theta, stack), dtype=float)
    cost[lethal.astype(bool)] = np.nan
    im = right.imshow(np.log10(cost), origin="lower", extent=extent, cmap="magma_r", interpolation="nearest")
    fig.colorbar(im, ax=right, label="log10 learned cost per cell (3 + exp(θᵀφ)); solid cells blank")
    right.plot(truth.trajectory[:, 0], truth.trajectory[:, 1], color="#00c853", lw=2.5, label="demonstrator (held out)")
    if plan.cost is not None:
        right.plot(plan.dense_poses[:, 0], plan.dense_poses[:, 1], color="#2979ff", lw=2, ls="--",
                   label=f"IOC plan ({plan.status})")
    right.plot(*start, "wo", mec="k")
    right.plot(*goal, "w*", mec="k", ms=12)
    right.set_title(f"learned cost, route {a}-{b}: MHD {mhd:.2f} m")
    right.legend(loc="lower left", fontsize=8)
    for ax in (left, right):
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
    fig.savefig(args.png, dpi=110)
    print(f"written {args.png}")
    return 0 if plan.status == latnav.PlannerStatus.SOLVED else 1


if __name__ == "__main__":
    sys.exit(main())
