"""The package's layers import one way: core <- io <- meshing <- adapters <- features <-
gui <- api <- batch. Every module is read with ast, so imports inside functions count too:
an upward import is an error wherever it stands, and so are a cycle of imports between
modules, an import of another module's private name, and a GUI import on the App side
outside `if FreeCAD.GuiUp:`."""
import ast
import os

from conftest import REPO

PACKAGE = "freecad.airbagfold"
PACKAGE_DIR = os.path.join(REPO, *PACKAGE.split("."))
LAYERS = ["core", "io", "meshing", "adapters", "features", "gui", "api", "batch"]
# The package root's modules, by layer (a subpackage is the layer it is named after).
ROOT_MODULES = {"": "core",                 # the package's __init__: paths and the version
                "init_gui": "gui",          # the workbench, registered at GUI start-up
                "api": "api", "export": "api",
                "cli": "batch", "selftest": "batch"}
GUI_MODULES = ("FreeCADGui", "PySide", "PySide2", "PyQt5", "pivy")


def package_modules():
    """{module name: source path} of every module of the package."""
    modules = {}
    for folder, dirs, files in os.walk(PACKAGE_DIR):
        dirs[:] = [d for d in dirs if d != "__pycache__"]
        for name in files:
            if name.endswith(".py"):
                relative = os.path.relpath(os.path.join(folder, name), PACKAGE_DIR)
                parts = relative[:-3].split(os.sep)
                if parts[-1] == "__init__":
                    parts = parts[:-1]
                modules[".".join([PACKAGE] + parts)] = os.path.join(folder, name)
    return modules


MODULES = package_modules()


def layer_of(module):
    parts = module[len(PACKAGE) + 1:].split(".")
    if len(parts) == 1 and parts[0] in ROOT_MODULES:
        return ROOT_MODULES[parts[0]]
    return parts[0]


def parse(path):
    with open(path, encoding="utf-8") as source:
        return ast.parse(source.read(), path)


def imported_modules(module, path):
    """(package module, line, import statement) for every import of a package module in
    the file, at any depth."""
    is_package = os.path.basename(path) == "__init__.py"
    here = module.split(".") if is_package else module.split(".")[:-1]
    found = []
    for node in ast.walk(parse(path)):
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                base = ".".join(here[:len(here) - node.level + 1] + ([base] if base else []))
            # `from x import y`: y is a module of its own, or a name in module x
            targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in MODULES else base
                       for a in node.names]
        else:
            continue
        for target in dict.fromkeys(targets):
            if target == PACKAGE or target.startswith(PACKAGE + "."):
                found.append((target, node.lineno, ast.unparse(node)))
    return sorted(found, key=lambda item: item[1])


def gui_imports_outside_guiup(path):
    """Imports of FreeCADGui, Qt, pivy or the gui package that are not inside an
    `if FreeCAD.GuiUp:` block."""
    tree = parse(path)
    guarded = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and "GuiUp" in ast.unparse(node.test):
            guarded.update(id(n) for stmt in node.body for n in ast.walk(stmt))
    bad = []
    for node in ast.walk(tree):
        if isinstance(node, (ast.Import, ast.ImportFrom)) and id(node) not in guarded:
            names = ([a.name for a in node.names] if isinstance(node, ast.Import)
                     else [node.module or ""] + [a.name for a in node.names])
            if any(n.split(".")[0] in GUI_MODULES or n.split(".")[-1] == "gui"
                   or ".gui." in f".{n}." for n in names):
                bad.append((node.lineno, f"{path}:{node.lineno}: {ast.unparse(node)}"))
    return [line for _, line in sorted(bad)]


def test_every_module_has_a_layer():
    assert [m for m in MODULES if layer_of(m) not in LAYERS] == []


def test_no_module_imports_from_a_higher_layer():
    upward = []
    for module, path in MODULES.items():
        rank = LAYERS.index(layer_of(module))
        for target, line, statement in imported_modules(module, path):
            if LAYERS.index(layer_of(target)) > rank:
                upward.append(f"{module} ({layer_of(module)}) line {line}: {statement}")
    assert upward == []


def test_no_import_cycles():
    graph = {m: {t for t, _, _ in imported_modules(m, p) if t != m and t in MODULES}
             for m, p in MODULES.items()}
    cycles, state = [], {}

    def visit(module, trail):
        state[module] = "open"
        for target in sorted(graph[module]):
            if state.get(target) == "open":
                cycles.append(" -> ".join(trail[trail.index(target):] + [target]))
            elif target not in state:
                visit(target, trail + [target])
        state[module] = "done"

    for module in sorted(graph):
        if module not in state:
            visit(module, [module])
    assert cycles == []


def test_no_module_imports_another_modules_private_names():
    private = []
    for module, path in MODULES.items():
        for node in ast.walk(parse(path)):
            if isinstance(node, ast.ImportFrom) and (node.level or (node.module or "")
                                                     .startswith(PACKAGE)):
                names = [a.name for a in node.names if a.name.startswith("_")
                         and not a.name.startswith("__")]
                if names:
                    private.append(f"{module} line {node.lineno}: {ast.unparse(node)}")
    assert private == []


def module_aliases(module, path):
    """{name: package module} of the names a file binds to package modules (`from . import
    x`, `import ... as x`)."""
    is_package = os.path.basename(path) == "__init__.py"
    here = module.split(".") if is_package else module.split(".")[:-1]
    aliases = {}
    for node in ast.walk(parse(path)):
        if isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                base = ".".join(here[:len(here) - node.level + 1] + ([base] if base else []))
            for a in node.names:
                if f"{base}.{a.name}" in MODULES:
                    aliases[a.asname or a.name] = f"{base}.{a.name}"
        elif isinstance(node, ast.Import):
            for a in node.names:
                if a.asname and a.name in MODULES:
                    aliases[a.asname] = a.name
    return aliases


def test_no_module_reads_another_modules_private_names():
    """`other._name` is as private as `from other import _name`."""
    private = []
    for module, path in MODULES.items():
        aliases = module_aliases(module, path)
        for node in ast.walk(parse(path)):
            if (isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name)
                    and node.value.id in aliases and aliases[node.value.id] != module
                    and node.attr.startswith("_") and not node.attr.startswith("__")):
                private.append(f"{module} line {node.lineno}: {ast.unparse(node)}")
    assert private == []


def test_app_side_imports_the_gui_only_under_guiup():
    app_side = [p for m, p in MODULES.items() if layer_of(m) != "gui"]
    assert [line for path in app_side for line in gui_imports_outside_guiup(path)] == []


def test_the_checks_see_upward_and_function_level_imports(tmp_path):
    # the parser itself: a function-level relative import and a from-import of a module
    path = tmp_path / "probe.py"
    path.write_text("def f():\n    from ..gui import view_providers\n"
                    "from .. import api\nif FreeCAD.GuiUp:\n    import FreeCADGui\n"
                    "import FreeCADGui\n")
    found = imported_modules(f"{PACKAGE}.features.probe", str(path))
    assert [(t, line) for t, line, _ in found] == [(f"{PACKAGE}.gui.view_providers", 2),
                                                    (f"{PACKAGE}.api", 3)]
    assert [line.rsplit(":", 2)[1] for line in gui_imports_outside_guiup(str(path))] == \
        ["2", "6"]
