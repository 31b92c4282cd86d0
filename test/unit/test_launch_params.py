"""Every bridge parameter is changeable from one place: each key of config/sim.yaml set in a
user's YAML (sim_docking.launch's ``sim_config``) reaches the bridge, and each launch argument
given wins over the YAML. Read with roslaunch's own XML loader (no master)."""
import os
import xml.etree.ElementTree as ET

import pytest
import yaml

roslaunch_config = pytest.importorskip("roslaunch.config")
xmlloader = pytest.importorskip("roslaunch.xmlloader")

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
LAUNCH = os.path.join(ROOT, "launch", "sim_docking.launch")
SIM_YAML = os.path.join(ROOT, "config", "sim.yaml")
BRIDGE = "/pybullet_bridge/"

# sim_docking.launch's argument -> the bridge's parameter it sets, and a value given for it
ARGS = {
    "start_x": ("start_x", -1.5), "start_y": ("start_y", 0.25), "start_yaw": ("start_yaw", 0.5),
    "gui": ("gui", True), "lockstep": ("lockstep", False), "lockstep_timeout": ("lockstep_timeout", 3.0),
    "pace": ("pace", 2.0), "camera_noise_stddev": ("camera_noise_stddev", 0.02),
    "camera_renderer": ("camera_renderer", "pybullet"), "camera_blur_sigma": ("camera_blur_sigma", 0.7),
    "camera_width": ("camera_width", 320), "camera_height": ("camera_height", 240),
    "seed": ("seed", 17), "profile": ("reality_profile", "calibrated"), "reality_seed": ("reality_seed", 5),
    "world_docks_file": ("docks_file", "/elsewhere/docks.yaml"),
    "world_robot_urdf": ("robot_urdf", "/elsewhere/robot.urdf"),
    "drive": ("drive", "ideal"), "serial_link": ("serial_link", "/elsewhere/link"),
}
# keys whose value the launch always sets (each from an argument above): the start pose (the
# pipeline's initial_orientation comes from the same argument), the world's dock database and
# the firmware's serial line (the launch's robot_base nodes open the same path) and drive (it
# decides which nodes the launch starts)
LAUNCH_OWNED = {"start_x", "start_y", "start_yaw", "docks_file", "drive", "serial_link"}


def load_launch(launch, *argv):
    """roslaunch's configuration of launch/``launch`` with the arguments ``argv``."""
    cfg = roslaunch_config.ROSLaunchConfig()
    xmlloader.XmlLoader().load(os.path.join(ROOT, "launch", launch), cfg,
                               argv=[launch] + list(argv), verbose=False)
    return cfg


def bridge_params(*argv):
    cfg = load_launch("sim_docking.launch", *argv)
    return {k[len(BRIDGE):]: p.value for k, p in cfg.params.items() if k.startswith(BRIDGE)}, cfg


def changed(value):
    """A value unlike ``value``, of its type."""
    if isinstance(value, bool):
        return not value
    if isinstance(value, (int, float)):
        return value + 3
    return "changed_" + value


@pytest.fixture(scope="module")
def user_yaml(tmp_path_factory):
    with open(SIM_YAML) as f:
        values = {k: changed(v) for k, v in yaml.safe_load(f).items()}
    path = str(tmp_path_factory.mktemp("sim") / "mine.yaml")
    with open(path, "w") as f:
        yaml.safe_dump(values, f)
    return path, values


def test_every_key_of_the_users_yaml_reaches_the_bridge(user_yaml):
    path, values = user_yaml
    got, _ = bridge_params("sim_config:=" + path)
    wrong = {k: (v, got.get(k)) for k, v in values.items()
             if k not in LAUNCH_OWNED and got.get(k) != v}
    assert not wrong, "sim_config's value lost (wanted, got): %s" % wrong


def declared_args():
    root = ET.parse(LAUNCH).getroot()
    return {a.get("name") for a in root.findall("arg")}


def test_each_launch_argument_given_wins_over_the_users_yaml(user_yaml):
    path, _ = user_yaml
    args = dict(ARGS)
    if "odometry_source" in declared_args():  # forwarded once the drive's models have it
        args["odometry_source"] = ("odometry_source", "encoder")
    for arg, (param, value) in args.items():
        got, _ = bridge_params("sim_config:=" + path, "%s:=%s" % (arg, value))
        assert got[param] == value, arg


def test_the_launch_owned_keys_each_have_an_argument():
    assert LAUNCH_OWNED <= {param for param, _ in ARGS.values()}


def test_without_arguments_the_launch_defaults_hold():
    got, cfg = bridge_params()
    # config/sim_launch.yaml over config/sim.yaml: lockstep, as fast as possible
    assert (got["lockstep"], got["pace"], got["reality_profile"], got["seed"]) == (True, 0.0, "", 0)
    assert got["firmware_elf"].endswith("firmware/build/autocharge_base.elf")
    # the world is built from the belief's files unless told otherwise
    docks = cfg.params["/docking/docks_file"].value
    assert got["docks_file"] == docks == cfg.params["/dock_monitor/docks_file"].value
    assert os.path.samefile(got["robot_urdf"], os.path.join(ROOT, "urdf", "robot.urdf"))


def test_the_world_may_differ_from_the_belief():
    got, cfg = bridge_params("world_docks_file:=/w/docks.yaml", "world_robot_urdf:=/w/robot.urdf")
    assert got["docks_file"] == "/w/docks.yaml" == cfg.params["/dock_monitor/docks_file"].value
    assert cfg.params["/docking/docks_file"].value.endswith("config/docks.yaml")
    assert got["robot_urdf"] == "/w/robot.urdf" == cfg.params["/dock_monitor/robot_urdf"].value
    with open(os.path.join(ROOT, "urdf", "robot.urdf")) as f:
        assert cfg.params["/robot_description"].value == f.read()


REAL_WORLD = {"/docking/measurement/orientation_source": "fused",
              "/tag_detector/tilt_from_edges": True,
              "/tag_detector/max_reprojection_ratio": 0.03}


def launch_params(launch, *argv):
    return {k: p.value for k, p in load_launch(launch, *argv).params.items()}


def test_the_real_robot_and_every_profile_but_ideal_get_the_real_world_settings():
    with open(os.path.join(ROOT, "config", "real_world.yaml")) as f:
        flat = yaml.safe_load(f)
    assert {"/docking/measurement/orientation_source": flat["docking"]["measurement"]["orientation_source"],
            "/tag_detector/tilt_from_edges": flat["tag_detector"]["tilt_from_edges"],
            "/tag_detector/max_reprojection_ratio": flat["tag_detector"]["max_reprojection_ratio"]
            } == REAL_WORLD
    for params in (launch_params("robot.launch"),
                   launch_params("sim_docking.launch", "profile:=calibrated")):
        assert {k: params[k] for k in REAL_WORLD} == REAL_WORLD  # over the nodes' own YAMLs
    ideal = launch_params("sim_docking.launch")
    assert ideal["/docking/measurement/orientation_source"] == "odom"
    assert ideal["/tag_detector/tilt_from_edges"] is False
