"""All outputs of a run appear together or not at all."""

from __future__ import annotations

import os

import pytest

from glidermission.files import write_all


def test_a_failing_writer_leaves_no_file_and_no_folder(tmp_path):
    out = tmp_path / "out"

    def boom(path):
        path.write_text("half")
        raise RuntimeError("disk full")

    with pytest.raises(RuntimeError):
        write_all(out, [("a.json", lambda p: p.write_text("{}")), ("b.bin", boom)])
    assert not out.exists()


def test_an_existing_folder_keeps_its_other_files(tmp_path):
    (tmp_path / "keep.txt").write_text("mine")
    with pytest.raises(RuntimeError):
        write_all(tmp_path, [("a.json", lambda p: (_ for _ in ()).throw(RuntimeError("x")))])
    assert sorted(p.name for p in tmp_path.iterdir()) == ["keep.txt"]
    written = write_all(tmp_path, [("a.json", lambda p: p.write_text("{}"))])
    assert written == [tmp_path / "a.json"] and (tmp_path / "a.json").read_text() == "{}"
    mask = os.umask(0)
    os.umask(mask)
    assert (tmp_path / "a.json").stat().st_mode & 0o777 == 0o666 & ~mask  # as a plain open() makes it


def test_a_kill_at_any_step_leaves_the_old_set_or_the_new_set(tmp_path):
    """SIGKILL before each file-system step of a re-plan; the folder is always one whole set, never a mix."""
    import json
    import subprocess
    import sys
    from pathlib import Path

    driver = Path(__file__).parent / "drivers" / "kill_while_writing.py"
    ran = subprocess.run([sys.executable, str(driver), str(tmp_path)], capture_output=True, text=True, timeout=300)
    assert ran.returncode == 0, ran.stderr
    lines = [json.loads(line) for line in ran.stdout.splitlines()]
    old, new, kills, after = lines[0]["old"], lines[1]["new"], lines[2:-1], lines[-1]["after"]
    assert {"mission.waypoints", "mission.plan", "plan.rrd"} <= set(old) and "notes.txt" in old
    assert set(new) == {"plan.json", "grid.nc", "plan.geojson", "notes.txt"}  # stale mission files are gone
    assert new["notes.txt"] == old["notes.txt"]  # what the pilot put there stays
    assert len(kills) == lines[1]["steps"] >= 10
    seen = [("old" if k["files"] == old else "new" if k["files"] == new else "mixed") for k in kills]
    assert "mixed" not in seen and "old" in seen and "new" in seen
    assert seen == sorted(seen, key=lambda s: s == "new")  # old until the one exchange, new after it
    assert not [p for k in kills for p in k["litter"] if p.endswith(".part")]
    assert all(len(k["litter"]) <= 1 for k in kills)  # at most the hidden staging folder of the killed run
    assert after == {"files": new, "litter": []}  # the next run sweeps it


def test_files_a_user_writes_into_the_folder_while_a_plan_runs_stay(tmp_path):
    """The demo planned into out/ while another program writes a file there every few milliseconds, before,
    during and after the commit: every one of its files is still there, and the plan is complete."""
    import json
    import subprocess
    import sys
    import threading
    import time

    out = tmp_path / "out"
    out.mkdir()
    written, stop = [], threading.Event()

    def user() -> None:
        while not stop.is_set():
            name = out / f"notes-{len(written)}.txt"
            try:
                name.write_text("mine")
                written.append(name.name)
            except FileNotFoundError:  # the instant the folder is swapped: try again
                pass
            time.sleep(0.003)

    thread = threading.Thread(target=user)
    thread.start()
    try:
        ran = subprocess.run([sys.executable, "-m", "glidermission", "plan", "--out", str(out), "--formats",
                              "json,geojson,waypoints,plan"], capture_output=True, text=True, timeout=300)
    finally:
        time.sleep(0.05)
        stop.set()
        thread.join()
    assert ran.returncode == 0, ran.stderr
    missing = [name for name in written if not (out / name).exists()]
    assert len(written) > 20 and not missing, missing
    assert json.loads((out / "plan.json").read_text())["feasible"]
