"""Path search: paths stay on the loose navmesh and off every obstacle, bad goals get the
right error with the nearest reachable point, snapping, waypoint pairs, speed."""
import re
import time

import numpy as np
import pytest

from core.errors import NavigationError
from core.navigation import SceneNavigation, find_path, path_length, sample_waypoint_pairs
from core.scene.synthetic import generate_room
from nav_scenes import dense_segment_points, hand_room

# Recast erodes in whole cells and rasterises obstacles conservatively, so clearance can be
# a little under the 0.2 m radius at corners; 0.15 m still proves the margin is there.
MIN_CLEARANCE = 0.15


@pytest.fixture(scope="module")
def hand_nav():
    return SceneNavigation.build(hand_room())


@pytest.fixture(scope="module", params=[4, 10, 18])  # the rooms with the most furniture among seeds 0-19
def room_nav(request):
    return SceneNavigation.build(generate_room(request.param), tight=False)


def assert_clear_path(nav, path):
    points = dense_segment_points(path, step=0.01)
    on_mesh = nav.path_mesh.contains(points)
    assert on_mesh.all(), f"path leaves the navmesh at {points[~on_mesh][:3]}"
    clearance = nav.footprints.distance_to_nearest(points)
    worst = int(np.argmin(clearance))
    assert clearance[worst] >= MIN_CLEARANCE, f"path passes {clearance[worst]:.3f} m from an obstacle at {points[worst]}"


def test_path_goes_around_the_table(hand_nav):
    path = find_path(hand_nav, (1.0, 2.0), (5.0, 2.0))
    assert path.shape[1] == 3 and len(path) > 2
    assert np.allclose(path[0, :2], [1, 2]) and np.allclose(path[-1, :2], [5, 2])
    assert np.abs(path[:, 2]).max() < 0.06  # on the floor
    assert path_length(path) > 4.2  # the straight 4 m line is blocked
    assert_clear_path(hand_nav, path)


def test_random_paths_in_generated_rooms_never_cross_obstacles(room_nav):
    rng = np.random.default_rng(1)
    points, _ = room_nav.path_mesh.sample_points(60, rng)
    for start, goal in zip(points[0::2], points[1::2]):
        path = find_path(room_nav, start, goal)
        assert_clear_path(room_nav, path)
        assert path_length(path) >= np.linalg.norm(goal[:2] - start[:2]) - 1e-9


def test_path_queries_are_fast(room_nav):
    rng = np.random.default_rng(2)
    points, _ = room_nav.path_mesh.sample_points(80, rng)
    times = []
    for start, goal in zip(points[0::2], points[1::2]):
        t0 = time.perf_counter()
        find_path(room_nav, start, goal)
        times.append(time.perf_counter() - t0)
    # The target is 5 ms (see docs/BENCHMARKS.md); the margin absorbs a busy shared machine.
    assert np.median(times) < 0.010, f"median path query {np.median(times) * 1e3:.1f} ms"


def _nearest_from(message: str) -> np.ndarray:
    match = re.search(r"nearest reachable point is \(([-\d.]+), ([-\d.]+)\)", message)
    assert match, message
    return np.array([float(match.group(1)), float(match.group(2))])


@pytest.mark.parametrize("goal, name", [((3.0, 2.0), "Table"), ((1.2, 3.2), "Bed"), ((1.0, 0.8), "Chair")])
def test_goal_inside_furniture_names_the_object(hand_nav, goal, name):
    with pytest.raises(NavigationError) as error:
        find_path(hand_nav, (0.5, 2.0), goal)
    message = str(error.value)
    assert "inside furniture" in message and f"'{name}'" in message
    assert f"({goal[0]:.2f}, {goal[1]:.2f})" in message
    nearest = _nearest_from(message)
    assert hand_nav.path_mesh.contains(nearest[None])[0]
    # the same point is given to callers as data, for a "snap the goal there" button
    assert error.value.role == "goal" and np.allclose(error.value.nearest, nearest, atol=0.006)
    snapped = find_path(hand_nav, (0.5, 2.0), goal, snap=True)
    assert np.allclose(snapped[-1, :2], nearest, atol=0.006)
    assert_clear_path(hand_nav, snapped)
    # nothing on the mesh is closer to the asked goal than the snapped point
    samples, _ = hand_nav.path_mesh.sample_points(4000, np.random.default_rng(0))
    assert np.linalg.norm(samples[:, :2] - goal, axis=1).min() >= np.linalg.norm(snapped[-1, :2] - goal) - 0.002


@pytest.mark.parametrize("goal", [(0.05, 2.0), (8.0, 2.0), (3.0, -1.0)])
def test_goal_off_the_navmesh(hand_nav, goal):
    with pytest.raises(NavigationError, match="off the navmesh") as error:
        find_path(hand_nav, (0.5, 2.0), goal)
    assert "inside object" not in str(error.value)
    snapped = find_path(hand_nav, (0.5, 2.0), goal, snap=True)
    assert np.allclose(snapped[-1, :2], _nearest_from(str(error.value)), atol=0.006)


def test_goal_on_an_enclosed_island_is_unreachable(hand_nav):
    with pytest.raises(NavigationError, match="unreachable") as error:
        find_path(hand_nav, (0.5, 2.0), (5.4, 0.6))
    nearest = _nearest_from(str(error.value))
    mesh = hand_nav.path_mesh
    start_island = mesh.components[mesh.locate([[0.5, 2.0]])[0]]
    assert mesh.components[mesh.locate(nearest[None])[0]] == start_island
    snapped = find_path(hand_nav, (0.5, 2.0), (5.4, 0.6), snap=True)
    assert_clear_path(hand_nav, snapped)
    # a start inside the pocket can reach a goal inside it
    inside_pocket = find_path(hand_nav, (5.2, 0.4), (5.6, 0.8))
    assert len(inside_pocket) == 2


def test_start_inside_furniture_is_reported_and_snapped(hand_nav):
    with pytest.raises(NavigationError, match=r"start \(3.00, 2.00\) is inside furniture: inside object 'Table'"):
        find_path(hand_nav, (3.0, 2.0), (5.0, 3.0))
    path = find_path(hand_nav, (3.0, 2.0), (5.0, 3.0), snap=True)
    assert hand_nav.path_mesh.contains(path[:1, :2])[0]


def test_malformed_points_are_refused(hand_nav):
    with pytest.raises(NavigationError, match="goal must be finite"):
        find_path(hand_nav, (0.5, 2.0), (np.nan, 1.0))
    with pytest.raises(NavigationError, match="start must be finite"):
        find_path(hand_nav, (0.5, 2.0, 0.0, 1.0), (1.0, 1.0))


def test_waypoint_pairs_are_consecutive_path_points_and_deterministic(room_nav):
    pairs = sample_waypoint_pairs(room_nav, 40, np.random.default_rng(7))
    again = sample_waypoint_pairs(room_nav, 40, np.random.default_rng(7))
    other = sample_waypoint_pairs(room_nav, 40, np.random.default_rng(8))
    assert pairs.shape == (40, 2, 3)
    assert np.array_equal(pairs, again) and not np.array_equal(pairs, other)
    assert np.all(np.linalg.norm(pairs[:, 1, :2] - pairs[:, 0, :2], axis=1) > 1e-3)
    for start, goal in pairs:  # each pair is a straight, collision-free leg
        assert_clear_path(room_nav, np.stack([start, goal]))
    # legs of one path chain: a pair's goal is often the next pair's start
    chained = np.all(np.isclose(pairs[1:, 0], pairs[:-1, 1]), axis=1)
    assert chained.any()
