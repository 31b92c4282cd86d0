"""catkin_lint -W2 (every warning and notice) finds nothing in the package."""
import os
import subprocess

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def test_catkin_lint_is_clean():
    # the checkout's folder may be named other than the package (a clone, a worktree)
    proc = subprocess.run(["catkin_lint", "-W2", "--strict", "--ignore", "package_path_name",
                           ROOT], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, timeout=120)
    out = proc.stdout.decode()
    assert proc.returncode == 0, out
    assert "found 0 problems" in out, out
