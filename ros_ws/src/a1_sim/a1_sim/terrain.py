"""Ground scenarios: flat plane, rough terrain (a heightfield of flat-topped cells), and a pile of rubble. Seeded.

TERRAINS is the one registry: a new ground is one entry (a builder and how long it settles), and the
simulator settings accept exactly its names.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

ROUGH_GRID = 64  # 64 x 64 = 4096 cells
ROUGH_FOOTPRINT = 0.1  # m, so the patch is 6.4 m x 6.4 m
ROUGH_UPSAMPLE = 4  # heightfield samples per cell edge
RUBBLE_EDGE = 0.03  # m
RUBBLE_MASS = 0.05  # kg per rubble cube


def build_plane(client, friction: float) -> list[int]:
    """An infinite static plane at z = 0."""
    shape = client.createCollisionShape(client.GEOM_PLANE)
    plane = client.createMultiBody(0, shape)
    client.changeDynamics(plane, -1, lateralFriction=friction)
    return [plane]


def build_rough(client, rng: np.random.Generator, max_height: float, friction: float) -> list[int]:
    """A 6.4 m x 6.4 m patch of 0.1 m cells whose flat tops lie uniformly in [0, max_height] m, on the plane.

    One heightfield rather than 4096 cube bodies: the cubes made a control step cost 350 ms against
    5 ms on flat ground, which ruled out training on it. Each cell is ROUGH_UPSAMPLE x ROUGH_UPSAMPLE
    samples of the same height, so tops are flat and the step between two cells is a ramp one sample
    (2.5 cm) wide. The patch is centred on the origin, so the robot starts in its middle.
    """
    bodies = build_plane(client, friction)
    tops = rng.uniform(0.0, max_height, size=(ROUGH_GRID, ROUGH_GRID))
    heights = np.kron(tops, np.ones((ROUGH_UPSAMPLE, ROUGH_UPSAMPLE)))
    samples = heights.shape[0]
    spacing = ROUGH_FOOTPRINT * ROUGH_GRID / (samples - 1)
    shape = client.createCollisionShape(
        client.GEOM_HEIGHTFIELD,
        meshScale=[spacing, spacing, 1.0],
        heightfieldData=heights.ravel().tolist(),
        numHeightfieldRows=samples,
        numHeightfieldColumns=samples,
    )
    field = client.createMultiBody(baseMass=0, baseCollisionShapeIndex=shape)
    # bullet centres a heightfield vertically between its lowest and highest sample
    centre = 0.5 * (heights.min() + heights.max())
    client.resetBasePositionAndOrientation(field, [0.0, 0.0, centre], [0.0, 0.0, 0.0, 1.0])
    client.changeDynamics(field, -1, lateralFriction=friction)
    return [*bodies, field]


def build_rubble(client, rng: np.random.Generator, count: int, area: tuple[float, float], friction: float) -> list[int]:
    """`count` loose 3 cm cubes dropped in layers over an `area` (x by y) patch under the robot.

    The caller lets them settle (the simulator steps physics before placing the robot).
    """
    bodies = build_plane(client, friction)
    half = RUBBLE_EDGE / 2
    shape = client.createCollisionShape(client.GEOM_BOX, halfExtents=[half] * 3)
    visual = client.createVisualShape(client.GEOM_BOX, halfExtents=[half] * 3, rgbaColor=[0.6, 0.4, 0.3, 1])
    for i in range(count):
        x = rng.uniform(-area[0] / 2, area[0] / 2)
        y = rng.uniform(-area[1] / 2, area[1] / 2)
        z = half + 0.005 + RUBBLE_EDGE * 1.2 * (i // 50)  # layers, so cubes do not start overlapping much
        orn = client.getQuaternionFromEuler(rng.uniform(-np.pi, np.pi, size=3).tolist())
        body = client.createMultiBody(RUBBLE_MASS, shape, visual, [x, y, z], orn)
        client.changeDynamics(body, -1, lateralFriction=friction)
        bodies.append(body)
    return bodies


@dataclass(frozen=True)
class Terrain:
    build: Callable[[Any, np.random.Generator, Any], list[int]]  # (client, rng, SimConfig) -> ground body ids
    settle_s: float = 0.0  # s of physics before the robot is placed (loose bodies come to rest)
    # m above a pose's height where the robot starts, so no leg starts inside the ground (it drops while settling)
    start_lift: Callable[[Any], float] = lambda cfg: 0.0
    loose: bool = False  # its bodies move (rubble): a training episode builds it afresh, as the last one left it
    description: str = ""  # how a policy trained on it is described (experiments.comparison), "" for flat ground


TERRAINS: dict[str, Terrain] = {
    "flat": Terrain(lambda client, rng, cfg: build_plane(client, cfg.lateral_friction)),
    "rough": Terrain(
        lambda client, rng, cfg: build_rough(client, rng, cfg.rough_max_height, cfg.lateral_friction),
        start_lift=lambda cfg: cfg.rough_max_height,  # above the highest cell
        description="rough terrain (0-3 cm)",
    ),
    "rubble": Terrain(
        lambda client, rng, cfg: build_rubble(client, rng, cfg.rubble_count, cfg.rubble_area, cfg.lateral_friction),
        settle_s=0.5,
        loose=True,
        description="rubble",
    ),
}
