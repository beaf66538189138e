"""The geometry the viewer draws for a robot: the URDF's visual elements (meshes found on disk, boxes,
cylinders, spheres) or, for a robot without them (the embedded ones), capsules generated from the frame
offsets, so that the arm is recognisable.

A visual is ``Visual(frame, mesh, frame_from_visual, source)``: a ``trimesh.Trimesh`` in its own
coordinates, rigidly attached to the robot frame ``frame`` (a name of ``robot.frame_names``) by the 4x4
transform ``frame_from_visual`` (m). The robot's frames are its URDF links, so URDF visuals attach to the
frame named as their link.
"""

import os
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field

import numpy as np

__all__ = ["Visual", "robot_visuals", "urdf_visuals", "capsule_visuals", "resolve_mesh_path", "frame_parents"]


@dataclass
class Visual:
    """One drawable piece: ``mesh`` (trimesh, m) placed at ``robot.fk(q, frame) @ frame_from_visual``; ``source``
    the file it came from (or "capsule", "box", ...); ``color`` RGB 0-255 or None (the mesh's own)."""

    frame: str
    mesh: object
    frame_from_visual: np.ndarray
    source: str = "capsule"
    color: tuple = field(default=None)


def _rpy_matrix(rpy):
    """URDF's fixed-axis roll-pitch-yaw: ``R = Rz(yaw) Ry(pitch) Rx(roll)``."""
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.array([
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ])


def _origin(elem):
    out = np.eye(4)
    o = elem.find("origin") if elem is not None else None
    if o is not None:
        out[:3, 3] = [float(v) for v in o.get("xyz", "0 0 0").split()]
        out[:3, :3] = _rpy_matrix([float(v) for v in o.get("rpy", "0 0 0").split()])
    return out


def resolve_mesh_path(filename, urdf_dir, package_path=None):
    """The file a URDF mesh ``filename`` names, or None when not found (``urdf_dir``: the URDF's folder).

    ``package://PKG/REST`` is looked up as ``D/REST`` for every folder ``D`` called ``PKG`` among the URDF's
    folder and its ancestors, as ``A/PKG/REST`` for every such ancestor ``A``, and likewise under each entry
    of ``package_path`` (default: the ``ROS_PACKAGE_PATH`` environment variable, ``:``-separated).
    ``file://PATH`` and plain paths are taken relative to the URDF's folder.
    """
    if filename.startswith("file://"):
        filename = filename[len("file://"):]
    if not filename.startswith("package://"):
        path = filename if os.path.isabs(filename) else os.path.join(urdf_dir or ".", filename)
        return path if os.path.isfile(path) else None
    pkg, _, rest = filename[len("package://"):].partition("/")
    if package_path is None:
        package_path = [p for p in os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep) if p]
    roots = []
    d = os.path.abspath(urdf_dir or ".")
    while True:
        roots.append(d)
        parent = os.path.dirname(d)
        if parent == d:
            break
        d = parent
    candidates = []
    for root in roots + list(package_path):
        if os.path.basename(os.path.normpath(root)) == pkg:
            candidates.append(os.path.join(root, rest))
        candidates.append(os.path.join(root, pkg, rest))
    for c in candidates:
        if os.path.isfile(c):
            return c
    return None


def _read_urdf(urdf):
    """(root element, folder) of a URDF path or XML text."""
    text = str(urdf)
    if text.lstrip().startswith("<"):
        return ET.fromstring(text), None
    return ET.parse(text).getroot(), os.path.dirname(os.path.abspath(text))


def frame_parents(robot, urdf=None):
    """``{frame: parent frame}`` for the robot's frames: from the joints of ``urdf`` (path or XML) when given, otherwise the
    frame order (the embedded robots are serial chains listed base to tip)."""
    names = list(robot.frame_names)
    parents = {}
    if urdf is not None:
        root, _ = _read_urdf(urdf)
        for j in root.findall("joint"):
            parent, child = j.find("parent"), j.find("child")
            if parent is not None and child is not None:
                parents[child.get("link")] = parent.get("link")
        known = set(names)
        out = {}
        for n in names:
            p = parents.get(n)
            while p is not None and p not in known:  # skip links the chain extraction dropped
                p = parents.get(p)
            if p is not None:
                out[n] = p
        return out
    return {names[k]: names[k - 1] for k in range(1, len(names))}


def urdf_visuals(robot, urdf, package_path=None, color=None):
    """The visual elements of ``urdf`` (a path or XML text) on the frames of ``robot``; ``package_path``: extra
    folders for ``package://`` (see `resolve_mesh_path`); ``color``: RGB 0-255 for every visual (None: the
    URDF's material colours).

    Returns ``(visuals, missing)``: the loaded `Visual` list and the list of ``(link, reason)`` for visuals
    that could not be drawn (mesh file not found, format trimesh cannot read). Meshes are scaled by their
    ``scale`` attribute; boxes, cylinders (axis z) and spheres are generated.
    """
    import trimesh

    root, urdf_dir = _read_urdf(urdf)
    frames = set(robot.frame_names)
    visuals, missing = [], []
    for link in root.findall("link"):
        name = link.get("name")
        if name not in frames:
            continue
        for vis in link.findall("visual"):
            geom = vis.find("geometry")
            if geom is None or len(geom) == 0:
                continue
            g = geom[0]
            placement = _origin(vis)
            rgba = vis.find("material/color")
            vcolor = color
            if rgba is not None and color is None:
                vcolor = tuple(int(255 * float(c)) for c in rgba.get("rgba", "0.7 0.7 0.7 1").split()[:3])
            try:
                if g.tag == "mesh":
                    path = resolve_mesh_path(g.get("filename", ""), urdf_dir, package_path)
                    if path is None:
                        missing.append((name, f"mesh file not found: {g.get('filename')}"))
                        continue
                    mesh = trimesh.load(path, force="mesh")
                    scale = [float(s) for s in g.get("scale", "1 1 1").split()]
                    mesh.apply_scale(scale if len(scale) == 3 else scale[0])
                    source = path
                elif g.tag == "box":
                    mesh = trimesh.creation.box(extents=[float(s) for s in g.get("size").split()])
                    source = "box"
                elif g.tag == "cylinder":
                    mesh = trimesh.creation.cylinder(radius=float(g.get("radius")), height=float(g.get("length")))
                    source = "cylinder"
                elif g.tag == "sphere":
                    mesh = trimesh.creation.icosphere(subdivisions=2, radius=float(g.get("radius")))
                    source = "sphere"
                else:
                    missing.append((name, f"unsupported geometry <{g.tag}>"))
                    continue
            except Exception as e:  # a broken or unreadable mesh file must not stop the viewer
                missing.append((name, f"{g.tag}: {e}"))
                continue
            visuals.append(Visual(name, mesh, placement, source, vcolor))
    return visuals, missing


def capsule_visuals(robot, radius=None, parents=None, frames=None):
    """Capsules from every frame to each child frame, sized from the robot: one per parent-child offset
    longer than the radius (the offset is constant in the parent frame: a child frame sits on its joint's
    axis), plus a ball at each joint frame. ``radius`` defaults to 4 % of the arm's extent at neutral,
    clamped to [1.5, 6] cm. ``parents``: ``{frame: parent}`` (default `frame_parents`); ``frames``: draw only
    capsules whose parent frame is in this set.
    """
    import trimesh

    names = list(robot.frame_names)
    poses = np.asarray(robot.fk_all(robot.neutral()), dtype=float)
    pos = poses[:, :3, 3]
    extent = max(np.ptp(pos, axis=0).max(), 1e-3)
    if radius is None:
        radius = float(np.clip(0.04 * extent, 0.015, 0.06))
    parents = frame_parents(robot) if parents is None else parents
    index = {n: k for k, n in enumerate(names)}
    out = []
    for child, parent in parents.items():
        if frames is not None and parent not in frames:
            continue
        ip, ic = index[parent], index[child]
        offset = np.linalg.inv(poses[ip]) @ np.append(pos[ic], 1.0)
        length = np.linalg.norm(offset[:3])
        if length < radius:
            continue
        mesh = trimesh.creation.capsule(height=length, radius=radius, count=[12, 12])
        # trimesh's capsule is centred on the origin along z: rotate z onto the offset, move to its middle.
        z = offset[:3] / length
        helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
        x = np.cross(helper, z)
        x /= np.linalg.norm(x)
        y = np.cross(z, x)
        placement = np.eye(4)
        placement[:3, :3] = np.stack([x, y, z], axis=1)
        placement[:3, 3] = offset[:3] / 2
        out.append(Visual(parent, mesh, placement, "capsule"))
    for n in names[1:]:
        if n in parents or frames is None:
            ball = trimesh.creation.icosphere(subdivisions=2, radius=1.25 * radius)
            out.append(Visual(n, ball, np.eye(4), "capsule"))
    return out


def robot_visuals(robot, urdf=None, package_path=None, color=None):
    """What the viewer draws for ``robot``: the URDF's visuals when ``urdf`` is given and has any, capsules for the links
    whose visuals could not be loaded, and capsules for everything when there is no URDF or it has no visual
    element (``package_path`` and ``color`` as in `urdf_visuals`). Returns ``(visuals, notes)``, ``notes`` the human-readable list of what fell back and why."""
    notes = []
    if urdf is not None:
        visuals, missing = urdf_visuals(robot, urdf, package_path, color)
        notes += [f"{link}: {why}" for link, why in missing]
        if visuals:
            failed = {link for link, _ in missing}
            if failed:
                visuals += capsule_visuals(robot, parents=frame_parents(robot, urdf), frames=failed)
            return visuals, notes
        notes.append("no drawable visual in the URDF: capsules from the link geometry")
        return capsule_visuals(robot, parents=frame_parents(robot, urdf)), notes
    return capsule_visuals(robot), notes
