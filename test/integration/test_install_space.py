"""`catkin_make install` into a temporary prefix gives a working package: nodes, launch files,
config, URDF, rviz, msg, action and the firmware's sources are installed, and
`roslaunch autocharge sim_docking.launch` runs from the install space alone (a short headless
docking whose monitor writes its result), in an environment that knows nothing of this
checkout or of its development workspace."""
import glob
import json
import os
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
TIME_LIMIT = 3.0   # [s] sim time of the launched run
SCRIPTS = sorted(os.path.basename(p) for p in glob.glob(os.path.join(ROOT, "scripts", "*")))
SHARED = ["package.xml", "launch/sim_docking.launch", "launch/replay.launch",
          "launch/robot.launch", "launch/includes/sim.launch.xml", "config/sim.yaml",
          "config/docking.yaml", "urdf/robot.urdf", "urdf/station.urdf", "urdf/meshes/tag.obj",
          "rviz/docking.rviz", "msg/DistanceAngle.msg", "action/Dock.action", "srv/Teleport.srv",
          "firmware/Makefile", "firmware/autocharge_base/autocharge_base.ino",
          "firmware/lib/ros_lib/ros.h", "firmware/sim/base_bench.c"]


def clean_env(home):
    """No ROS workspace, no checkout: Debian's ROS (in /usr) and the venv's Python only."""
    return {"PATH": os.path.dirname(sys.executable) + ":/usr/bin:/bin", "HOME": home,
            "LANG": "C.UTF-8", "ROS_HOME": os.path.join(home, "ros")}


def run(cmd, env, cwd=None, timeout=600):
    proc = subprocess.run(["bash", "-c", cmd], env=env, cwd=cwd, stdout=subprocess.PIPE,
                          stderr=subprocess.STDOUT, timeout=timeout)
    out = proc.stdout.decode()
    assert proc.returncode == 0, "%s\n%s" % (cmd, out[-4000:])
    return out


@pytest.fixture(scope="module")
def install(tmp_path_factory):
    top = tmp_path_factory.mktemp("install")
    ws, prefix = top / "ws", top / "install"
    (ws / "src").mkdir(parents=True)
    os.symlink(ROOT, str(ws / "src" / "autocharge"))
    env = clean_env(str(top))
    run("catkin_make install -DCMAKE_INSTALL_PREFIX=%s -DPYTHON_EXECUTABLE=%s "
        "-DCATKIN_ENABLE_TESTING=OFF" % (prefix, sys.executable), env, cwd=str(ws))
    return top, prefix, env


def test_everything_is_installed(install):
    _, prefix, _ = install
    share, lib = prefix / "share" / "autocharge", prefix / "lib" / "autocharge"
    missing = [f for f in SHARED if not (share / f).is_file()]
    missing += ["lib/autocharge/" + s for s in SCRIPTS if not os.access(str(lib / s), os.X_OK)]
    assert not missing
    assert not (share / "firmware" / "build").exists()  # sources, not this checkout's build
    assert glob.glob(str(prefix / "lib" / "python3*" / "*-packages" / "autocharge" / "msg"))


def test_sim_docking_runs_from_the_install_space(install):
    top, prefix, env = install
    out, result = top / "run", top / "run" / "result.json"
    out.mkdir()
    setup = "source %s/setup.bash" % prefix
    # the package is the installed one, and the checkout is nowhere on the paths
    where = run(setup + " && rospack find autocharge && echo $ROS_PACKAGE_PATH:$PYTHONPATH",
                env).split()
    assert where[0] == str(prefix / "share" / "autocharge")
    assert ROOT not in where[1]
    # run_demo (installed) starts its own master and sim_docking.launch, headless
    run("%s && rosrun autocharge run_demo --out %s --start-x -1.0 --start-y 0.1 "
        "--start-yaw 0.0 time_limit:=%g; test -s %s" % (setup, out, TIME_LIMIT, result),
        env, timeout=300)
    with open(str(result)) as f:
        r = json.load(f)
    assert r["result"] in ("time_limit", "charged", "docked_not_charging"), r
    assert r["time"] == pytest.approx(TIME_LIMIT, abs=0.5)
    assert os.path.getsize(str(out / "sim_docking.bag")) > 0
    log = (out / "roslaunch.log").read_text()
    assert str(prefix / "share" / "autocharge" / "launch" / "sim_docking.launch") in log
