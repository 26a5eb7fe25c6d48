"""The tree keeps its shape (docs/ARCHITECTURE.md): layers import only from below, no
function over 80 lines, no module over 500 lines, no module named like a test, no two modules
with one name."""
import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1] / "robustqual"
MODULES = sorted(ROOT.rglob("*.py"))

# what each part of the package may import (besides itself); docs/ARCHITECTURE.md
_BELOW = {
    "models": set(), "numerics": set(), "config": set(), "plots": set(), "data": set(),
    "sim": {"models"},
    "studies": {"models", "sim", "numerics", "config"},
    "uq": {"numerics"},
    "runs": set(),
    "evidence": {"models", "sim", "numerics", "studies", "config"},
    "flighttest": {"models", "sim", "numerics", "studies", "uq", "evidence", "config",
                   "runs"},
}
_BELOW["report"] = _BELOW["flighttest"] | {"flighttest"}
_BELOW["campaign"] = _BELOW["flighttest"] | {"flighttest", "config"}
_BELOW["jobs"] = _BELOW["campaign"] | {"campaign", "report", "plots"}
_BELOW["cli"] = _BELOW["jobs"] | {"jobs", "bench", "api"}
_BELOW["bench"] = {"models", "sim", "studies", "runs"}
_BELOW["api"] = _BELOW["jobs"] | {"jobs"}
_BELOW["__init__"] = {"models", "sim"}
_BELOW["__main__"] = {"cli"}                  # ``python -m robustqual``: the command line
# no exceptions to the 80-line rule
LONG_EXCEPTIONS: set = set()
#: modules allowed over 500 lines, each with the reason (``{path under robustqual/: why}``);
#: none: a module that grows past it is split
LONG_MODULE_EXCEPTIONS: dict = {}


def _part(path: Path) -> str:
    rel = path.relative_to(ROOT)
    return rel.parts[0].removesuffix(".py") if len(rel.parts) > 1 or rel.name != \
        "__init__.py" else "__init__"


def _imported_parts(path: Path, text: str | None = None):
    """The parts of robustqual that module ``path`` (its source ``text``) imports."""
    pkg = list(path.relative_to(ROOT.parent).with_suffix("").parts)[:-1]   # its package
    for node in ast.walk(ast.parse(path.read_text() if text is None else text)):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = pkg[:len(pkg) - node.level + 1]
                mod = base + (node.module.split(".") if node.module else [])
            else:
                mod = node.module.split(".")
            names = [mod + [a.name] for a in node.names]     # a name may be a sub-package
        elif isinstance(node, ast.Import):
            names = [a.name.split(".") for a in node.names]
        else:
            continue
        for m in names:
            if m[0] != "robustqual":
                continue
            sub = len(m) > 1 and ((ROOT / m[1]).is_dir() or (ROOT / f"{m[1]}.py").is_file())
            yield m[1] if sub else "__init__"


@pytest.mark.parametrize("path", MODULES, ids=[str(p.relative_to(ROOT)) for p in MODULES])
def test_imports_only_from_lower_layers(path):
    part = _part(path)
    # the top-level package (its __version__) is importable from anywhere
    bad = {p for p in _imported_parts(path)
           if p not in (part, "__init__") and p not in _BELOW[part]}
    assert not bad, f"{path.relative_to(ROOT)} ({part}) imports {sorted(bad)}"


def test_the_import_rule_sees_every_spelling():
    """``from robustqual import flighttest`` is an import of flighttest, as the relative
    and dotted spellings are; ``__version__`` is the top-level package's."""
    here = ROOT / "uq" / "degenerate.py"
    for line in ("from robustqual import flighttest", "from .. import flighttest",
                 "from ..flighttest import spec", "import robustqual.flighttest.spec",
                 "from robustqual.flighttest.spec import RunSpec"):
        assert list(_imported_parts(here, line)) == ["flighttest"], line
    assert list(_imported_parts(here, "from robustqual import __version__")) == ["__init__"]
    assert list(_imported_parts(here, "from . import sampling")) == ["uq"]


def test_no_function_over_80_lines():
    long = []
    for path in MODULES:
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                n = node.end_lineno - node.lineno + 1
                key = (str(path.relative_to(ROOT)), node.name)
                if n > 80 and key not in LONG_EXCEPTIONS:
                    long.append(f"{key[0]}:{node.lineno} {node.name} ({n} lines)")
    assert not long


def test_no_module_over_500_lines():
    long = {}
    for path in MODULES:
        n = len(path.read_text().splitlines())
        key = str(path.relative_to(ROOT))
        if n > 500 and key not in LONG_MODULE_EXCEPTIONS:
            long[key] = n
    assert not long, f"modules over 500 lines (split them): {long}"
    # an exception names a module that is still long
    assert all((ROOT / k).is_file() and len((ROOT / k).read_text().splitlines()) > 500
               for k in LONG_MODULE_EXCEPTIONS)


def test_module_names():
    names = [p.name for p in MODULES if p.name != "__init__.py"]
    assert not [n for n in names if n.startswith("test_") or n.endswith("_test.py")]
    assert len(names) == len(set(names)), sorted(n for n in names if names.count(n) > 1)
