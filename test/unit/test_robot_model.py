"""autocharge.robot_model: the geometry read from the URDFs, against the files' numbers by hand;
and the one-source check: no YAML key or code default repeats (or contradicts) the URDFs and
the dock database."""
import dataclasses
import pathlib
import re
import tokenize

import pytest
import yaml

from autocharge import robot_model as rm
from autocharge.config import ConfigError

REPO = pathlib.Path(__file__).resolve().parents[2]
TOL = 1e-12  # [m] sums of a few decimal numbers from the URDF

SMALL_ROBOT = """<robot name="r">
  <link name="base_footprint"/>
  <joint name="base_footprint_joint" type="fixed">
    <parent link="base_footprint"/><child link="base_link"/><origin xyz="0 0 0.05"/>
  </joint>
  <link name="base_link">
    <collision><origin xyz="-0.1 0 0"/><geometry><box size="0.3 0.2 0.05"/></geometry></collision>
  </link>
  <link name="lw"><collision><geometry><cylinder radius="0.05" length="0.02"/></geometry>
    </collision><visual><geometry><cylinder radius="0.05" length="0.03"/></geometry></visual></link>
  <link name="rw"><collision><geometry><sphere radius="0.05"/></geometry></collision></link>
  <joint name="left_wheel_joint" type="continuous">
    <parent link="base_link"/><child link="lw"/><origin xyz="0 0.12 0"/></joint>
  <joint name="right_wheel_joint" type="continuous">
    <parent link="base_link"/><child link="rw"/><origin xyz="0 -0.1 0"/></joint>
  <link name="mast"/>
  <joint name="mast_joint" type="fixed">
    <parent link="base_link"/><child link="mast"/><origin xyz="0.02 0 0.1" rpy="0 0 1.5707963267948966"/>
  </joint>
  <link name="camera_link"/>
  <joint name="camera_joint" type="fixed">
    <parent link="mast"/><child link="camera_link"/><origin xyz="0.03 0 0.01"/></joint>
  <link name="charging_link"/>
  <joint name="charging_joint" type="fixed">
    <parent link="base_link"/><child link="charging_link"/><origin xyz="-0.2 0 -0.04"/></joint>
</robot>"""


def test_the_package_robot_by_hand():
    # urdf/robot.urdf: wheel spheres r 0.0325, joints at y = +-0.07, tyres 0.026 wide; camera_joint
    # (0.04, 0, 0.0875), charging_joint (-0.05, 0, -0.0175), base_link 0.0325 above the footprint;
    # chassis box 0.20 x 0.10 centred at x = -0.05
    r = rm.package_robot()
    assert (r.wheel_radius, r.wheel_separation, r.wheel_width) == pytest.approx((0.0325, 0.14, 0.026), abs=TOL)
    assert r.camera == pytest.approx((0.04, 0.0, 0.0875), abs=TOL)
    assert r.receiver == pytest.approx((-0.05, 0.0, -0.0175), abs=TOL)
    assert r.camera_x == pytest.approx(0.04, abs=TOL)
    assert r.receiver_behind_camera == pytest.approx(0.09, abs=TOL)   # 0.04 - (-0.05)
    assert r.camera_height == pytest.approx(0.12, abs=TOL)            # 0.0325 + 0.0875
    assert r.chassis == pytest.approx((-0.15, 0.05, -0.05, 0.05), abs=TOL)
    # tyre corners: x = +-r, y = +-(0.07 + 0.013)
    tyres = [c for corner in r.footprint()[4:] for c in corner]
    assert tyres == pytest.approx([0.0325, 0.083, 0.0325, -0.083, -0.0325, 0.083, -0.0325, -0.083],
                                  abs=TOL)


def test_a_robot_with_a_chain_a_turned_mast_and_mixed_wheels():
    r = rm.parse_robot(SMALL_ROBOT, "small")
    # left: cylinder r 0.05 (its collision), width its visual 0.03; right: sphere r 0.05
    assert (r.wheel_radius, r.wheel_width) == pytest.approx((0.05, 0.03), abs=TOL)
    assert r.wheel_separation == pytest.approx(0.22, abs=TOL)          # 0.12 - (-0.1)
    # camera on a mast turned 90 deg: its x 0.03 along the mast is base_link's +y
    assert r.camera == pytest.approx((0.02, 0.03, 0.11), abs=TOL)
    assert r.receiver_behind_camera == pytest.approx(0.22, abs=TOL)    # 0.02 - (-0.2)
    assert r.axle_height == pytest.approx(0.05, abs=TOL)
    assert r.chassis == pytest.approx((-0.25, 0.05, -0.1, 0.1), abs=TOL)


@pytest.mark.parametrize("change, why", [
    (('<sphere radius="0.05"/>', '<sphere radius="0.06"/>'), "radii differ"),
    (('name="charging_link"/>', 'name="receiver"/>'), "charging_link"),
    (('name="left_wheel_joint"', 'name="lwj"'), "left_wheel_joint"),
    (("</robot>", ""), "small"),  # not XML
])
def test_a_description_without_its_parts_is_refused(change, why):
    with pytest.raises(ConfigError, match=why):
        rm.parse_robot(SMALL_ROBOT.replace(*change), "small")


def test_the_package_station_by_hand():
    # urdf/station.urdf: tag_joint (0, 0, 0.12) rpy (pi/2, 0, pi/2): tag x = station y,
    # tag y = z, tag z = station x; body box 0.04 x 0.30 centred at x = -0.02; wall 0.02 x 4.0
    # centred at x = -0.05
    s = rm.package_station()
    assert s.tag == pytest.approx((0.0, 0.0, 0.12), abs=TOL)
    t = s.T_station_tag()
    assert t[:3, 0] == pytest.approx((0, 1, 0), abs=1e-12)
    assert t[:3, 1] == pytest.approx((0, 0, 1), abs=1e-12)
    assert t[:3, 2] == pytest.approx((1, 0, 0), abs=1e-12)
    assert s.body == pytest.approx((-0.04, 0.0, -0.15, 0.15), abs=TOL)
    assert s.wall == pytest.approx((-0.06, -0.04, -2.0, 2.0), abs=TOL)


def test_the_camera_looks_at_the_tag_centre_height():
    assert rm.package_robot().camera_height == pytest.approx(rm.package_station().tag[2], abs=TOL)


# --- one source ------------------------------------------------------------------------------

# YAML keys that are the URDFs' now: none of config/*.yaml may set them (a set key would
# override the URDF, with a warning; the package itself sets none)
URDF_KEYS = {"wheel_radius", "wheel_separation", "wheel_diameter", "camera_x", "receiver_x",
             "tag_x"}


def all_keys(data):
    if isinstance(data, dict):
        for k, v in data.items():
            yield k
            yield from all_keys(v)


@pytest.mark.parametrize("path", sorted((REPO / "config").glob("*.yaml")), ids=lambda p: p.name)
def test_no_yaml_repeats_the_urdf(path):
    keys = set(all_keys(yaml.safe_load(path.read_text()) or {}))
    assert not keys & URDF_KEYS, "%s repeats the URDF's %s" % (path.name, sorted(keys & URDF_KEYS))


def test_the_code_defaults_are_the_urdfs():
    from autocharge.bench.envelope import Envelope
    from autocharge.docking.database import Dock
    from autocharge.base.odometry import OdometryConfig
    from autocharge.base.wheel_control import WheelSpeedConfig
    from autocharge.bench.kinematic_loop import FOOTPRINT, KinematicConfig
    from autocharge.docking.smooth import SmoothDockingConfig
    r = rm.package_robot()
    for cfg in (OdometryConfig(), WheelSpeedConfig()):
        assert (cfg.wheel_radius, cfg.wheel_separation) == (r.wheel_radius, r.wheel_separation)
    for cfg in (SmoothDockingConfig(), KinematicConfig(), Envelope()):
        assert cfg.camera_x == r.camera_x
    assert KinematicConfig().wheel_separation == r.wheel_separation
    assert FOOTPRINT == r.footprint()
    assert Dock().receiver_x == r.receiver_behind_camera


def test_the_default_dock_is_the_databases():
    # the fallback station of a run without a database file is config/docks.yaml's
    from autocharge.docking.database import Dock, package_docks
    listed = package_docks()["station"]
    default = Dock()
    for f in dataclasses.fields(Dock):
        assert getattr(default, f.name) == pytest.approx(getattr(listed, f.name), abs=TOL), f.name


def test_the_detector_launch_tag_size_is_the_databases():
    # ar_track_alvar's marker_size [cm] of the launch against the dock database's tag_size [m]
    from autocharge.docking.database import package_docks
    text = (REPO / "launch" / "includes" / "docking_stack.launch.xml").read_text()
    size_cm = float(re.search(r'<arg name="marker_size" default="([0-9.]+)"', text).group(1))
    for dock in package_docks().values():
        assert size_cm / 100.0 == pytest.approx(dock.tag_size, abs=TOL), dock.id


def test_the_urdf_numbers_appear_in_no_module():
    # the numbers of the wheels (radius, diameter, separation), the camera mount and the
    # receiver appear as number literals (comments and docstrings aside) nowhere in the package's
    # Python but as the dock database's default station (autocharge.docking.database: x = -0.04)
    numbers = {"0.0325", "0.065", "0.14", "0.04", "0.09", "0.0875", "0.0175"}
    found = []
    for path in sorted(list((REPO / "src" / "autocharge").rglob("*.py"))
                       + list((REPO / "tools").glob("*.py"))):
        with open(path, "rb") as f:
            for tok in tokenize.tokenize(f.readline):
                if tok.type == tokenize.NUMBER and tok.string in numbers:
                    found.append((str(path.relative_to(REPO)), tok.line.split("#")[0].strip()))
    assert found == [("src/autocharge/docking/database.py", "x: float = -0.04")]
