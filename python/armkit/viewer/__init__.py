"""A browser viewer for armkit robots, on viser (install with ``pip install "armkit[viewer]"``).

    viewer = armkit.viewer.show(robot, q)              # the robot at q; open viewer.url in a browser
    armkit.viewer.play(robot, log)                     # a simulation log: timeline slider, play/pause, speed
    armkit.viewer.interactive_ik(robot)                # drag the tool gizmo; IK solves live within the limits

Each starts a viser server on ``host:port`` (default ``127.0.0.1:8080``) and, with ``block=True`` (the default),
serves until Ctrl-C; with ``block=False`` it returns the `Viewer` (or `IkSession`) at once, and
``viewer.close()`` stops it. Geometry (``geometry="auto"``, the default): the meshes of the URDF the robot was
read from (``robot.urdf_path``, or ``urdf=`` given here), STL, OBJ and DAE through trimesh with the URDF's
origins, scales and colours (``package://`` resolved against the URDF's folders, ``robot.package_roots`` and
``ROS_PACKAGE_PATH``; a mesh that is missing falls back to a capsule, with a note printed and kept in
``viewer.notes``); capsules from the link geometry for a robot without a URDF (`armkit.viewer.geometry`);
``geometry="meshes"`` or ``"capsules"`` forces one. The world is
z-up, in metres; the robot's frames are drawn as small axes (x red, y green, z blue).
"""

import threading
import time

import numpy as np

from armkit.viewer.geometry import Visual, capsule_visuals, resolve_mesh_path, robot_visuals, urdf_visuals

__all__ = ["Viewer", "IkSession", "show", "play", "interactive_ik", "Visual", "robot_visuals", "urdf_visuals",
           "capsule_visuals", "resolve_mesh_path"]

ROBOT_COLOR = (235, 110, 20)
PLANE_COLOR = (150, 170, 200)


def _viser():
    try:
        import viser
    except ImportError as e:  # pragma: no cover - exercised only without viser
        raise ImportError('armkit.viewer needs viser and trimesh: pip install "armkit[viewer]"') from e
    return viser


def _quat(rot):
    """Scalar-first unit quaternion ``[w, x, y, z]`` of a rotation matrix (Shepperd's method)."""
    m = np.asarray(rot, dtype=float)
    tr = np.trace(m)
    if tr > 0:
        s = 2.0 * np.sqrt(1.0 + tr)
        q = [0.25 * s, (m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s]
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = 2.0 * np.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2])
        q = [(m[2, 1] - m[1, 2]) / s, 0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s]
    elif m[1, 1] > m[2, 2]:
        s = 2.0 * np.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2])
        q = [(m[0, 2] - m[2, 0]) / s, (m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s]
    else:
        s = 2.0 * np.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1])
        q = [(m[1, 0] - m[0, 1]) / s, (m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s]
    q = np.asarray(q)
    return q / np.linalg.norm(q)


def _quat_matrix(wxyz):
    w, x, y, z = np.asarray(wxyz, dtype=float) / np.linalg.norm(wxyz)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])


GEOMETRIES = ("auto", "meshes", "capsules")


def _geometry_source(robot, urdf, geometry):
    """``(urdf or None, "meshes" | "capsules")``: what the viewer draws. ``urdf`` defaults to the file the
    robot was read from (``robot.urdf_path``); "auto" draws its meshes when there is one, capsules otherwise;
    "meshes" needs a URDF (ValueError without); "capsules" ignores it."""
    if geometry not in GEOMETRIES:
        raise ValueError(f"geometry '{geometry}': expected one of {', '.join(GEOMETRIES)}")
    if urdf is None:
        urdf = getattr(robot, "urdf_path", None)
    if geometry == "capsules":
        return None, "capsules"
    if urdf is None:
        if geometry == "meshes":
            raise ValueError(f"geometry='meshes': robot {robot.name} does not come from a URDF file (give urdf=PATH)")
        return None, "capsules"
    return urdf, "meshes"


def _displayable(mesh):
    """The mesh as the browser can shade it: a textured visual without an image (a DAE's plain material,
    as the UR meshes of example-robot-data have) becomes per-vertex colours of its material's colour.
    Exported to glTF as a texture without image, such a mesh was invisible in the browser."""
    visual = getattr(mesh, "visual", None)
    if getattr(visual, "kind", None) == "texture":
        material = getattr(visual, "material", None)
        image = getattr(material, "image", None) or getattr(material, "baseColorTexture", None)
        if image is None or getattr(visual, "uv", None) is None:
            import trimesh

            colour = np.asarray(getattr(material, "main_color", (200, 200, 200, 255)), dtype=np.uint8)
            mesh = mesh.copy()
            mesh.visual = trimesh.visual.ColorVisuals(mesh, vertex_colors=np.tile(colour, (len(mesh.vertices), 1)))
    return mesh


def _plane_of(plane):
    if isinstance(plane, dict):
        return np.asarray(plane["point"], float), np.asarray(plane["normal"], float)
    if hasattr(plane, "point") and hasattr(plane, "normal"):
        return np.asarray(plane.point, float), np.asarray(plane.normal, float)
    return np.asarray(plane[0], float), np.asarray(plane[1], float)


class Viewer:
    """A viser scene with one robot: frames updated by `set_q`, planes, paths and ellipsoids.

    ``Viewer(robot, urdf=None, *, host="127.0.0.1", port=8080, planes=(), color=ROBOT_COLOR, show_frames=True,
    package_path=None, verbose=False, geometry="auto")``. ``robot``: the `armkit.Robot`; ``urdf``: the URDF
    whose visuals to draw (default ``robot.urdf_path``); ``host``, ``port``: where viser serves; ``planes``:
    environment planes (``armkit.sim.Plane``-like objects with ``point``/``normal``, or pairs); ``color``: the
    capsules' colour; ``show_frames``: draw each frame's axes; ``package_path``: folders for ``package://``
    (default ``robot.package_roots``, then ``ROS_PACKAGE_PATH``); ``verbose``: viser's log; ``geometry``:
    "auto" (meshes when there is a URDF, else capsules), "meshes" or "capsules".
    Attributes: ``server`` (the ``viser.ViserServer``), ``url``, ``q`` (the configuration drawn), ``notes``
    (geometry fallbacks, e.g. a mesh file not found).
    """

    def __init__(self, robot, urdf=None, *, host="127.0.0.1", port=8080, planes=(), color=ROBOT_COLOR,
                 show_frames=True, package_path=None, verbose=False, geometry="auto"):
        viser = _viser()
        urdf, self.geometry = _geometry_source(robot, urdf, geometry)
        if package_path is None:  # robot.package_roots: {package name: folder} found next to its URDF
            roots = getattr(robot, "package_roots", None) or {}
            package_path = list(roots.values() if isinstance(roots, dict) else roots) or None
        self.robot = robot
        self.host, self.port = host, port
        self.server = viser.ViserServer(host=host, port=port, verbose=verbose)
        self.server.scene.set_up_direction("+z")
        self.server.gui.configure_theme(show_logo=False, show_share_button=False)
        self.frame_names = list(robot.frame_names)
        visuals, self.notes = robot_visuals(robot, urdf, package_path, None if urdf is not None else color)
        for note in self.notes:
            print(f"armkit viewer: {note}", flush=True)
        q0 = robot.neutral()
        pos0 = np.asarray(robot.fk_all(q0), dtype=float)[:, :3, 3]
        self.extent = float(max(np.ptp(pos0, axis=0).max(), np.linalg.norm(pos0[-1] - pos0[0]), 0.2))
        axes_length = 0.08 * self.extent
        self._frames = []
        for k, name in enumerate(self.frame_names):
            self._frames.append(self.server.scene.add_frame(
                f"/robot/f{k}", show_axes=show_frames, axes_length=axes_length, axes_radius=axes_length / 12))
        index = {n: k for k, n in enumerate(self.frame_names)}
        for k, vis in enumerate(visuals):
            name = f"/robot/f{index[vis.frame]}/visual{k}"
            pos, wxyz = vis.frame_from_visual[:3, 3], _quat(vis.frame_from_visual[:3, :3])
            mesh = _displayable(vis.mesh)
            kind = getattr(getattr(mesh, "visual", None), "kind", None)
            if vis.color is None and kind in ("texture", "vertex", "face"):
                self.server.scene.add_mesh_trimesh(name, mesh, position=pos, wxyz=wxyz)
            else:
                self.server.scene.add_mesh_simple(
                    name, np.asarray(mesh.vertices, np.float32), np.asarray(mesh.faces, np.uint32),
                    color=vis.color or color, position=pos, wxyz=wxyz)
        self.server.scene.add_grid("/ground", width=4 * self.extent, height=4 * self.extent,
                                   cell_size=0.1, section_size=0.5, position=(0.0, 0.0, 0.0))
        for k, plane in enumerate(planes):
            self.add_plane(plane, name=f"/env/plane{k}")
        center = pos0.mean(axis=0)
        self.set_camera(center + self.extent * np.array([1.6, -1.6, 0.9]), center)
        self.q = None
        self.set_q(q0)

    @property
    def url(self):
        """``http://host:port`` of the viewer."""
        return f"http://{self.host}:{self.port}"

    def set_q(self, q):
        """Draws the robot at ``q (nq,)`` (rad, m): every frame node at ``robot.fk_all(q)`` (world, m)."""
        q = np.asarray(q, dtype=float)
        if q.shape != (self.robot.nq,):
            raise ValueError(f"set_q: expected q of shape ({self.robot.nq},), got {q.shape}")
        poses = np.asarray(self.robot.fk_all(q), dtype=float)
        with self.server.atomic():
            for handle, pose in zip(self._frames, poses):
                handle.position = pose[:3, 3]
                handle.wxyz = _quat(pose[:3, :3])
        self.q = q.copy()
        self.server.flush()

    def add_plane(self, plane, name="/env/plane", size=None, thickness=0.004):
        """Draws an environment plane (``point``, ``normal``) as a thin square slab of side ``size`` (default
        the arm's extent) and ``thickness`` (m) centred on the projection of the robot's base, its top face on
        the plane, as the scene node ``name``."""
        point, normal = _plane_of(plane)
        n = normal / np.linalg.norm(normal)
        size = size or 1.5 * self.extent
        base = np.zeros(3)
        center = base - np.dot(base - point, n) * n - 0.5 * thickness * n
        helper = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
        u = np.cross(n, helper)
        u /= np.linalg.norm(u)
        rot = np.stack([u, np.cross(n, u), n], axis=1)
        return self.server.scene.add_box(name, color=PLANE_COLOR, dimensions=(size, size, thickness),
                                         position=center, wxyz=_quat(rot), opacity=0.7)

    def add_path(self, points, name="/env/path", color=(30, 90, 200), thickness=0.004):
        """Draws a polyline through ``points (n, 3)`` (world, m) as the scene node ``name``, in ``color`` (RGB
        0-255), ``thickness`` (m)."""
        pts = np.asarray(points, dtype=float)
        if len(pts) < 2:
            return None
        segs = np.stack([pts[:-1], pts[1:]], axis=1).astype(np.float32)
        return self.server.scene.add_line_segments(name, segs, colors=color, thickness=thickness)

    def add_ellipsoid(self, center, axes, lengths, name="/env/ellipsoid", color=(60, 160, 255), opacity=0.35):
        """Draws the ellipsoid ``{center + axes @ diag(lengths) u : |u| <= 1}`` (world, m); ``axes (3, 3)`` unit
        columns. Lengths below 1 mm are drawn as 1 mm (a flat ellipsoid stays visible). ``name``: the scene
        node; ``color``: RGB 0-255; ``opacity``: 0-1."""
        import trimesh

        sphere = trimesh.creation.icosphere(subdivisions=2, radius=1.0)
        lengths = np.maximum(np.asarray(lengths, dtype=float), 1e-3)
        axes = np.array(axes, dtype=float)
        if np.linalg.det(axes) < 0:  # a reflection would turn the triangles inside out
            axes[:, 2] = -axes[:, 2]
        verts = (np.asarray(sphere.vertices) * lengths) @ axes.T + np.asarray(center)
        return self.server.scene.add_mesh_simple(name, verts.astype(np.float32), np.asarray(sphere.faces, np.uint32),
                                                 color=color, opacity=opacity)

    def set_camera(self, position, look_at, fov=None):
        """Camera of new and connected clients: at ``position`` looking at ``look_at`` (world, m), z up,
        ``fov`` the vertical field of view (rad; viser's default 75 deg)."""
        cam = self.server.initial_camera
        cam.position = tuple(float(v) for v in position)
        cam.look_at = tuple(float(v) for v in look_at)
        if fov is not None:
            cam.fov = float(fov)
        for client in self.server.get_clients().values():
            client.camera.position = tuple(float(v) for v in position)
            client.camera.look_at = tuple(float(v) for v in look_at)
            if fov is not None:
                client.camera.fov = float(fov)

    def wait(self):
        """Serves until Ctrl-C, then closes."""
        print(f"armkit viewer at {self.url} (Ctrl-C to stop)", flush=True)
        try:
            while True:
                time.sleep(0.5)
        except KeyboardInterrupt:
            pass
        finally:
            self.close()

    def close(self):
        """Stops the server (and any playback thread)."""
        stop = getattr(self, "_stop", None)
        if stop is not None:
            stop.set()
        self.server.stop()


def show(robot, q=None, *, urdf=None, planes=(), host="127.0.0.1", port=8080, block=True, geometry="auto", **kwargs):
    """Shows ``robot`` at ``q (nq,)`` (default neutral) in the browser at ``http://host:port``.

    robot: the `armkit.Robot`; q: its configuration; urdf: the URDF whose visuals to draw (default
    ``robot.urdf_path``, the file it was read from); planes: environment planes; host, port: where to serve;
    block: serve until Ctrl-C; geometry: "auto" (the URDF's meshes when there is a URDF, else capsules),
    "meshes" or "capsules"; kwargs: the other options of `Viewer`. Returns the `Viewer` (after Ctrl-C when
    ``block``)."""
    viewer = Viewer(robot, urdf, host=host, port=port, planes=planes, geometry=geometry, **kwargs)
    if q is not None:
        viewer.set_q(q)
    if block:
        viewer.wait()
    return viewer


def play(robot, log, *, urdf=None, planes=None, host="127.0.0.1", port=8080, speed=1.0, block=True,
         geometry="auto", **kwargs):
    """Plays a simulation log (``log.t (n,)``, ``log.q (n, nq)``; ``log.ee_pose`` drawn as the tool path) in
    the browser: a "time [s]" slider, a "play" checkbox and a "speed" slider (0.1x-4x real time).

    robot, urdf, host, port, block, geometry, kwargs: as in `show`; log: the `armkit.sim.Log`; planes:
    environment planes (default ``log.planes`` when the log carries them); speed: the initial playback speed.
    Returns the `Viewer`; ``viewer.show_time(t)`` draws the sample at time ``t``."""
    t = np.asarray(log.t, dtype=float)
    qs = np.asarray(log.q, dtype=float)
    if t.ndim != 1 or qs.shape != (len(t), robot.nq) or len(t) == 0:
        raise ValueError(f"play: expected log.t (n,) and log.q (n, {robot.nq}), got {t.shape} and {qs.shape}")
    if planes is None:
        planes = getattr(log, "planes", None) or ()
    viewer = Viewer(robot, urdf, host=host, port=port, planes=planes, geometry=geometry, **kwargs)
    ee = getattr(log, "ee_pose", None)
    if ee is not None and len(np.asarray(ee)) == len(t):
        viewer.add_path(np.asarray(ee)[:, :3, 3])
    gui = viewer.server.gui
    step = float(np.median(np.diff(t))) if len(t) > 1 else 1.0
    slider = gui.add_slider("time [s]", min=float(t[0]), max=float(t[-1]), step=step, initial_value=float(t[0]))
    playing = gui.add_checkbox("play", initial_value=False)
    speed_slider = gui.add_slider("speed", min=0.1, max=4.0, step=0.1, initial_value=float(speed))
    readout = gui.add_markdown("")

    def show_time(time_s):
        k = int(np.clip(np.searchsorted(t, time_s), 0, len(t) - 1))
        viewer.set_q(qs[k])
        readout.content = f"t = {t[k]:.3f} s (sample {k + 1} of {len(t)})"
        return k

    viewer.show_time = show_time
    slider.on_update(lambda _: show_time(slider.value))
    viewer._stop = threading.Event()

    def run():
        last = time.monotonic()
        while not viewer._stop.is_set():
            time.sleep(1 / 30)
            now = time.monotonic()
            if playing.value:
                nxt = slider.value + speed_slider.value * (now - last)
                slider.value = float(t[0]) if nxt > t[-1] else float(nxt)
            last = now

    threading.Thread(target=run, daemon=True).start()
    show_time(t[0])
    if block:
        viewer.wait()
    return viewer


class IkSession:
    """The state of `interactive_ik`: the configuration ``q``, the last IK result, the null-space posture
    coordinate, the tool's singular values and manipulability. Usable without a browser: `set_target` and
    `set_posture` do what the gizmo and the slider do.

    ``IkSession(robot, viewer=None, frame=None, q0=None, max_time=0.02)``: ``robot`` the `armkit.Robot`,
    ``viewer`` the `Viewer` it draws in (or None), ``frame`` the frame moved (default the end effector), ``q0``
    the start (default neutral), ``max_time`` each IK call's budget (s)."""

    def __init__(self, robot, viewer=None, frame=None, q0=None, max_time=0.02):
        self.robot, self.viewer, self.frame, self.max_time = robot, viewer, frame, max_time
        self.q = np.asarray(robot.neutral() if q0 is None else q0, dtype=float).copy()
        self.posture = 0.0
        self.last_success = True
        self._direction = None
        self.update_metrics()

    def update_metrics(self):
        """``sigma`` (singular values of the world Jacobian), ``manipulability`` (sqrt det J J^T)."""
        self.sigma = np.asarray(self.robot.singular_values(self.q, self.frame), dtype=float)
        self.manipulability = float(self.robot.manipulability(self.q, self.frame))
        return self.sigma, self.manipulability

    def set_target(self, target):
        """Solves IK for ``target`` (4, 4) ``world_from_tool`` from the current ``q`` (within the joint limits);
        moves to the solution when it converges, otherwise to the closest configuration found only if it is
        closer than the current one. Returns the IK result."""
        res = self.robot.ik(np.asarray(target, dtype=float), self.frame, seed=self.q, max_time=self.max_time)
        cur = np.asarray(self.robot.fk(self.q, self.frame))
        new = np.asarray(self.robot.fk(res.q, self.frame))
        if res.success or np.linalg.norm(new[:3, 3] - target[:3, 3]) < np.linalg.norm(cur[:3, 3] - target[:3, 3]):
            self.q = np.asarray(res.q, dtype=float)
        self.last_success = bool(res.success)
        self.update_metrics()
        return res

    def set_posture(self, value, step=0.02):
        """Moves the posture along the self-motion manifold to the coordinate ``value`` (rad of joint-space
        arc length from where the slider started) in steps of at most ``step`` (rad): ``dq = ds n`` along the first null-space direction
        ``n`` of the tool Jacobian (kept continuous in sign), clipped to the joint limits, each followed by an
        IK correction that keeps the tool pose. No-op for a robot without null space (nq <= 6)."""
        basis = np.asarray(self.robot.null_space(self.q, self.frame), dtype=float)
        if basis.shape[1] == 0:
            return self.q
        target = np.asarray(self.robot.fk(self.q, self.frame), dtype=float)
        delta = float(value) - self.posture
        nsteps = max(1, int(np.ceil(abs(delta) / step)))
        ds = delta / nsteps
        for _ in range(nsteps):
            basis = np.asarray(self.robot.null_space(self.q, self.frame), dtype=float)
            if basis.shape[1] == 0:
                break
            n = basis[:, 0]
            if self._direction is not None and np.dot(n, self._direction) < 0:
                n = -n
            self._direction = n
            q_try = np.clip(self.q + ds * n, self.robot.lower, self.robot.upper)
            res = self.robot.ik(target, self.frame, seed=q_try, max_time=self.max_time, max_restarts=0)
            if res.success:
                self.q = np.asarray(res.q, dtype=float)
        self.posture = float(value)
        self.update_metrics()
        return self.q


def interactive_ik(robot, *, urdf=None, frame=None, q0=None, host="127.0.0.1", port=8080, block=True, **kwargs):
    """Drag the gizmo at the tool: IK (``robot.ik``, within the joint limits, seeded with the current
    configuration) solves live; a "null-space posture" slider moves the arm along its self-motion (redundant
    robots); the singular values, the manipulability and the translational velocity ellipsoid at the tool
    (`armkit.plot.ellipsoid_axes`, drawn x0.3) are shown.

    robot, urdf, host, port, block, kwargs: as in `show`; frame: the frame the gizmo moves (default the end
    effector); q0: the start configuration. Returns the `IkSession` (``session.viewer`` is the `Viewer`)."""
    from armkit.plot import ellipsoid_axes

    viewer = Viewer(robot, urdf, host=host, port=port, **kwargs)
    session = IkSession(robot, viewer, frame, q0)
    viewer.set_q(session.q)
    pose = np.asarray(robot.fk(session.q, frame), dtype=float)
    gizmo = viewer.server.scene.add_transform_controls("/ik/target", scale=0.25 * viewer.extent,
                                                       position=pose[:3, 3], wxyz=_quat(pose[:3, :3]))
    gui = viewer.server.gui
    redundant = robot.nq > 6
    posture = gui.add_slider("null-space posture", min=-1.5, max=1.5, step=0.01, initial_value=0.0,
                             disabled=not redundant)
    readout = gui.add_markdown("")

    def redraw():
        viewer.set_q(session.q)
        axes, sigma = ellipsoid_axes(robot, session.q, frame)
        tool = np.asarray(robot.fk(session.q, frame), dtype=float)[:3, 3]
        viewer.add_ellipsoid(tool, axes, 0.3 * sigma, name="/ik/ellipsoid")
        status = "converged" if session.last_success else "not reached (closest shown)"
        readout.content = (f"IK: {status}  \nsingular values: {np.array2string(session.sigma, precision=3)}  \n"
                           f"manipulability: {session.manipulability:.4g}")

    def on_gizmo(_):
        target = np.eye(4)
        target[:3, :3] = _quat_matrix(gizmo.wxyz)
        target[:3, 3] = gizmo.position
        session.set_target(target)
        redraw()

    def on_posture(_):
        session.set_posture(posture.value)
        redraw()

    gizmo.on_update(on_gizmo)
    posture.on_update(on_posture)
    redraw()
    if block:
        viewer.wait()
    return session
