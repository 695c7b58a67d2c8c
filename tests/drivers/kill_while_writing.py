"""Commit plan B over plan A once per file-system step, killed (SIGKILL) just before that step.

Usage: python kill_while_writing.py WORKDIR. Prints one JSON line per step: what the folder holds afterwards
(name -> sha256) and every hidden or .part entry left anywhere under WORKDIR. The last line is a run left to finish.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import signal
import sys
from pathlib import Path

from glidermission.resources import demo_mission
from glidermission.usecases.planning import plan, write_package
from glidermission.usecases.spec import load_mission, parse_formats, resolve

work = Path(sys.argv[1]).absolute()
old, out = work / "reference_old", work / "out"
base = load_mission(demo_mission())
a = resolve(base, {})
b = resolve(base, {("planner", "algorithm"): "astar-distance", ("output", "formats"): parse_formats("json,geojson")})
package_a, package_b = plan(a), plan(b)


def state() -> dict:
    files = {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in out.iterdir() if p.is_file()} \
        if out.is_dir() else None
    litter = sorted(str(p.relative_to(work)) for p in work.rglob("*")
                    if p.name.endswith(".part") or (p.name.startswith(".") and p.parent == work))
    return {"files": files, "litter": litter}


def run_child(kill_at: int | None) -> int:
    """Write B into `out` in a child; return how many file-system steps under WORKDIR it took."""
    read, write = os.pipe()
    pid = os.fork()
    if pid == 0:
        os.close(read)
        steps = [0]

        def hook(event: str, args: tuple) -> None:
            if event == "ctypes.dlsym" and "renameat2" in args:  # the exchange of the two folders comes next
                text = str(work)
            elif event.startswith(("os.", "shutil.", "tempfile.")) or event == "open":
                text = " ".join(os.fsdecode(x) for x in args if isinstance(x, (str, bytes, os.PathLike)))
            else:
                return
            if str(work) not in text:
                return
            if steps[0] == kill_at:
                os.kill(os.getpid(), signal.SIGKILL)
            steps[0] += 1

        sys.addaudithook(hook)
        write_package(package_b, b.output.formats, out)
        os.write(write, str(steps[0]).encode())
        os._exit(0)
    os.close(write)
    with os.fdopen(read) as pipe:
        told = pipe.read()
    os.waitpid(pid, 0)
    return int(told) if told else -1


write_package(package_a, a.output.formats, old)
(old / "notes.txt").write_text("the pilot's own notes\n")
print(json.dumps({"old": {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in old.iterdir()}}))
shutil.copytree(old, out)
total = run_child(None)
print(json.dumps({"new": state()["files"], "steps": total}))
for k in range(total):
    for left in work.glob(".*"):  # each run meets the same steps; the last one's litter is left for the sweep
        shutil.rmtree(left)
    shutil.rmtree(out)
    shutil.copytree(old, out)
    run_child(k)
    print(json.dumps({"kill_at": k, **state()}), flush=True)
finished = run_child(None)
print(json.dumps({"after": state()}))
