"""``__version__`` lives in its own module and nothing inside the package imports the
package root, so that ``import orchard.cli`` stays light (Ctrl-C handled from the start)."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "orchard"


def test_no_module_imports_the_package_root() -> None:
    offenders = []
    for path in sorted(PACKAGE.rglob("*.py")):
        if path == PACKAGE / "__init__.py":
            continue
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom) and node.module == "orchard" and node.level == 0:
                offenders.append(f"{path.relative_to(PACKAGE)}:{node.lineno}")
            if isinstance(node, ast.Import) and any(a.name == "orchard" for a in node.names):
                offenders.append(f"{path.relative_to(PACKAGE)}:{node.lineno}")
    assert offenders == []


def test_importing_the_cli_loads_no_numeric_library() -> None:
    code = (
        "import sys, orchard.cli\n"
        "heavy = sorted(m for m in sys.modules if m.split('.')[0] in "
        "{'numpy', 'scipy', 'trimesh', 'fcl', 'ompl', 'matplotlib'})\n"
        "print(heavy)\n"
    )
    proc = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        cwd=PACKAGE.parent,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "[]"


def test_public_names_still_resolve() -> None:
    import orchard

    for name in orchard.__all__:
        assert getattr(orchard, name) is not None, name


def test_plan_and_validate_import_their_native_libraries_with_ctrl_c_held() -> None:
    """The module ``orchard.cli`` imports for a command while it holds Ctrl-C back must
    bring in the command's native libraries: a Ctrl-C inside their import could abort
    the process (a C++ ``terminate``) or end in a traceback instead of one line. The
    ``orchard.validate`` package loads its names on first use, so ``validate`` names
    the checker itself."""
    code = (
        "import importlib, sys\n"
        "from orchard.cli import _COMMAND_MODULES\n"
        "importlib.import_module(_COMMAND_MODULES[sys.argv[1]])\n"
        "print(sorted(m for m in ('fcl', 'numba', 'orchard.validate.checker', "
        "'orchard.plan.pipeline') if m in sys.modules))\n"
    )
    seen = {}
    for command in ("plan", "validate"):
        proc = subprocess.run(
            [sys.executable, "-c", code, command],
            capture_output=True,
            text=True,
            cwd=PACKAGE.parent,
            timeout=120,
        )
        assert proc.returncode == 0, proc.stderr
        seen[command] = proc.stdout.strip()
    assert "'fcl', 'numba'" in seen["plan"] and "orchard.plan.pipeline" in seen["plan"]
    assert "'fcl', 'numba'" in seen["validate"]
    assert "orchard.validate.checker" in seen["validate"]
