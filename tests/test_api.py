"""The curated API: ``import liealg`` gives the documented names and ``__version__`` (issue 12); the
installed package holds every file it reads."""

import importlib
import inspect
import pkgutil
import re
from fnmatch import fnmatch
from pathlib import Path

import pytest

import liealg

numpydoc_validate = pytest.importorskip("numpydoc.validate", reason="numpydoc is in the docs extra")

PUBLIC = [name for name in liealg.__all__ if not name.startswith("__") and not inspect.ismodule(getattr(liealg, name))]
#: numpydoc checks that every user-facing name must pass: every parameter documented (PR01) and
#: described (PR07), a Returns section (RT01) with a description (RT03), no unknown parameter (PR02).
REQUIRED = {"PR01", "PR02", "PR07", "RT01", "RT03", "GL08"}


def test_version_is_the_one_pyproject_declares():
    text = (Path(__file__).resolve().parents[1] / "pyproject.toml").read_text()
    assert liealg.__version__ == re.search(r'^version = "([^"]+)"', text, re.M).group(1)


def test_every_public_name_exists():
    missing = [name for name in PUBLIC if not hasattr(liealg, name)]
    assert not missing


def test_no_public_name_is_shadowed_by_a_submodule():
    # importing liealg.X sets the attribute X of the package: a function of that name would be lost
    import importlib
    import pkgutil

    for info in pkgutil.iter_modules(liealg.__path__):
        importlib.import_module(f"liealg.{info.name}")
    for name in PUBLIC:
        assert not inspect.ismodule(getattr(liealg, name)), name


@pytest.mark.parametrize("name", PUBLIC)
def test_public_name_has_numpydoc_parameters_and_returns(name):
    obj = getattr(liealg, name)
    result = numpydoc_validate.validate(f"{obj.__module__}.{obj.__qualname__}")
    errors = [
        f"{code}: {msg}"
        for code, msg in result["errors"]
        if code in REQUIRED and not (code in ("RT01", "RT03") and isinstance(obj, type))
    ]
    assert not errors, errors


def test_every_package_is_installed_by_pyproject():
    # setuptools installs the packages listed in pyproject.toml only: a subpackage left out is
    # missing from a non-editable install (``pip install .``) while the tests pass in a checkout
    import pathlib

    tomllib = pytest.importorskip("tomllib")  # Python >= 3.11
    root = pathlib.Path(__file__).resolve().parent.parent
    listed = set(tomllib.loads((root / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"])
    found = {
        ".".join(p.parent.relative_to(root).parts)
        for top in ("liealg", "paper_checks", "verify")
        for p in (root / top).rglob("__init__.py")
    }
    assert found == listed


def test_every_file_a_module_names_is_package_data():
    """A module-level path to a file (``paper_checks.remark3.MAP_FILE``) must be inside its package and
    listed in ``[tool.setuptools.package-data]``: else the wheel installed elsewhere runs without it."""
    tomllib = pytest.importorskip("tomllib")  # Python >= 3.11
    root = Path(__file__).resolve().parent.parent
    setup = tomllib.loads((root / "pyproject.toml").read_text())["tool"]["setuptools"]
    data = setup.get("package-data", {})
    named = []
    for top in ("liealg", "paper_checks", "verify"):
        package = importlib.import_module(top)
        names = [top] + [
            m.name for m in pkgutil.walk_packages(package.__path__, top + ".") if not m.name.endswith("__main__")
        ]
        for name in names:
            for value in vars(importlib.import_module(name)).values():
                if isinstance(value, Path) and value.is_file():
                    named.append((name, value))
    # (none does today: R3-lateral's recorded map is a pointer in its evidence, not a file it reads)
    for name, path in named:
        homes = [pkg for pkg in setup["packages"] if path.absolute().is_relative_to(root.joinpath(*pkg.split(".")))]
        assert homes, f"{name} reads {path}, outside every installed package"
        home = max(homes, key=len)
        rel = path.absolute().relative_to(root.joinpath(*home.split("."))).as_posix()
        assert any(fnmatch(rel, pattern) for pattern in data.get(home, [])), (
            f"{name} reads {rel} of {home}, which [tool.setuptools.package-data] does not list"
        )
