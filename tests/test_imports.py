"""The package's import graph: no cycles, and no module imports a layer above its own.

The layers are those of docs/architecture.md ("Layers"); every import is read,
at module level or inside a function, so a lazy import cannot hide a cycle.
"""

import ast
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "mhvlib"

LAYERS = {
    0: ("errors", "_checks", "transforms", "meshing", "naming", "_kernels", "_arrays"),
    1: ("skeleton",),
    2: ("skinning", "video", "ik", "interest", "resample", "queries", "bridges"),
    3: ("segmentation", "io", "physical", "parts"),
    4: ("mhv",),
    5: ("contact", "templates", "phases"),
    6: ("editing.track", "editing.position", "editing.posture", "editing.motion",
        "editing.surface", "editing.clearance", "editing.hold"),
    7: ("editing.scene",),
    8: ("editing.result",),
    9: ("editing.stages",),
    10: ("editing.pipeline", "editing"),
    11: ("metrics", "verdict", "plan", "baseline", "editing.group"),
    12: ("viz",),
    13: ("cli", "cli_groups"),
}


def _layer(module: str) -> int:
    """The layer of ``mhvlib.<module>``: its own entry, or its package's (``io.bvh`` -> ``io``)."""
    name = module.removeprefix("mhvlib.")
    while True:
        for layer, names in LAYERS.items():
            if name in names:
                return layer
        if "." not in name:
            raise AssertionError(f"mhvlib.{module} has no layer in docs/architecture.md")
        name = name.rsplit(".", 1)[0]


def _modules() -> dict[str, Path]:
    out = {}
    for path in PACKAGE.rglob("*.py"):
        parts = list(path.relative_to(ROOT).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = path
    return out


def _imports(path: Path, modules: dict[str, Path]) -> set[str]:
    """The package's modules that ``path`` imports (``from a import b`` counts a module a.b)."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names = [node.module] + [f"{node.module}.{a.name}" for a in node.names]
        elif isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        else:
            continue
        found |= {n for n in names if n in modules and n != "mhvlib"}
    return found


GRAPH = {m: _imports(p, _modules()) for m, p in _modules().items()}


def _is_package(module: str) -> bool:
    return _modules()[module].name == "__init__.py"


def test_every_module_has_a_layer():
    for module in GRAPH:
        if module != "mhvlib":
            _layer(module)


@pytest.mark.parametrize("module", sorted(m for m in GRAPH if m != "mhvlib"))
def test_no_module_imports_a_layer_above_its_own(module):
    own = _layer(module)
    above = sorted(d for d in GRAPH[module] if _layer(d) > own
                   and not (_is_package(module) and d.startswith(module + ".")))
    assert not above, f"{module} (layer {own}) imports {above}"


def test_there_is_no_import_cycle():
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(m: str) -> None:
        state[m] = 1
        stack.append(m)
        for d in sorted(GRAPH[m]):
            if _is_package(d) and m.startswith(d + "."):
                continue  # a module of a package may be re-exported by it
            if state.get(d) == 1:
                cycle = stack[stack.index(d):] + [d]
                raise AssertionError("import cycle: " + " -> ".join(cycle))
            if d not in state:
                visit(d)
        stack.pop()
        state[m] = 2

    for m in sorted(GRAPH):
        if m not in state:
            visit(m)


def test_the_core_imports_neither_data_synth_nor_the_views():
    for module, path in _modules().items():
        if module in ("mhvlib.cli", "mhvlib.cli_groups") or module.startswith("mhvlib.viz"):
            continue
        text = path.read_text()
        for lib in ("data_synth", "pyvista", "matplotlib", "ipywidgets"):
            assert f"import {lib}" not in text and f"from {lib}" not in text, (module, lib)


def test_the_pipeline_imports_alone_and_is_small():
    subprocess.run([sys.executable, "-c", "import mhvlib.editing.pipeline"], check=True)
    n = len((PACKAGE / "editing" / "pipeline.py").read_text().splitlines())
    assert n < 350, f"pipeline.py has {n} lines"


def test_no_dataclass_has_paired_a_b_fields():
    paired = []
    for path in [*PACKAGE.rglob("*.py"), *(ROOT / "data_synth").rglob("*.py")]:
        for node in ast.walk(ast.parse(path.read_text())):
            if not isinstance(node, ast.ClassDef):
                continue
            if not any("dataclass" in ast.unparse(d) for d in node.decorator_list):
                continue
            fields = {s.target.id for s in node.body
                      if isinstance(s, ast.AnnAssign) and isinstance(s.target, ast.Name)}
            paired += [f"{path.name}:{node.name}.{f}" for f in fields
                       if f.endswith("_a") and f[:-2] + "_b" in fields]
    assert not paired, paired
