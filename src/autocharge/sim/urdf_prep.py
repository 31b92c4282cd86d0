"""The URDFs as pybullet loads them (no ROS): the robot without a massless root, the station
with its dock's tag mesh. Each writes a rewritten copy into a directory and returns its path.
Used by autocharge.sim.world."""
import os
import xml.etree.ElementTree as ET

from autocharge import geometry
from autocharge.config import ConfigError
from autocharge.robot_model import TAG_LINK  # the link whose mesh is the tag picture
from autocharge.sim.tag_mesh import write_tag_mesh


def robot_from_base_link(path, out_dir):
    """(path, footprint) of the robot URDF ``path`` as pybullet loads it. A root link without
    mass (REP 120's base_footprint, for KDL) is dropped with its fixed joint, so base_link is
    pybullet's base: pybullet would give a link without inertia 1 kg; the copy is written to
    ``out_dir``. footprint: (name, T_base_footprint 4x4), or None when the root has a mass (the
    file is used as it is)."""
    tree = ET.parse(path)
    robot = tree.getroot()
    children = {j.find("child").get("link") for j in robot.iter("joint")}
    root = next(link for link in robot.iter("link") if link.get("name") not in children)
    if root.find("inertial") is not None:
        return path, None
    joints = [j for j in robot.findall("joint")
              if j.find("parent").get("link") == root.get("name")]
    if len(joints) != 1 or joints[0].get("type") != "fixed" or \
            joints[0].find("child").get("link") != "base_link":
        raise ConfigError("robot URDF %s: the massless root %s must hold base_link by one "
                          "fixed joint" % (path, root.get("name")))
    origin = joints[0].find("origin")
    origin = origin.attrib if origin is not None else {}
    xyz = [float(v) for v in origin.get("xyz", "0 0 0").split()]
    rpy = [float(v) for v in origin.get("rpy", "0 0 0").split()]
    t_footprint_base = geometry.transform(xyz, geometry.quaternion_from_euler(*rpy))
    footprint = (root.get("name"), geometry.invert(t_footprint_base))
    robot.remove(root)
    robot.remove(joints[0])
    out = os.path.join(out_dir, "robot_from_base_link.urdf")
    tree.write(out)
    return out, footprint


def station_with_tag(station_urdf, out_dir, dock):
    """(path, mesh path) of ``station_urdf`` with its tag link drawn from a freshly written
    mesh of the dock's dictionary, id and size, both in ``out_dir`` (absolute paths: pybullet
    cannot resolve package://)."""
    obj = write_tag_mesh(out_dir, dock.tag_dictionary, dock.tag_id, dock.tag_size)
    tree = ET.parse(station_urdf)
    found = False
    for link in tree.getroot().iter("link"):
        if link.get("name") == TAG_LINK:
            for mesh in link.iter("mesh"):
                mesh.set("filename", obj)
                found = True
        if link.find("inertial") is None:  # the massless root: pybullet would warn and
            # take 1 kg; the station is a fixed base, so mass 0 says the same
            inertial = ET.SubElement(link, "inertial")
            ET.SubElement(inertial, "mass", value="0")
            ET.SubElement(inertial, "inertia", ixx="0", ixy="0", ixz="0", iyy="0", iyz="0",
                          izz="0")
    if not found:
        raise ConfigError("station URDF %s has no mesh in link %r" % (station_urdf, TAG_LINK))
    out = os.path.join(out_dir, "station_%s.urdf" % dock.id)
    tree.write(out)
    return out, obj
