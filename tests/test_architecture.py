"""The package's import rules, checked on the source with ``ast`` (every import statement, also
those inside functions; none is executed):

* the layer order of docs/architecture.md ("Layer order"): a module imports its own layer and
  lower ones, never a higher one;
* no module imports another module's private (``_name``) names; a package-private module
  (``viz/_draw.py``) may be imported by the modules of its own package only;
* only ``parkmind.viz`` imports matplotlib.

``if TYPE_CHECKING:`` imports are checked like any other (none is exempt).
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "src" / "parkmind"
DOC = ROOT / "docs" / "architecture.md"


def module_name(path: Path) -> str:
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def parse_layers(text: str) -> list[tuple[str, ...]]:
    """The numbered list under ``## Layer order``: per line the backticked module prefixes before
    the dash (``parkmind.`` is implied), lowest layer first."""
    section = text.split("## Layer order", 1)[1].split("\n## ", 1)[0]
    layers = []
    for line in section.splitlines():
        m = re.match(r"\s*(\d+)\.\s+(.*?)\s+—", line)
        if m:
            assert int(m.group(1)) == len(layers) + 1, f"layer numbers out of order at {line!r}"
            names = tuple("parkmind." + n for n in re.findall(r"`([a-z_.]+)`", m.group(2)))
            assert names, f"no module prefix in {line!r}"
            layers.append(names)
    return layers


LAYERS = parse_layers(DOC.read_text(encoding="utf-8"))
MODULES = {module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}
TOP = {"parkmind", "parkmind.__main__"}  # the root package (version, re-exports) and the entry point


def layer_of(module: str) -> int | None:
    """Index in LAYERS of the longest prefix that ``module`` falls under."""
    best, index = -1, None
    for i, prefixes in enumerate(LAYERS):
        for prefix in prefixes:
            if (module == prefix or module.startswith(prefix + ".")) and len(prefix) > best:
                best, index = len(prefix), i
    return index


def imports(path: Path, module: str):
    """``(line, imported module, imported names)`` of every parkmind import in ``path`` (the
    source of ``module``); ``from parkmind.x import y`` yields module ``parkmind.x.y`` when that
    is a module, else ``parkmind.x`` with the name ``y``."""
    tree = ast.parse(path.read_text(encoding="utf-8"), str(path))
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.split(".")[0] == "parkmind":
                    yield node.lineno, alias.name, ()
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:  # relative import
                anchor = package.split(".")
                anchor = anchor[: len(anchor) - node.level + 1]
                base = ".".join(anchor + ([base] if base else []))
            if base.split(".")[0] != "parkmind":
                continue
            for alias in node.names:
                sub = f"{base}.{alias.name}"
                yield node.lineno, (sub if sub in MODULES else base), (() if sub in MODULES else (alias.name,))


def layer_violations(modules: dict[str, Path]) -> list[str]:
    """One line per import of a higher layer in ``modules`` (name -> source file)."""
    bad = []
    for module, path in modules.items():
        if module in TOP:
            continue
        own = layer_of(module)
        if own is None:
            continue  # reported by test_the_layer_order_is_stated_and_covers_every_module
        for line, target, _ in imports(path, module):
            if target in TOP:
                continue  # `from parkmind import __version__`
            other = layer_of(target)
            if other is not None and other > own:
                bad.append(f"{path.name}:{line}: {module} (layer {own + 1}) imports {target} (layer {other + 1})")
    return bad


def test_the_layer_order_is_stated_and_covers_every_module():
    assert len(LAYERS) >= 10, "docs/architecture.md must list the layers under '## Layer order'"
    uncovered = [m for m in MODULES if m not in TOP and layer_of(m) is None]
    assert not uncovered, f"modules in no layer of docs/architecture.md: {uncovered}"
    for prefixes in LAYERS:
        for prefix in prefixes:
            assert any(m == prefix or m.startswith(prefix + ".") for m in MODULES), f"{prefix} names no module"


def test_no_lower_layer_imports_a_higher_one():
    bad = layer_violations(MODULES)
    assert not bad, "a lower layer imports a higher one (docs/architecture.md, Layer order):\n" + "\n".join(bad)


def test_the_layer_check_can_fail(tmp_path):
    """A scene module that imports planning (even inside a function) is reported."""
    pose = tmp_path / "pose.py"
    pose.write_text("def f():\n    from parkmind.planning import make_planner\n", encoding="utf-8")
    bad = layer_violations({"parkmind.scene.pose": pose})
    assert len(bad) == 1 and "parkmind.scene.pose (layer" in bad[0] and "imports parkmind.planning" in bad[0]


def private_violations(modules: dict[str, Path]) -> list[str]:
    """One line per use of another module's private name in ``modules`` (name -> source file)."""
    bad = []
    for module, path in modules.items():
        for line, target, names in imports(path, module):
            private_module = any(part.startswith("_") and not part.startswith("__") for part in target.split("."))
            if private_module and target.rpartition(".")[0] != module.rpartition(".")[0]:
                bad.append(f"{path.name}:{line}: {module} imports the private module {target}")
            for name in names:
                if name.startswith("_") and not name.startswith("__"):
                    bad.append(f"{path.name}:{line}: {module} imports the private name {name} of {target}")
        tree = ast.parse(path.read_text(encoding="utf-8"))
        aliases = {a.asname or a.name.split(".")[0] for n in ast.walk(tree) if isinstance(n, (ast.Import, ast.ImportFrom))
                   for a in n.names if ((n.module or "") if isinstance(n, ast.ImportFrom) else a.name).startswith("parkmind")}
        for node in ast.walk(tree):
            if (isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) and node.value.id in aliases
                    and node.attr.startswith("_") and not node.attr.startswith("__")):
                bad.append(f"{path.name}:{node.lineno}: {module} uses {node.value.id}.{node.attr}")
    return bad


def test_no_module_imports_private_names_of_another():
    bad = private_violations(MODULES)
    assert not bad, "private names used across modules:\n" + "\n".join(bad)


def test_the_private_name_check_can_fail(tmp_path):
    joint = tmp_path / "joint.py"
    joint.write_text("from parkmind.ocp.segment import _solve\nfrom parkmind.ocp import segment\n"
                     "segment._bucket(1, ())\nfrom parkmind.viz import _draw\n", encoding="utf-8")
    bad = private_violations({"parkmind.ocp.joint": joint})
    assert len(bad) == 3, bad
    assert "private name _solve" in bad[0] and "segment._bucket" in bad[2] and "private module parkmind.viz._draw" in bad[1]


def test_only_viz_imports_matplotlib():
    bad = []
    for module, path in MODULES.items():
        if module == "parkmind.viz" or module.startswith("parkmind.viz."):
            continue
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            names = ([a.name for a in node.names] if isinstance(node, ast.Import)
                     else [node.module or ""] if isinstance(node, ast.ImportFrom) else [])
            if any(n.split(".")[0] == "matplotlib" for n in names):
                bad.append(f"{path.relative_to(ROOT)}:{node.lineno}")
    assert not bad, "matplotlib imported outside parkmind.viz: " + ", ".join(bad)
