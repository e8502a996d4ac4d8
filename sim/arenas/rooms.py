"""First-person rooms: convex rooms, a numpy ray caster with floor drawing, and sprites.

The renderer draws what the agent sees as a 120x90 grey frame (luminance 0..255):

- walls: one ray per image column, intersected with the room's edges at once (a convex room is an
  intersection of half-planes, so a ray leaves it through the nearest edge it points at); each
  column is shaded by the wall's facing to the room light, a panel texture and distance;
- floor: per image row the floor distance is a constant, so the floor point under every pixel is
  ``position + depth[row] * ray[column]``; it is looked up in a floor texture (tiles, lines, disks)
  painted once per round;
- sprites: flags and objects on pedestals, scaled bitmaps drawn far to near with a depth test
  against the walls.

Ray directions per column and floor depths per row are precomputed; a frame costs a few dozen
numpy operations on arrays of at most 90 x 120, and no per-pixel Python.

Units are metres and degrees; heading 0 looks along +x, positive headings turn left (towards +y).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

FLOOR_TEXELS_PER_METRE = 20


@dataclass(frozen=True)
class Camera:
    """The agent's camera."""

    width: int = 120
    height: int = 90
    horizontal_fov_deg: float = 70.0
    vertical_fov_deg: float = 60.0
    eye_height: float = 0.5  #: metres above the floor
    wall_height: float = 1.6
    attenuation: float = 0.06  #: light falls as 1 / (1 + attenuation * distance)


@dataclass
class Sprite:
    """A billboard standing on the floor at ``(x, y)``; ``bitmap`` is luminance, NaN = transparent."""

    x: float
    y: float
    width: float
    height: float
    bitmap: np.ndarray
    visible: bool = True


@dataclass
class Room:
    """A convex room: counter-clockwise ``vertices`` (k, 2), lights, and the painted floor."""

    vertices: np.ndarray
    wall_tone: float
    floor_tone: float
    ceiling_tone: float
    ambient: float
    light_direction: float  #: radians
    normals: np.ndarray = field(init=False)  #: inward unit normals (k, 2)
    offsets: np.ndarray = field(init=False)  #: inside <=> points @ normals.T - offsets >= 0
    origin: np.ndarray = field(init=False)
    floor: np.ndarray = field(init=False)  #: float32 floor luminance, rows = y, columns = x

    def __post_init__(self) -> None:
        v = np.asarray(self.vertices, dtype=np.float64)
        self.vertices = v
        edges = np.roll(v, -1, axis=0) - v
        lengths = np.linalg.norm(edges, axis=1)
        self.edge_lengths = lengths
        self.edge_directions = edges / lengths[:, None]
        self.normals = np.stack([-self.edge_directions[:, 1], self.edge_directions[:, 0]], axis=1)
        self.offsets = np.einsum("ij,ij->i", self.normals, v)
        low = v.min(axis=0) - 0.5
        high = v.max(axis=0) + 0.5
        self.origin = low
        shape = np.ceil((high - low) * FLOOR_TEXELS_PER_METRE).astype(int)
        self.floor_shape = (int(shape[1]), int(shape[0]))
        light = np.array([math.cos(self.light_direction), math.sin(self.light_direction)])
        # Walls facing the light are brighter; ambient keeps the dark side visible.
        facing = np.clip(-(self.normals @ light), 0.0, 1.0)
        self.wall_levels = (self.wall_tone * (self.ambient + (1.0 - self.ambient) * facing)).astype(np.float32)
        self.paint_floor()

    # -- geometry ------------------------------------------------------------------------------------
    def clearance(self, points: np.ndarray) -> np.ndarray:
        """Distance from each point to the nearest wall (negative outside)."""
        points = np.atleast_2d(points)
        return (points @ self.normals.T - self.offsets).min(axis=1)

    def contains(self, point, margin: float = 0.0) -> bool:
        return bool(self.clearance(np.asarray(point, dtype=np.float64))[0] >= margin)

    def random_point(self, rng: np.random.Generator, margin: float) -> np.ndarray:
        low, high = self.vertices.min(axis=0), self.vertices.max(axis=0)
        for _ in range(10_000):
            p = rng.uniform(low, high)
            if self.contains(p, margin):
                return p
        raise RuntimeError(f"no point with {margin} m clearance in this room")

    # -- floor texture -------------------------------------------------------------------------------
    def texel_centres(self) -> tuple[np.ndarray, np.ndarray]:
        rows, columns = self.floor_shape
        xs = self.origin[0] + (np.arange(columns) + 0.5) / FLOOR_TEXELS_PER_METRE
        ys = self.origin[1] + (np.arange(rows) + 0.5) / FLOOR_TEXELS_PER_METRE
        return xs, ys

    def paint_floor(self) -> None:
        """Tiles of 1 m with thin joints, lit by the ambient level."""
        xs, ys = self.texel_centres()
        joint_x = (np.abs(xs - np.round(xs)) < 0.025)[None, :]
        joint_y = (np.abs(ys - np.round(ys)) < 0.025)[:, None]
        level = self.floor_tone * (0.55 + 0.45 * self.ambient)
        self.floor = np.full(self.floor_shape, level, dtype=np.float32)
        self.floor[joint_x | joint_y] = level * 0.8

    def paint_disk(self, centre, radius: float, level: float | None) -> None:
        """Paint a disk (``level`` None restores the tiles under it)."""
        xs, ys = self.texel_centres()
        c0 = max(0, int((centre[0] - radius - self.origin[0]) * FLOOR_TEXELS_PER_METRE) - 1)
        c1 = int((centre[0] + radius - self.origin[0]) * FLOOR_TEXELS_PER_METRE) + 2
        r0 = max(0, int((centre[1] - radius - self.origin[1]) * FLOOR_TEXELS_PER_METRE) - 1)
        r1 = int((centre[1] + radius - self.origin[1]) * FLOOR_TEXELS_PER_METRE) + 2
        sub_x, sub_y = xs[c0:c1], ys[r0:r1]
        inside = (sub_x[None, :] - centre[0]) ** 2 + (sub_y[:, None] - centre[1]) ** 2 <= radius**2
        patch = self.floor[r0:r1, c0:c1]
        if level is None:
            joint = (np.abs(sub_x - np.round(sub_x)) < 0.025)[None, :] | (np.abs(sub_y - np.round(sub_y)) < 0.025)[
                :, None
            ]
            base = self.floor_tone * (0.55 + 0.45 * self.ambient)
            restored = np.where(joint, base * 0.8, base).astype(np.float32)
            patch[inside] = restored[inside]
        else:
            patch[inside] = level

    def paint_polyline(self, points: np.ndarray, half_width: float, start_level: float, end_level: float) -> None:
        """Paint a directed line: its shade goes from ``start_level`` to ``end_level`` along it."""
        xs, ys = self.texel_centres()
        total = polyline_length(points)
        travelled = 0.0
        for a, b in zip(points[:-1], points[1:], strict=True):
            low = np.minimum(a, b) - half_width
            high = np.maximum(a, b) + half_width
            c0, c1 = np.searchsorted(xs, [low[0], high[0]])
            r0, r1 = np.searchsorted(ys, [low[1], high[1]])
            sub_x, sub_y = xs[c0:c1][None, :], ys[r0:r1][:, None]
            segment = b - a
            length = float(np.linalg.norm(segment))
            s = np.clip(((sub_x - a[0]) * segment[0] + (sub_y - a[1]) * segment[1]) / length**2, 0.0, 1.0)
            gap = np.hypot(sub_x - a[0] - s * segment[0], sub_y - a[1] - s * segment[1])
            shade = start_level + (end_level - start_level) * (travelled + s * length) / total
            patch = self.floor[r0:r1, c0:c1]
            on_line = gap <= half_width
            patch[on_line] = shade[on_line]
            travelled += length


def polyline_length(points: np.ndarray) -> float:
    return float(np.linalg.norm(np.diff(points, axis=0), axis=1).sum())


def point_polyline_distance(points: np.ndarray, point) -> float:
    """Distance from one point to the polyline (the fast path of ``polyline_distance``)."""
    a = points[:-1]
    segments = points[1:] - a
    rel = np.asarray(point, dtype=np.float64) - a
    s = np.minimum(np.maximum((rel * segments).sum(axis=1) / (segments * segments).sum(axis=1), 0.0), 1.0)
    gap = rel - s[:, None] * segments
    return float(np.sqrt((gap * gap).sum(axis=1).min()))


def polyline_distance(points: np.ndarray, queries: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Distance from each query point to the polyline, and the arc length of its nearest point."""
    queries = np.atleast_2d(queries)
    a = points[:-1]
    segments = points[1:] - a
    lengths = np.linalg.norm(segments, axis=1)
    starts = np.concatenate([[0.0], np.cumsum(lengths)[:-1]])
    rel = queries[:, None, :] - a[None, :, :]
    s = np.clip(np.einsum("qkd,kd->qk", rel, segments) / lengths**2, 0.0, 1.0)
    nearest = a[None] + s[..., None] * segments[None]
    d = np.linalg.norm(queries[:, None, :] - nearest, axis=2)
    k = d.argmin(axis=1)
    rows = np.arange(len(queries))
    return d[rows, k], starts[k] + s[rows, k] * lengths[k]


def random_room(
    rng: np.random.Generator,
    *,
    size_range: tuple[float, float] = (5.0, 9.0),
    polygon_probability: float = 0.5,
) -> Room:
    """A room of random size, shape (a rectangle or a convex polygon of 5-8 sides) and lighting."""
    width, depth = rng.uniform(*size_range, size=2)
    if rng.random() < polygon_probability:
        sides = int(rng.integers(5, 9))
        # Points on an ellipse at sorted angles form a convex polygon; jitter keeps shapes varied
        # while every gap stays below 180 degrees.
        base = np.linspace(0.0, 2 * math.pi, sides, endpoint=False)
        angles = base + rng.uniform(-0.35, 0.35, sides) * (2 * math.pi / sides) + rng.uniform(0, 2 * math.pi)
        # Scale up so that the polygon's inscribed area is close to the rectangle's.
        scale = 1.0 / math.cos(math.pi / sides)
        vertices = np.stack([0.5 * width * scale * np.cos(angles), 0.5 * depth * scale * np.sin(angles)], axis=1)
    else:
        w, d = 0.5 * width, 0.5 * depth
        vertices = np.array([(-w, -d), (w, -d), (w, d), (-w, d)])
    return Room(
        vertices=vertices,
        wall_tone=float(rng.uniform(150, 230)),
        floor_tone=float(rng.uniform(90, 170)),
        ceiling_tone=float(rng.uniform(170, 240)),
        ambient=float(rng.uniform(0.45, 0.9)),
        light_direction=float(rng.uniform(0, 2 * math.pi)),
    )


class RayCaster:
    """Renders a ``Room`` and its sprites from a pose into a (height, width) uint8 frame."""

    def __init__(self, camera: Camera | None = None) -> None:
        self.camera = camera = camera or Camera()
        w, h = camera.width, camera.height
        self.focal_x = (w / 2) / math.tan(math.radians(camera.horizontal_fov_deg) / 2)
        self.focal_y = (h / 2) / math.tan(math.radians(camera.vertical_fov_deg) / 2)
        self.horizon = h / 2
        # Per column: the lateral slope of its ray (forward component 1, so ray parameters are
        # perpendicular depths and walls need no fisheye correction). Positive = to the left.
        self.slopes = ((w / 2 - (np.arange(w) + 0.5)) / self.focal_x).astype(np.float64)
        self.rows = (np.arange(h) + 0.5).astype(np.float32)[:, None]
        self.floor_first_row = int(math.ceil(self.horizon))
        floor_offsets = np.arange(self.floor_first_row, h) + 0.5 - self.horizon
        self.floor_depths = (camera.eye_height * self.focal_y / floor_offsets)[:, None]
        self.floor_light = (1.0 / (1.0 + camera.attenuation * self.floor_depths)).astype(np.float32)
        self.floor_texel_depths = (self.floor_depths * FLOOR_TEXELS_PER_METRE).astype(np.float32)
        ceiling_offsets = self.horizon - (np.arange(self.floor_first_row) + 0.5)
        ceiling_height = camera.wall_height - camera.eye_height
        ceiling_depths = ceiling_height * self.focal_y / ceiling_offsets
        self.ceiling_light = (1.0 / (1.0 + camera.attenuation * ceiling_depths)).astype(np.float32)[:, None]
        self.frame = np.empty((h, w), dtype=np.float32)
        self.depth = np.empty(w, dtype=np.float64)

    def ray_directions(self, heading: float) -> tuple[np.ndarray, np.ndarray]:
        c, s = math.cos(heading), math.sin(heading)
        # forward (c, s) + slope * left (-s, c)
        return c - self.slopes * s, s + self.slopes * c

    def render(self, room: Room, position, heading: float, sprites: list[Sprite] = ()) -> np.ndarray:
        cam = self.camera
        px, py = float(position[0]), float(position[1])
        dx, dy = self.ray_directions(heading)
        # -- walls: exit distance through every edge the ray points at, nearest wins
        towards = dx[:, None] * room.normals[None, :, 0] + dy[:, None] * room.normals[None, :, 1]
        inside = px * room.normals[:, 0] + py * room.normals[:, 1] - room.offsets
        with np.errstate(divide="ignore", invalid="ignore"):
            t = np.where(towards < -1e-12, inside[None, :] / -towards, np.inf)
        edge = t.argmin(axis=1)
        columns = np.arange(cam.width)
        depth = np.maximum(t[columns, edge], 1e-3)
        self.depth = depth
        hit_x = px + depth * dx
        hit_y = py + depth * dy
        along = (hit_x - room.vertices[edge, 0]) * room.edge_directions[edge, 0] + (
            hit_y - room.vertices[edge, 1]
        ) * room.edge_directions[edge, 1]
        panel = 1.0 - 0.12 * (np.floor(along / 0.6) % 2)  # panels give walls texture for motion cues
        wall_level = (room.wall_levels[edge] * panel / (1.0 + cam.attenuation * depth)).astype(np.float32)
        inverse = 1.0 / depth
        top = (self.horizon - self.focal_y * (cam.wall_height - cam.eye_height) * inverse).astype(np.float32)
        bottom = (self.horizon + self.focal_y * cam.eye_height * inverse).astype(np.float32)

        # -- background: ceiling rows, then the floor under each pixel
        frame = self.frame
        first = self.floor_first_row
        frame[:first] = self.ceiling_light * (room.ceiling_tone * (0.5 + 0.5 * room.ambient))
        lowest_wall = float(bottom.min())
        row0 = max(first, min(cam.height, int(lowest_wall - 0.5)))
        if row0 < cam.height:
            k = row0 - first
            depths = self.floor_texel_depths[k:]
            ox = np.float32((px - room.origin[0]) * FLOOR_TEXELS_PER_METRE)
            oy = np.float32((py - room.origin[1]) * FLOOR_TEXELS_PER_METRE)
            ix = (depths * dx.astype(np.float32)[None, :] + ox).astype(np.int32)
            iy = (depths * dy.astype(np.float32)[None, :] + oy).astype(np.int32)
            iy *= room.floor_shape[1]
            iy += ix
            # Every visible floor pixel lies inside the room, hence inside the texture; pixels that
            # land outside it are hidden by walls, so clipping the flat index is enough.
            np.multiply(room.floor.take(iy, mode="clip"), self.floor_light[k:], out=frame[row0:])
        # -- compose walls over the background
        wall = (self.rows >= top[None, :]) & (self.rows < bottom[None, :])
        np.copyto(frame, np.broadcast_to(wall_level[None, :], frame.shape), where=wall)
        # -- sprites, far to near
        if sprites:
            self._draw_sprites(frame, px, py, heading, depth, sprites, room.ambient)
        return frame.astype(np.uint8)

    def _draw_sprites(self, frame, px, py, heading, depth, sprites, ambient) -> None:
        cam = self.camera
        c, s = math.cos(heading), math.sin(heading)
        placed = []
        for sprite in sprites:
            if not sprite.visible:
                continue
            rx, ry = sprite.x - px, sprite.y - py
            z = rx * c + ry * s
            if z < 0.15:
                continue
            lateral = -rx * s + ry * c
            placed.append((z, lateral, sprite))
        placed.sort(key=lambda item: -item[0])
        light = (0.6 + 0.4 * ambient) / 1.0
        for z, lateral, sprite in placed:
            centre = cam.width / 2 - self.focal_x * lateral / z
            half = 0.5 * self.focal_x * sprite.width / z
            c0, c1 = int(math.floor(centre - half)), int(math.ceil(centre + half))
            top = self.horizon - self.focal_y * (sprite.height - cam.eye_height) / z
            bottom = self.horizon + self.focal_y * cam.eye_height / z
            r0, r1 = int(math.floor(top)), int(math.ceil(bottom))
            cc0, cc1 = max(c0, 0), min(c1, cam.width)
            rr0, rr1 = max(r0, 0), min(r1, cam.height)
            if cc0 >= cc1 or rr0 >= rr1:
                continue
            bitmap = sprite.bitmap
            bh, bw = bitmap.shape
            u = np.minimum(((np.arange(cc0, cc1) + 0.5 - (centre - half)) * (bw / (2 * half))).astype(np.int64), bw - 1)
            v = np.minimum(((np.arange(rr0, rr1) + 0.5 - top) * (bh / (bottom - top))).astype(np.int64), bh - 1)
            patch = bitmap[v[:, None], u[None, :]]
            mask = ~np.isnan(patch) & (depth[cc0:cc1] > z)[None, :]
            region = frame[rr0:rr1, cc0:cc1]
            region[mask] = patch[mask] * light / (1.0 + cam.attenuation * z)


# -- sprite bitmaps ------------------------------------------------------------------------------------
def _bitmap(rows: list[str], levels: dict[str, float]) -> np.ndarray:
    out = np.full((len(rows), len(rows[0])), np.nan, dtype=np.float32)
    for i, row in enumerate(rows):
        for j, ch in enumerate(row):
            if ch in levels:
                out[i, j] = levels[ch]
    return out


FLAG_BITMAP = _bitmap(
    [
        "p#######",
        "p#######",
        "p#######",
        "p#######",
        "p.......",
        "p.......",
        "p.......",
        "p.......",
        "p.......",
        "p.......",
        "p.......",
        "p.......",
    ],
    {"p": 30.0, "#": 250.0},
)
TROPHY_BITMAP = _bitmap(
    [
        "..########..",
        "##########..",
        "#.########.#",
        "#.########.#",
        ".##########.",
        "...######...",
        ".....##.....",
        ".....##.....",
        "...######...",
        "..mmmmmmmm..",
        "..mmmmmmmm..",
        "..mmmmmmmm..",
        "..mmmmmmmm..",
        "..mmmmmmmm..",
    ],
    {"#": 245.0, "m": 60.0},
)
DECOY_BITMAP = _bitmap(
    [
        "....dddd....",
        "..dddddddd..",
        ".dddddddddd.",
        ".dddddddddd.",
        "..dddddddd..",
        "....dddd....",
        ".....dd.....",
        ".....dd.....",
        "...dddddd...",
        "..mmmmmmmm..",
        "..mmmmmmmm..",
        "..mmmmmmmm..",
        "..mmmmmmmm..",
        "..mmmmmmmm..",
    ],
    {"d": 15.0, "m": 60.0},
)
