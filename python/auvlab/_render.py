"""The top-down picture of an episode (Env.render() with render_mode "rgb_array"), drawn with numpy only:
the workspace's x-y extent (north up), the obstacles' footprints (their display surfaces projected onto
the x-y plane; moving ones where they are now), the vehicle's track since reset, the vehicle, and the
targets (green, grey once captured) with their capture radius."""
import numpy as np

WIDTH = 400  # pixels across the workspace's x extent; the height keeps the workspace's aspect ratio
WATER = np.array([16, 40, 72], np.uint8)
BORDER = np.array([90, 110, 140], np.uint8)
OBSTACLE = np.array([150, 140, 120], np.uint8)
TRACK = np.array([250, 210, 60], np.uint8)
VEHICLE = np.array([240, 60, 50], np.uint8)
TARGET = np.array([70, 220, 110], np.uint8)
CAPTURED = np.array([120, 130, 130], np.uint8)


def fill_triangles(mask, tri):
    """Sets the pixels of MASK (H x W bool) whose centres lie in any of the 2-D triangles TRI (T x 3 x 2,
    pixel coordinates: column, row): the edge functions of a chunk of triangles against every pixel of
    their common bounding box at once. Faces seen edge-on (zero area) are drawn as their edges when the
    triangles have no other area, so a thin wall still shows."""
    h, w = mask.shape
    tri = np.asarray(tri, dtype=np.float64)
    if tri.size == 0:
        return
    a, b, c = tri[:, 0], tri[:, 1], tri[:, 2]
    area = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
    flat = np.abs(area) < 1e-9
    if np.all(flat):
        for t in tri:
            _segment(mask, t[0], t[1])
            _segment(mask, t[1], t[2])
        return
    tri, area = tri[~flat], area[~flat]
    lo = np.floor(tri.reshape(-1, 2).min(axis=0)).astype(int)
    hi = np.ceil(tri.reshape(-1, 2).max(axis=0)).astype(int)
    x0, y0, x1, y1 = max(lo[0], 0), max(lo[1], 0), min(hi[0], w - 1), min(hi[1], h - 1)
    if x1 < x0 or y1 < y0:
        return
    xs, ys = np.meshgrid(np.arange(x0, x1 + 1) + 0.5, np.arange(y0, y1 + 1) + 0.5)
    px, py = xs.ravel(), ys.ravel()
    inside = np.zeros(px.size, bool)
    sign = np.sign(area)[:, None]
    chunk = max(1, 2_000_000 // px.size)
    for i in range(0, len(tri), chunk):
        t, s = tri[i:i + chunk], sign[i:i + chunk]
        hit = np.ones((len(t), px.size), bool)
        for j in range(3):
            p, q = t[:, j], t[:, (j + 1) % 3]
            e = (q[:, 0:1] - p[:, 0:1]) * (py - p[:, 1:2]) - (q[:, 1:2] - p[:, 1:2]) * (px - p[:, 0:1])
            hit &= e * s >= 0
        inside |= hit.any(axis=0)
    mask[y0:y1 + 1, x0:x1 + 1] |= inside.reshape(xs.shape)


def _segment(mask, p, q):
    h, w = mask.shape
    n = int(np.ceil(2 * max(abs(q[0] - p[0]), abs(q[1] - p[1])))) + 1
    xs = np.linspace(p[0], q[0], n).astype(int)
    ys = np.linspace(p[1], q[1], n).astype(int)
    ok = (xs >= 0) & (xs < w) & (ys >= 0) & (ys < h)
    mask[ys[ok], xs[ok]] = True


def _disc(mask, centre, radius):
    h, w = mask.shape
    r = max(radius, 1.5)
    x0, x1 = int(max(centre[0] - r, 0)), int(min(centre[0] + r + 1, w))
    y0, y1 = int(max(centre[1] - r, 0)), int(min(centre[1] + r + 1, h))
    if x1 <= x0 or y1 <= y0:
        return
    xs, ys = np.meshgrid(np.arange(x0, x1) + 0.5, np.arange(y0, y1) + 0.5)
    mask[y0:y1, x0:x1] |= (xs - centre[0]) ** 2 + (ys - centre[1]) ** 2 <= r * r


class TopDown:
    """The picture of one Env: the static obstacles' footprint is drawn once, the rest on each image()."""

    def __init__(self, env):
        self._env = env
        state = env._scene_state()
        self._lo = state["workspace_min"][:2]
        extent = state["workspace_max"][:2] - self._lo
        self._scale = (WIDTH - 1) / max(extent[0], 1e-9)
        self.shape = (max(int(round(extent[1] * self._scale)) + 1, 1), WIDTH)
        self._static = None

    def pixels(self, xy):
        """World x-y (... x 2) to pixel (column, row), north up."""
        xy = np.asarray(xy, dtype=np.float64)
        col = (xy[..., 0] - self._lo[0]) * self._scale
        row = (self.shape[0] - 1) - (xy[..., 1] - self._lo[1]) * self._scale
        return np.stack([col, row], axis=-1)

    def release(self):
        self._static = None

    def _obstacles(self):
        moving_mask = np.zeros(self.shape, bool)
        static_needed = self._static is None
        if static_needed:
            self._static = np.zeros(self.shape, bool)
        for _name, moving, tri in self._env._obstacle_triangles():
            if moving:
                fill_triangles(moving_mask, self.pixels(tri[..., :2]))
            elif static_needed:
                fill_triangles(self._static, self.pixels(tri[..., :2]))
        return self._static | moving_mask

    def image(self):
        img = np.empty(self.shape + (3,), np.uint8)
        img[:] = WATER
        img[self._obstacles()] = OBSTACLE
        img[0, :] = img[-1, :] = img[:, 0] = img[:, -1] = BORDER
        state = self._env._scene_state()
        radius = state["capture_radius_m"] * self._scale
        for p, captured in state["targets"]:
            m = np.zeros(self.shape, bool)
            _disc(m, self.pixels(p[:2]), radius)
            img[m] = CAPTURED if captured else TARGET
        track = self._env._track()  # the vehicle's x-y since reset, kept by the C++ step
        if len(track):
            m = np.zeros(self.shape, bool)
            track = self.pixels(track)
            for p, q in zip(track[:-1], track[1:]):
                _segment(m, p, q)
            img[m] = TRACK
        m = np.zeros(self.shape, bool)
        _disc(m, self.pixels(state["vehicle"][:2]), 3.0)
        img[m] = VEHICLE
        return img
