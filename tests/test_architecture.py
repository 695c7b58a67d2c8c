"""The stages import one way only (README, "Architecture"), read from the source with ast, imports inside
functions included."""

from __future__ import annotations

import ast
from pathlib import Path

import glidermission

PACKAGE = Path(glidermission.__file__).parent
# ocean → plan → travel → {export, sim} → {record, link} → vehicle → use cases → experiment → cli; core is below
# them all. link is the ground station and the protocol; vehicle the simulated glider that speaks it.
RANK = {"core": 0, "ocean": 1, "plan": 2, "travel": 3, "export": 4, "sim": 4, "record": 5, "link": 5, "vehicle": 6,
        "usecases": 7, "experiment": 8, "cli": 9}
CORE = {"__init__", "ahead_of_time", "errors", "files", "interrupts", "kernel_cache", "resources", "stages", "timing"}


def module_name(path: Path) -> str:
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def stage(module: str) -> str:
    parts = module.split(".")
    if len(parts) == 1 or parts[1] in CORE:
        return "core"
    return "cli" if parts[1] == "__main__" else parts[1]


def imports(path: Path, name: str | None = None) -> set[str]:
    """Every glidermission module this file (module `name`) imports, anywhere in it."""
    name = name or module_name(path)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names if a.name.split(".")[0] == "glidermission"}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if target.split(".")[0] != "glidermission":
                continue
            for alias in node.names:  # `from . import x` may name a module
                candidate = f"{target}.{alias.name}"
                found.add(candidate if candidate in MODULES else target)
    return found


MODULES = {module_name(p) for p in PACKAGE.rglob("*.py")}


def test_every_stage_is_known():
    assert {stage(m) for m in MODULES} <= set(RANK)


def backward(path: Path, source: str) -> list[str]:
    wrong = []
    for target in imports(path, source):
        a, b = stage(source), stage(target)
        if RANK[b] > RANK[a] or (RANK[b] == RANK[a] and a != b):
            wrong.append(f"{source} ({a}) imports {target} ({b})")
    return wrong


def test_no_module_imports_a_later_stage_or_a_sibling():
    wrong = [line for path in PACKAGE.rglob("*.py") for line in backward(path, module_name(path))]
    assert not wrong, "\n".join(sorted(wrong))


def test_there_are_no_import_cycles():
    graph = {module_name(p): {t for t in imports(p) if t in MODULES} for p in PACKAGE.rglob("*.py")}
    state: dict[str, int] = {}
    cycles = []

    def visit(node: str, trail: list[str]) -> None:
        state[node] = 1
        for nxt in sorted(graph[node]):
            if nxt == node:
                continue
            if state.get(nxt) == 1:
                cycles.append(" → ".join(trail[trail.index(nxt):] + [nxt]))
            elif nxt not in state:
                visit(nxt, trail + [nxt])
        state[node] = 2

    for module in sorted(graph):
        if module not in state:
            visit(module, [module])
    assert not cycles, "\n".join(cycles)


def test_the_checker_sees_backward_imports_inside_functions(tmp_path):
    probe = tmp_path / "probe.py"
    probe.write_text("import numpy\nfrom .gridmap import GridMap\n\n\ndef f():\n    from ..travel import Mission\n"
                     "    import glidermission.sim.run\n")
    assert sorted(backward(probe, "glidermission.ocean.probe")) == [
        "glidermission.ocean.probe (ocean) imports glidermission.sim.run (sim)",
        "glidermission.ocean.probe (ocean) imports glidermission.travel (travel)"]


def test_every_public_top_level_name_says_why_it_is_there():
    missing = []
    for path in sorted(PACKAGE.rglob("*.py")):
        for node in ast.parse(path.read_text(encoding="utf-8")).body:
            public = not node.name.startswith("_") if hasattr(node, "name") else False
            if public and isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)) \
                    and not ast.get_docstring(node):
                missing.append(f"{module_name(path)}.{node.name}")
    assert not missing, missing


CODECS = {"usecases/sim_json.py", "usecases/ensemble_json.py", "experiment/results_json.py"}  # one per JSON file


def _named_key(node: ast.AST) -> bool:
    return isinstance(node, ast.Constant) and isinstance(node.value, str)


def string_key_reads(path: Path) -> int:
    """x["key"] and x.get("key") in a module: how much of it reads results by name instead of by attribute."""
    count = 0
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        subscript = isinstance(node, ast.Subscript) and isinstance(node.ctx, ast.Load) and _named_key(node.slice)
        get = isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute) and node.func.attr == "get" \
            and bool(node.args) and _named_key(node.args[0])
        count += subscript or get
    return count


def test_results_are_read_by_attribute_outside_the_codecs_and_file_formats():
    reads = {}
    for path in PACKAGE.rglob("*.py"):
        rel = path.relative_to(PACKAGE).as_posix()
        if rel.split("/")[0] in ("export", "ocean") or rel in CODECS:
            continue
        if n := string_key_reads(path):
            reads[rel] = n
    assert sum(reads.values()) <= 20, reads


def test_the_key_counter_counts(tmp_path):
    sample = tmp_path / "m.py"
    sample.write_text('a = doc["x"]\nb = doc.get("y")\nc = doc[0]\ndoc["z"] = 1\n')
    assert string_key_reads(sample) == 2


def test_the_command_line_only_presents():
    """cli/ is options, one use-case call and a presenter per command: small, with no long command function."""
    cli = sorted((PACKAGE / "cli").glob("*.py"))
    assert sum(len(p.read_text(encoding="utf-8").splitlines()) for p in cli) <= 350
    long = [f"{p.name}:{node.name} ({node.end_lineno - node.lineno + 1} lines)"
            for p in cli for node in ast.walk(ast.parse(p.read_text(encoding="utf-8")))
            if isinstance(node, ast.FunctionDef) and node.end_lineno - node.lineno + 1 > 40]
    assert not long, long


def test_no_module_is_over_300_lines():
    long = {p.relative_to(PACKAGE).as_posix(): n for p in PACKAGE.rglob("*.py")
            if (n := len(p.read_text(encoding="utf-8").splitlines())) > 300}
    assert not long, long


def test_no_test_file_imports_another():
    """Helpers two test files share live in their own modules (conftest, forecasts, linkkit, …): importing a test
    file from another would run its module-level set-up there too, and tie their fixtures together."""
    here = Path(__file__).parent
    offenders = []
    for path in sorted(here.glob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else \
                [node.module or ""] if isinstance(node, ast.ImportFrom) else []
            offenders += [f"{path.name}: {name}" for name in names if name.split(".")[0].startswith("test_")]
    assert not offenders, offenders
