"""The import graph keeps the rules of docs/architecture.md.

Every ``import`` in every module of ``wai_font/`` and ``cli/`` counts, at the top of a file or inside a
function: a lazy import still ties the two modules together. The graph is read from the source with
:mod:`ast`, so the test runs in a fraction of a second and needs none of the heavy dependencies.
"""

from __future__ import annotations

import ast
from functools import cache
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
PACKAGES = {"wai_font": REPO / "wai_font", "wai_font_cli": REPO / "cli"}
HEAVY = ("torch", "diffusers", "transformers", "kornia", "accelerate", "safetensors.torch")
"""What the compile half never imports: ``pip install wai-font`` has none of it."""

LAYERS = (
    ("wai_font_cli", "wai_font.__main__"),
    ("wai_font.build", "wai_font.batch", "wai_font.ufo2ft", "wai_font.fontforge_plugin", "wai_font.testing",
     "wai_font.review"),
    ("wai_font.pipeline",),
    ("wai_font.store", "wai_font.evaluate", "wai_font.proof"),
    ("wai_font.optimize",),
    ("wai_font.guidance", "wai_font.losses", "wai_font.augment"),
    ("wai_font.render",),
    ("wai_font.geometry",),
    ("wai_font.fontio", "wai_font.model_source"),
    ("wai_font.errors", "wai_font.extras", "wai_font.files", "wai_font"),
)
"""Top to bottom: a module imports from its own layer or the layers below it, never from one above."""

FORMATS = ("wai_font.fontio.binary", "wai_font.fontio.ufo", "wai_font.fontio.designspace", "wai_font.fontio.glyphsapp")
"""fontio's formats, bottom to top: a format may use the core and the formats before it."""

COMPILE_HALF = ("wai_font_cli.add", "wai_font_cli.inspect", "wai_font_cli.choose", "wai_font_cli.remove",
                "wai_font_cli.edit_options", "wai_font_cli.review", "wai_font.review", "wai_font.ufo2ft", "wai_font.fontforge_plugin", "wai_font.fontio",
                "wai_font.proof")
"""``wai-font add``, ``inspect``, ``choose``, ``remove``, ``review``, the ufo2ft plugins and the FontForge plugin: fontTools
only, no torch."""


def module_name(package: str, path: Path) -> str:
    parts = [package, *path.relative_to(PACKAGES[package]).with_suffix("").parts]
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


@cache
def modules() -> dict[str, Path]:
    return {module_name(package, path): path for package, root in PACKAGES.items()
            for path in sorted(root.rglob("*.py"))}


@cache
def imports() -> dict[str, tuple[tuple[str, str | None], ...]]:
    """Per module, every (module imported, name taken from it or None) anywhere in its file."""
    found = {}
    for name, path in modules().items():
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        edges = []
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import):
                edges += [(alias.name, None) for alias in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    anchor = package.split(".")[:len(package.split(".")) - (node.level - 1)]
                    base = ".".join(anchor + ([node.module] if node.module else []))
                for alias in node.names:
                    # `from package import module` names the module itself.
                    edges.append((f"{base}.{alias.name}", None) if f"{base}.{alias.name}" in modules()
                                 else (base, alias.name))
        found[name] = tuple(edges)
    return found


def own_edges() -> dict[str, set[str]]:
    """Module -> the project's modules it imports (the nearest enclosing module of a dotted name)."""
    known = modules()
    graph: dict[str, set[str]] = {}
    for name, edges in imports().items():
        targets = set()
        for target, _ in edges:
            while target and target not in known:
                target = target.rpartition(".")[0]
            if target and target != name:
                targets.add(target)
        graph[name] = targets
    return graph


def layer_of(name: str) -> int:
    ranked = [(len(prefix), index) for index, layer in enumerate(LAYERS) for prefix in layer
              if name == prefix or name.startswith(prefix + ".")]
    assert ranked, f"{name} is in no layer of LAYERS: place it (and in docs/architecture.md)"
    return max(ranked)[1]


def under(name: str, *prefixes: str) -> bool:
    return any(name == p or name.startswith(p + ".") for p in prefixes)


def test_the_graph_is_read():
    graph = own_edges()
    assert len(graph) > 60
    assert "wai_font.pipeline.finish" in graph["wai_font.build"]
    assert any(under(m, "wai_font.pipeline") for m in graph["wai_font.batch.jobs"])


def test_no_circle_between_modules():
    graph = own_edges()
    state: dict[str, int] = {}
    circles = []

    def visit(node: str, path: list[str]) -> None:
        state[node] = 1
        for target in sorted(graph.get(node, ())):
            if state.get(target) == 1:
                circles.append(" -> ".join(path[path.index(target):] + [target]))
            elif target not in state:
                visit(target, path + [target])
        state[node] = 2

    for node in sorted(graph):
        if node not in state:
            visit(node, [node])
    assert not circles, "import circles:\n" + "\n".join(circles)


def test_no_private_name_taken_from_another_module():
    taken = [f"{name} takes {target}.{imported}" for name, edges in imports().items() for target, imported in edges
             if imported and imported.startswith("_") and not imported.startswith("__") and target != name
             and under(target, *PACKAGES)]
    assert not taken, "\n".join(taken)


def test_every_module_imports_only_its_layer_or_below():
    graph = own_edges()
    up = [f"{name} (layer {layer_of(name)}) imports {target} (layer {layer_of(target)})"
          for name, targets in graph.items() for target in targets
          if layer_of(target) < layer_of(name) and not (under(name, "wai_font") and target == "wai_font")]
    assert not up, "\n".join(up)


@pytest.mark.parametrize("importer, forbidden", [
    (("wai_font.build", "wai_font.pipeline"), ("wai_font.batch",)),
    (("wai_font.batch",), ("wai_font.build", "wai_font.optimize", "wai_font.guidance", "wai_font.augment")),
    (("wai_font.fontio", "wai_font.proof"), ("wai_font.build", "wai_font.pipeline", "wai_font.batch", "wai_font.store",
                                             "wai_font.optimize", "wai_font.guidance", "wai_font.geometry")),
    (("wai_font.store",), ("wai_font.pipeline", "wai_font.build", "wai_font.batch", "wai_font.optimize")),
])
def test_forbidden_imports(importer, forbidden):
    graph = own_edges()
    broken = [f"{name} imports {target}" for name, targets in graph.items() if under(name, *importer)
              for target in targets if under(target, *forbidden)]
    assert not broken, "\n".join(broken)


def test_fontio_core_imports_no_format_and_formats_only_those_below():
    graph = own_edges()
    broken = []
    for name, targets in graph.items():
        if not under(name, "wai_font.fontio") or name == "wai_font.fontio":
            continue
        mine = next((i for i, f in enumerate(FORMATS) if under(name, f)), None)
        for target in targets:
            theirs = next((i for i, f in enumerate(FORMATS) if under(target, f)), None)
            if target == "wai_font.fontio":
                broken.append(f"{name} imports the facade wai_font.fontio (it imports every format)")
            elif theirs is not None and (mine is None or theirs > mine):
                broken.append(f"{name} imports {target}")
    assert not broken, "\n".join(broken)


def test_the_compile_half_never_reaches_torch():
    graph = own_edges()

    def reached(start: str) -> set[str]:
        seen, todo = set(), [start]
        while todo:
            node = todo.pop()
            if node not in seen:
                seen.add(node)
                todo += graph.get(node, ())
        return seen

    heavy = [f"{start} reaches {module}, which imports {target}"
             for start in modules() if under(start, *COMPILE_HALF)
             for module in sorted(reached(start)) for target, _ in imports()[module] if under(target, *HEAVY)]
    assert not heavy, "\n".join(sorted(set(heavy)))
