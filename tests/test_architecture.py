"""The package's shape: every import (module level and inside functions) parsed from the source,
no circle among them, and each module importing only from its own layer or the layers below.

The layers, lowest first, are the folders of the package (docs/pages/architecture.md); two folders span two
layers each: `policies/` (where a policy is and its actions sit below the learning config, which
reads run records; loading a policy builds its model, so it sits above) and `learning/` (the
algorithms, the run config, checkpoints and the SB3 glue sit below the policies and the
evaluation; training, which validates with the evaluation, and distillation sit above them).
"""

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent.parent / "continuum_mj"

LAYERS = [  # (name, module prefixes), lowest first
    ("foundation", ["spec", "validation", "io", "progress", "fastmath", "gl", "ladder", "seeding", "defaults"]),
    ("kinematics", ["kinematics"]),
    ("backends", ["backends", "assets_io"]),
    ("reference", ["reference"]),
    ("robots", ["robots"]),
    ("calibration", ["calibration"]),
    ("tasks", ["tasks"]),
    ("envs", ["envs", "dm_env"]),
    ("control", ["control"]),
    ("policy files", ["policies.files", "policies.actions"]),
    ("learning config", ["learning.algorithms", "learning.config", "learning.checkpoints", "learning.sb3_vec"]),
    ("policies", ["policies"]),
    ("evaluation", ["evaluation"]),
    ("learning", ["learning"]),
    ("reports", ["reports"]),
    ("render", ["render"]),
    ("command line", ["cli", ""]),  # "": the package itself (its __init__ registers the env ids)
]

# Imports from a lower layer up to a higher one, each with its reason (at most two).
UPWARD = {
    ("continuum_mj.envs.env", "continuum_mj.render.scene"):
        "ContinuumEnv.render() draws with the renderer, imported only when a frame is asked for: it needs GL",
}


def modules() -> dict[str, Path]:
    found = {}
    for path in PACKAGE.rglob("*.py"):
        parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        found[name] = path
    return found


def imports() -> dict[str, set[str]]:
    """Each module's continuum_mj imports (resolved to modules of the package), anywhere in it."""
    known = modules()

    def resolve(name: str) -> str:
        while name not in known:
            name = name.rpartition(".")[0]
        return name

    edges = {}
    for name, path in known.items():
        found = set()
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("continuum_mj"):
                assert node.level == 0, f"{name}: relative import"
                for alias in node.names:
                    full = f"{node.module}.{alias.name}"
                    found.add(resolve(full if full in known else node.module))
            elif isinstance(node, ast.Import):
                found |= {resolve(a.name) for a in node.names if a.name.startswith("continuum_mj")}
        edges[name] = found - {name}
    return edges


def layer(module: str) -> int:
    short = module.removeprefix("continuum_mj").removeprefix(".")
    best = None
    for index, (_, prefixes) in enumerate(LAYERS):
        for prefix in prefixes:
            if short == prefix or short.startswith(prefix + ".") or (prefix == "" and short == ""):
                if best is None or len(prefix) > best[1]:
                    best = (index, len(prefix))
    assert best is not None, f"{module} is in no layer: add it to LAYERS"
    return best[0]


def test_no_import_circles():
    edges = imports()
    index, low, stack, on, circles = {}, {}, [], set(), []

    def visit(v):  # Tarjan's strongly connected components
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in edges[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                circles.append(sorted(component))

    for v in sorted(edges):
        if v not in index:
            visit(v)
    assert not circles, f"import circles: {circles}"


def test_imports_go_down_the_layers():
    upward = sorted((a, b) for a, targets in imports().items() for b in targets if layer(b) > layer(a))
    assert set(upward) == set(UPWARD), "imports from a lower layer to a higher one: " + ", ".join(
        f"{a} -> {b} ({LAYERS[layer(a)][0]} -> {LAYERS[layer(b)][0]})" for a, b in upward if (a, b) not in UPWARD)
    assert len(UPWARD) <= 2


# Every import inside a function (of any module, the package's or not), each with its reason: what
# it keeps off the import path.  Any other import goes at the top of its module.
FUNCTION_LEVEL = {
    ("continuum_mj.envs.env", "continuum_mj.render.scene"): "GL: the renderer is built when a frame is asked for",
    ("continuum_mj.fastmath", "torch"): "torch's import costs seconds; the kinematic model imports fastmath",
    ("continuum_mj.learning.algorithms", "tensorboard"): "TensorBoard logs are written only if it is installed",
    ("continuum_mj.reports.leaderboard", "ray"): "Ray's import costs over a second; only the benchmark needs it",
}


def test_every_function_level_import_is_listed_and_says_why():
    """An import inside a function hides a dependency: only the listed ones, which keep an optional
    or costly dependency (GL, torch, TensorBoard, Ray) off the import path, and each says so."""
    local = {}
    for name, path in modules().items():
        source = path.read_text()
        lines = source.splitlines()
        for function in ast.walk(ast.parse(source)):
            if isinstance(function, (ast.FunctionDef, ast.AsyncFunctionDef)):
                for node in ast.walk(function):
                    if isinstance(node, (ast.Import, ast.ImportFrom)):
                        module = node.module if isinstance(node, ast.ImportFrom) else node.names[0].name
                        local[(name, module)] = "\n".join(lines[node.lineno - 2:node.end_lineno])  # (or the line above)
    assert set(local) == set(FUNCTION_LEVEL), sorted(set(local) ^ set(FUNCTION_LEVEL))
    for key, line in local.items():
        assert "#" in line, f"{key}: the import says why it is inside a function"
    # The upward imports are among them (the GL one).
    assert set(UPWARD) <= set(FUNCTION_LEVEL)


def test_wing_packages_import_nothing():
    """A wing's __init__ only says what lives there: importing one module of a wing never runs
    the others (no hidden order between them)."""
    for wing in ("envs", "control", "policies", "learning", "evaluation", "reports", "render"):
        tree = ast.parse((PACKAGE / wing / "__init__.py").read_text())
        assert all(isinstance(node, ast.Expr) for node in tree.body), wing
