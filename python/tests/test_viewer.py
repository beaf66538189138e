"""armkit.viewer: geometry (URDF visuals, package:// resolution, capsules), the IK session, and the viewer
in a real browser: headless Chromium (software WebGL through SwiftShader) loads the viser page, the test
takes screenshots over the DevTools protocol and checks that robot-coloured pixels lie where a pinhole
projection of the robot's frames says, and that moving q moves them."""

import json
import os
import shutil
import socket
import subprocess
import tempfile
import time
import urllib.request

import numpy as np
import pytest

from conftest import ERD_ROBOTS, require, require_erd, skip_or_fail  # noqa: E402

require("viser")
trimesh = require("trimesh")

import armkit  # noqa: E402
from armkit import viewer  # noqa: E402
from armkit.viewer import geometry  # noqa: E402


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


# ---------------------------------------------------------------------------------------------- geometry


def test_capsules_follow_the_links_of_an_embedded_robot():
    robot = armkit.models.load("panda")
    visuals, notes = viewer.robot_visuals(robot)
    assert notes == []
    caps = visuals
    q = robot.random_configurations(1, seed=1)[0]
    poses = robot.fk_all(q)
    pos = poses[:, :3, 3]
    index = {n: k for k, n in enumerate(robot.frame_names)}
    n_caps = 0
    for v in caps:
        world = poses[index[v.frame]] @ v.frame_from_visual
        verts = np.asarray(v.mesh.vertices) @ world[:3, :3].T + world[:3, 3]
        center = verts.mean(axis=0)
        ext = np.ptp(np.asarray(v.mesh.vertices), axis=0)
        if ext[2] > ext[0] * 1.5:  # a capsule, not a ball
            n_caps += 1
            # The capsule's centre is the midpoint between its frame and one other frame of the robot.
            mids = (pos[index[v.frame]] + pos) / 2
            assert np.min(np.linalg.norm(mids - center, axis=1)) < 1e-9
    assert n_caps >= 6  # shoulder, upper arm, elbow offsets, forearm, wrist, flange, hand


def test_urdf_visuals_resolve_package_paths_and_fall_back_to_capsules(tmp_path, monkeypatch):
    pkg = tmp_path / "ros" / "my_arm_description"
    (pkg / "meshes").mkdir(parents=True)
    box = trimesh.creation.box(extents=[0.1, 0.2, 0.3])
    box.export(pkg / "meshes" / "link1.stl")
    urdf_dir = tmp_path / "elsewhere"
    urdf_dir.mkdir()
    urdf = f"""<robot name="arm">
  <link name="base"><visual><geometry><box size="0.2 0.2 0.1"/></geometry></visual></link>
  <link name="link1">
    <visual><origin xyz="0 0 0.15" rpy="0 0 1.5707963267948966"/>
      <geometry><mesh filename="package://my_arm_description/meshes/link1.stl" scale="2 2 2"/></geometry></visual>
    <inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <link name="link2">
    <visual><geometry><mesh filename="package://missing_pkg/meshes/nothing.stl"/></geometry></visual>
    <inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <link name="tip"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="link1"/><origin xyz="0 0 0.1"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="10" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="link1"/><child link="link2"/><origin xyz="0 0 0.3"/>
    <axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="10" velocity="1"/></joint>
  <joint name="j3" type="fixed"><parent link="link2"/><child link="tip"/><origin xyz="0.25 0 0"/></joint>
</robot>"""
    path = urdf_dir / "arm.urdf"
    path.write_text(urdf)
    robot = armkit.Robot.from_urdf(str(path))
    # Not found without the package path ...
    monkeypatch.delenv("ROS_PACKAGE_PATH", raising=False)
    assert geometry.resolve_mesh_path("package://my_arm_description/meshes/link1.stl", str(urdf_dir)) is None
    # ... found through ROS_PACKAGE_PATH (the folder holding the package, or the package itself).
    for entry in (tmp_path / "ros", pkg):
        monkeypatch.setenv("ROS_PACKAGE_PATH", str(entry))
        found = geometry.resolve_mesh_path("package://my_arm_description/meshes/link1.stl", str(urdf_dir))
        assert found == str(pkg / "meshes" / "link1.stl")
    visuals, notes = viewer.robot_visuals(robot, urdf=str(path))
    by_frame = {}
    for v in visuals:
        by_frame.setdefault(v.frame, []).append(v)
    assert [v.source for v in by_frame["base"]] == ["box"]
    np.testing.assert_allclose(np.ptp(by_frame["base"][0].mesh.vertices, axis=0), [0.2, 0.2, 0.1])
    (mesh_vis,) = [v for v in by_frame["link1"] if v.source.endswith("link1.stl")]
    np.testing.assert_allclose(np.ptp(mesh_vis.mesh.vertices, axis=0), [0.2, 0.4, 0.6], atol=1e-9)  # scale 2
    np.testing.assert_allclose(mesh_vis.frame_from_visual[:3, 3], [0, 0, 0.15])
    np.testing.assert_allclose(mesh_vis.frame_from_visual[:3, :3] @ [1, 0, 0], [0, 1, 0], atol=1e-12)  # yaw 90
    assert any("missing_pkg" in n for n in notes)
    # The missing mesh of link2 falls back to a capsule from link2 to its child frame `tip`.
    assert {v.source for v in by_frame["link2"]} == {"capsule"}
    caps = [v for v in by_frame["link2"] if np.ptp(v.mesh.vertices, axis=0)[2] > 0.2]
    assert len(caps) == 1
    np.testing.assert_allclose(caps[0].frame_from_visual[:3, 3], [0.125, 0, 0], atol=1e-12)


def test_frame_parents_from_the_urdf_and_from_the_chain():
    robot = armkit.models.load("ur5")
    parents = geometry.frame_parents(robot)
    names = robot.frame_names
    assert parents == {names[k]: names[k - 1] for k in range(1, len(names))}


# ------------------------------------------------------------------------------------------- IK session


def test_ik_session_reaches_targets_within_limits_and_moves_in_the_null_space():
    robot = armkit.models.load("panda")
    session = viewer.IkSession(robot)
    target = robot.fk(robot.random_configurations(1, seed=7)[0])
    res = session.set_target(target)
    assert res.success
    np.testing.assert_allclose(robot.fk(session.q), target, atol=1e-5)
    assert np.all(session.q >= robot.lower) and np.all(session.q <= robot.upper)
    np.testing.assert_allclose(session.sigma, np.linalg.svd(robot.jacobian(session.q), compute_uv=False))
    q_before = session.q.copy()
    session.set_posture(0.3)
    # The posture changed, the tool did not.
    assert np.linalg.norm(session.q - q_before) > 0.1
    np.testing.assert_allclose(robot.fk(session.q), target, atol=1e-5)
    assert np.all(session.q >= robot.lower) and np.all(session.q <= robot.upper)


def test_viewer_rejects_a_wrong_q_shape():
    robot = armkit.models.load("planar2r")
    v = viewer.Viewer(robot, port=free_port())
    try:
        with pytest.raises(ValueError, match=r"expected q of shape \(2,\)"):
            v.set_q(np.zeros(3))
    finally:
        v.close()


# -------------------------------------------------------------------------------------- in a real browser


def find_chromium():
    for name in ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable"):
        path = shutil.which(name)
        if path:
            return path
    return None


class Browser:
    """Headless Chromium driven over the DevTools protocol (one page): navigate, screenshot."""

    def __init__(self, exe, width, height):
        self.width, self.height = width, height
        self.profile = tempfile.mkdtemp(prefix="armkit-chromium-")
        self.proc = subprocess.Popen(
            [exe, "--headless=new", "--no-sandbox", "--no-first-run", "--disable-extensions",
             "--use-gl=angle", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
             f"--window-size={width},{height}", "--remote-debugging-port=0", f"--user-data-dir={self.profile}",
             "about:blank"],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        port_file = os.path.join(self.profile, "DevToolsActivePort")
        deadline = time.monotonic() + 60
        while not os.path.exists(port_file) or not open(port_file).read().strip():
            if time.monotonic() > deadline or self.proc.poll() is not None:
                raise RuntimeError("chromium did not start")
            time.sleep(0.1)
        self.port = int(open(port_file).read().split()[0])
        self.ws = None
        self.next_id = 0

    def open(self, url):
        """A new page (its own target) loading `url`; later calls talk to it."""
        import websockets.sync.client as wsc

        if self.ws is not None:
            self.ws.close()
        req = urllib.request.Request(f"http://127.0.0.1:{self.port}/json/new?{url}", method="PUT")
        page = json.loads(urllib.request.urlopen(req).read())
        self.ws = wsc.connect(page["webSocketDebuggerUrl"], max_size=None, open_timeout=30)
        self.call("Emulation.setDeviceMetricsOverride", width=self.width, height=self.height,
                  deviceScaleFactor=1, mobile=False)

    def call(self, method, **params):
        self.next_id += 1
        self.ws.send(json.dumps({"id": self.next_id, "method": method, "params": params}))
        while True:
            msg = json.loads(self.ws.recv(timeout=240))  # software WebGL on a loaded machine is slow
            if msg.get("id") == self.next_id:
                if "error" in msg:
                    raise RuntimeError(msg["error"])
                return msg["result"]

    def screenshot(self):
        import base64
        import io

        from PIL import Image

        data = base64.b64decode(self.call("Page.captureScreenshot", format="png")["data"])
        return np.asarray(Image.open(io.BytesIO(data)).convert("RGB")).astype(int)

    def close(self):
        try:
            if self.ws is not None:
                self.ws.close()
        finally:
            self.proc.terminate()
            try:
                self.proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
            shutil.rmtree(self.profile, ignore_errors=True)


@pytest.fixture(scope="module")
def browser():
    exe = find_chromium()
    if exe is None:
        msg = "no Chromium: install Debian's `chromium` (apt-get install -y chromium) to run the browser test"
        skip_or_fail(msg)
    b = Browser(exe, 800, 600)
    yield b
    b.close()


def robot_mask(img):
    """Pixels of the robot's orange (235, 110, 20) under any shading: red well above blue, green between."""
    r, g, b = img[..., 0], img[..., 1], img[..., 2]
    return (r > 90) & (r - b > 70) & (g > 0.25 * r) & (g < 0.75 * r)


def project(points, eye, look_at, fov, width, height):
    """Pinhole projection (three.js PerspectiveCamera: vertical fov, z-up world) -> pixel (x, y)."""
    fwd = np.asarray(look_at, float) - eye
    fwd /= np.linalg.norm(fwd)
    right = np.cross(fwd, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, fwd)
    rel = np.asarray(points, float) - eye
    depth = rel @ fwd
    f = 1.0 / np.tan(fov / 2)
    x_ndc = f * (rel @ right) / depth / (width / height)
    y_ndc = f * (rel @ up) / depth
    return np.stack([(x_ndc + 1) / 2 * width, (1 - y_ndc) / 2 * height], axis=1)


def sample_points(robot, q):
    """Points along every frame-to-frame segment of the robot at q (where the capsules are)."""
    pos = robot.fk_all(q)[:, :3, 3]
    pts = []
    for a, b in zip(pos[:-1], pos[1:]):
        if np.linalg.norm(b - a) > 0.05:
            pts += [a + s * (b - a) for s in (0.3, 0.5, 0.7)]
    return np.array(pts)


def hits(mask, pix, radius=6):
    """Fraction of pixel positions with robot pixels within `radius`."""
    h, w = mask.shape
    out = []
    for x, y in pix:
        x0, x1 = int(max(x - radius, 0)), int(min(x + radius + 1, w))
        y0, y1 = int(max(y - radius, 0)), int(min(y + radius + 1, h))
        out.append(x1 > x0 and y1 > y0 and mask[y0:y1, x0:x1].any())
    return float(np.mean(out))


# The control panel (top right) and the WebGL notice (top left) cover part of the 800 x 600 canvas.
COVERED = [(440, 800, 0, 330), (0, 330, 0, 160)]  # (x0, x1, y0, y1)


def uncovered(pix):
    keep = np.ones(len(pix), bool)
    for x0, x1, y0, y1 in COVERED:
        keep &= ~((pix[:, 0] >= x0 - 8) & (pix[:, 0] <= x1) & (pix[:, 1] >= y0) & (pix[:, 1] <= y1 + 8))
    return pix[keep]


def wait_for(browser, predicate, timeout=180):
    """Screenshots until `predicate(mask)` holds (the scene streams in over a websocket) or the timeout;
    the covered regions are cleared from the mask."""
    deadline = time.monotonic() + timeout
    while True:
        img = browser.screenshot()
        mask = robot_mask(img)
        for x0, x1, y0, y1 in COVERED:
            mask[y0:y1, x0:x1] = False
        if predicate(mask) or time.monotonic() > deadline:
            return img, mask
        time.sleep(0.3)


def save_debug(img, tag):
    """Keeps the screenshot when ARMKIT_VIEWER_SHOTS names a folder (for a human to look at)."""
    folder = os.environ.get("ARMKIT_VIEWER_SHOTS")
    if folder:
        from PIL import Image

        Image.fromarray(img.astype(np.uint8)).save(os.path.join(folder, f"viewer_{tag}.png"))


def test_viewer_draws_the_robot_where_its_projection_says_in_chromium(browser):
    robot = armkit.models.load("panda")
    width, height = 800, 600
    q1 = np.array([0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.8])
    q2 = np.array([-1.0, 0.5, 0.0, -1.0, 0.0, 1.4, 0.8])
    eye, look, fov = np.array([1.8, -1.8, 0.9]), np.array([0.45, 0.25, 0.6]), np.radians(50)
    v = viewer.Viewer(robot, port=free_port(), show_frames=False)
    try:
        v.set_camera(eye, look, fov)
        v.set_q(q1)
        browser.open(v.url)
        pix1 = uncovered(project(sample_points(robot, q1), eye, look, fov, width, height))
        pix2 = uncovered(project(sample_points(robot, q2), eye, look, fov, width, height))
        assert len(pix1) >= 15 and len(pix2) >= 15
        img1, mask1 = wait_for(browser, lambda m: hits(m, pix1) > 0.9)
        save_debug(img1, "q1")
        assert mask1.sum() > 2000, "no robot pixels on the screenshot"
        assert hits(mask1, pix1) > 0.9
        # Robot pixels stay within the projection's bounding box (plus the capsule radius on screen).
        ys, xs = np.nonzero(mask1)
        lo, hi = pix1.min(axis=0) - 45, pix1.max(axis=0) + 45
        inside = (xs >= lo[0]) & (xs <= hi[0]) & (ys >= lo[1]) & (ys <= hi[1])
        assert inside.mean() > 0.97
        # Moving q moves the picture: the new pose is drawn, the old one is gone where the two differ.
        v.set_q(q2)
        img2, mask2 = wait_for(browser, lambda m: hits(m, pix2) > 0.9)
        save_debug(img2, "q2")
        assert hits(mask2, pix2) > 0.9
        far = [p for p in pix1 if np.min(np.linalg.norm(pix2 - p, axis=1)) > 40]
        assert len(far) >= 3
        assert hits(mask2, far) < 0.3
        assert (mask1 ^ mask2).sum() > 2000
    finally:
        v.close()


def test_play_shows_the_sample_at_the_slider_time():
    import types

    robot = armkit.models.load("planar2r")
    t = np.linspace(0.0, 1.0, 11)
    q = np.stack([t, -t], axis=1)
    log = types.SimpleNamespace(t=t, q=q, ee_pose=robot.fk(q))
    v = viewer.play(robot, log, port=free_port(), block=False)
    try:
        k = v.show_time(0.42)
        assert k == 5  # the first sample at or after 0.42 s
        np.testing.assert_array_equal(v.q, q[5])
        v.show_time(5.0)  # past the end: the last sample
        np.testing.assert_array_equal(v.q, q[-1])
    finally:
        v.close()
    with pytest.raises(ValueError, match="expected log.t"):
        viewer.play(robot, types.SimpleNamespace(t=t, q=q[:, :1]), port=free_port(), block=False)


def test_example_robot_data_panda_meshes_are_found_and_loaded():
    """package://example-robot-data/... resolves against the URDF's own folders; the DAE meshes load."""
    require("collada")  # DAE meshes need pycollada (armkit[viewer])
    path = os.path.join(require_erd(), "panda_description", "urdf", "panda.urdf")
    if not os.path.exists(path):
        skip_or_fail(f"example-robot-data file missing: {path}")
    robot = armkit.Robot.from_urdf(path, tip="panda_hand_tcp")
    visuals, notes = viewer.robot_visuals(robot, urdf=path)
    assert notes == []
    sources = [os.path.basename(v.source) for v in visuals]
    assert sources[:8] == [f"link{k}.dae" for k in range(8)] and "hand.dae" in sources
    for v in visuals:
        assert os.path.isfile(v.source) and len(v.mesh.faces) > 100
    # Each mesh sits on its link: link k's mesh, placed at the link frame, stays within 0.35 m of it.
    q = robot.neutral()
    poses = robot.fk_all(q)
    index = {n: k for k, n in enumerate(robot.frame_names)}
    for v in visuals:
        world = poses[index[v.frame]] @ v.frame_from_visual
        verts = np.asarray(v.mesh.vertices) @ world[:3, :3].T + world[:3, 3]
        assert np.linalg.norm(verts.mean(axis=0) - poses[index[v.frame]][:3, 3]) < 0.35


def test_ellipsoid_triangles_face_outward_even_for_a_reflected_frame():
    """Regression: the SVD's U can be a reflection (det -1); mirrored triangles faced inward and the
    transparent ellipsoid washed out the whole scene in interactive_ik."""
    robot = armkit.models.load("planar2r")
    v = viewer.Viewer(robot, port=free_port())
    try:
        axes = np.diag([1.0, 1.0, -1.0])  # det -1
        center = np.array([0.1, 0.2, 0.3])
        h = v.add_ellipsoid(center, axes, [0.3, 0.2, 0.1])
        verts, faces = np.asarray(h.vertices, float), np.asarray(h.faces)
        tri = verts[faces]
        normals = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
        outward = np.einsum("ij,ij->i", normals, tri.mean(axis=1) - center)
        assert np.all(outward > 0)
        # And the surface is the ellipsoid: every vertex satisfies sum (x_i / a_i)^2 = 1 in its axes.
        local = (verts - center) @ axes
        np.testing.assert_allclose(np.sum((local / [0.3, 0.2, 0.1]) ** 2, axis=1), 1.0, rtol=1e-5)
    finally:
        v.close()


def _diff_mask(a, b, threshold=40):
    """Pixels that differ between two screenshots (any channel by more than ``threshold``)."""
    d = np.abs(a - b).max(axis=2) > threshold
    for x0, x1, y0, y1 in COVERED:
        d[y0:y1, x0:x1] = False
    return d


def test_ur10_meshes_are_drawn_where_the_projection_says_in_chromium(browser):
    """Issue 14 item 3: example-robot-data's UR10 (DAE meshes, plain materials) was invisible in the browser
    (only the frame axes were drawn). Its meshes, at two configurations, change the pixels where the pinhole
    projection of its links says, and nowhere far from them; the viewer drew meshes (not capsules)."""
    require("collada")
    path = os.path.join(require_erd(), "ur_description", "urdf", "ur10_robot.urdf")
    robot = armkit.Robot.from_urdf(path)
    width, height = 800, 600
    q1 = np.array([0.0, -1.2, 1.4, -0.2, 1.57, 0.0])
    q2 = np.array([1.3, -0.5, 0.6, -1.5, 1.57, 0.0])
    eye, look, fov = np.array([2.4, -2.4, 1.4]), np.array([0.0, 0.2, 0.5]), np.radians(50)
    v = viewer.Viewer(robot, urdf=path, port=free_port(), show_frames=False, geometry="meshes")
    try:
        assert v.geometry == "meshes" and v.notes == []
        v.set_camera(eye, look, fov)
        v.set_q(q1)
        browser.open(v.url)
        pix1 = uncovered(project(sample_points(robot, q1), eye, look, fov, width, height))
        pix2 = uncovered(project(sample_points(robot, q2), eye, look, fov, width, height))
        assert len(pix1) >= 8 and len(pix2) >= 8
        img1 = None
        deadline = time.monotonic() + 180
        while True:  # the scene streams in: wait until the first picture is stable
            time.sleep(1.0)
            img = browser.screenshot()
            if img1 is not None and np.abs(img - img1).max() < 5 or time.monotonic() > deadline:
                img1 = img
                break
            img1 = img
        v.set_q(q2)
        deadline = time.monotonic() + 180
        while True:
            time.sleep(0.5)
            img2 = browser.screenshot()
            diff = _diff_mask(img1, img2)
            if hits(diff, pix2, radius=8) > 0.6 or time.monotonic() > deadline:
                break
        save_debug(img1, "ur10_q1")
        save_debug(img2, "ur10_q2")
        assert diff.sum() > 3000, "the meshes did not show: moving the arm changed no pixels"
        # Where the links are at q1 or at q2, the picture changed (the mesh left or arrived) ...
        assert hits(diff, pix1, radius=8) > 0.6 and hits(diff, pix2, radius=8) > 0.6  # the base does not move
        # ... and the changed pixels lie near the links (within the mesh radius on screen).
        ys, xs = np.nonzero(diff)
        both = np.vstack([pix1, pix2])
        lo, hi = both.min(axis=0) - 70, both.max(axis=0) + 70
        inside = (xs >= lo[0]) & (xs <= hi[0]) & (ys >= lo[1]) & (ys <= hi[1])
        assert inside.mean() > 0.97
    finally:
        v.close()


def test_geometry_option_and_the_robots_own_urdf():
    robot = armkit.models.load("planar2r")
    with pytest.raises(ValueError, match="does not come from a URDF"):
        viewer.Viewer(robot, port=free_port(), geometry="meshes")
    with pytest.raises(ValueError, match="geometry 'wire'"):
        viewer.show(robot, port=free_port(), geometry="wire", block=False)
    v = viewer.Viewer(robot, port=free_port())
    try:
        assert v.geometry == "capsules"
    finally:
        v.close()


def test_a_textured_visual_without_an_image_is_drawn_in_its_material_colour():
    """The cause of the invisible UR10: trimesh reads its DAE meshes as a texture visual with no image, and
    the browser drew nothing for it; the viewer hands over vertex colours of the material's colour."""
    require("collada")
    path = os.path.join(ERD_ROBOTS, "ur_description", "meshes", "ur10", "visual", "upperarm.dae")
    if not os.path.exists(path):
        require_erd()
        skip_or_fail(f"example-robot-data lacks {path}")
    mesh = trimesh.load(path, force="mesh")
    assert mesh.visual.kind == "texture"
    material = mesh.visual.material
    if getattr(material, "image", None) is not None or getattr(material, "baseColorTexture", None) is not None:
        # newer trimesh bakes the DAE's material colours into a small texture image with UVs: the browser
        # draws that as it is (the mesh-pixel browser test shows it), so the viewer must leave it alone...
        assert viewer._displayable(mesh) is mesh
        # ...and a texture visual that has no image (what older trimesh made of the same file) is converted
        bare = mesh.copy()
        bare.visual = trimesh.visual.TextureVisuals(uv=None, material=trimesh.visual.material.SimpleMaterial(
            diffuse=material.main_color))
        mesh = bare
    shown = viewer._displayable(mesh)
    assert shown.visual.kind == "vertex"
    colors = np.asarray(shown.visual.vertex_colors)
    np.testing.assert_array_equal(colors[0], mesh.visual.material.main_color)
    assert np.all(colors == colors[0]) and len(colors) == len(mesh.vertices)
