"""A long run says what it is doing also into a pipe or a log; a quick one prints its results alone."""

from __future__ import annotations

import os
import subprocess
import sys

PIPE_RUN = """
import sys, time
from glidermission import stages
stages.LONG_S = float(sys.argv[1])
stages.EVERY_S = float(sys.argv[4])
stages.stage("reading the environment")
time.sleep(float(sys.argv[2]))
stages.stage("planning")
stages.end_stages()
time.sleep(float(sys.argv[3]))  # a late timer would print here
print("done")
"""


def _run(long_s: float, first_s: float, after_s: float, every_s: float = 60.0) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", PIPE_RUN, str(long_s), str(first_s), str(after_s), str(every_s)],
                          capture_output=True, text=True, timeout=120, env=dict(os.environ, PYTHONWARNINGS="ignore"))


def test_a_stage_that_lasts_is_said_into_a_pipe_and_every_stage_after_it():
    ran = _run(0.2, 3.0, 0.0)
    assert ran.returncode == 0 and ran.stdout == "done\n"
    assert ran.stderr.splitlines() == ["… reading the environment (0 s so far)", "… planning"], ran.stderr


def test_a_stage_that_goes_on_is_said_again_every_so_often_and_never_after_the_run():
    ran = _run(0.5, 3.0, 1.5, every_s=0.5)
    said = ran.stderr.splitlines()
    assert ran.returncode == 0 and said[-1] == "… planning", ran.stderr
    beats = [line for line in said[:-1] if line.startswith("… reading the environment (")]
    assert len(beats) == len(said) - 1 >= 3, ran.stderr  # at 0.5, 1.0, 1.5 … s of its 3 s
    so_far = [float(line.split("(")[1].split()[0]) for line in beats]
    assert so_far == sorted(so_far) and so_far[-1] > so_far[0]


def test_a_quick_run_prints_no_stage_into_a_pipe():
    ran = _run(60.0, 0.0, 0.5)
    assert ran.returncode == 0 and ran.stdout == "done\n" and ran.stderr == "", ran.stderr


def test_a_real_plan_into_a_pipe_says_its_stages_once_it_is_long(tmp_path):
    """The demo plan with its grid built afresh (a second or more) and a stage counted long after 0.05 s: after
    that first stage every later one shows too, between its results, and the results are as before."""
    run = ("import sys, runpy; from glidermission import stages; stages.LONG_S = 0.05; "
           "sys.argv = ['glidermission', 'plan', '--out', sys.argv[1], '--formats', 'json']; "
           "runpy.run_module('glidermission', run_name='__main__')")
    ran = subprocess.run([sys.executable, "-c", run, str(tmp_path / "out")], capture_output=True, text=True,
                         timeout=300, env=dict(os.environ, GLIDERMISSION_CACHE="off", PYTHONWARNINGS="ignore"))
    assert ran.returncode == 0 and (tmp_path / "out" / "plan.json").exists(), ran.stderr
    said = ran.stderr.splitlines()
    assert said[0] == "… reading the environment (0 s so far)", ran.stderr
    assert any(line.startswith("… planning on ") for line in said) and said[-1].startswith("… writing plan.json")
    assert "travel time" in ran.stdout and "Traceback" not in ran.stderr
