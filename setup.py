"""Packages are found, not listed: each top-level folder is one subpackage of the ``armrank`` namespace.

pyproject.toml holds everything else; setuptools cannot map several source folders into one
namespace *and* discover their subpackages from pyproject alone, so that one step lives here.

Every folder under a root is a package (``find_namespace_packages``), so a folder of modules
without an ``__init__.py`` still reaches the wheel, and a data folder such as ``core/examples``
is a declared package whose files pyproject's package-data selects.
"""

from setuptools import find_namespace_packages, setup

ROOTS = {"armrank.core": "core", "armrank.cli": "cli", "armrank.tui": "tui", "armrank.reports": "reports",
         "armrank.templates": "templates"}

NOT_PACKAGES = ["__pycache__", "*.__pycache__"]


def packages_under(name: str, folder: str) -> list[str]:
    """``name`` and one ``name.sub`` per folder below ``folder``."""
    return [name, *(f"{name}.{sub}" for sub in find_namespace_packages(folder, exclude=NOT_PACKAGES))]


packages = [pkg for name, folder in ROOTS.items() for pkg in packages_under(name, folder)]

# armrank/ holds ``armrank`` itself: __init__.py, the public API (lazy: the console script starts through it), and
# __main__.py (``python -m armrank``); its links to the top-level folders are for tools that read the tree (mypy,
# import-linter, pyright), not for the wheel: each subpackage comes from its own folder (ROOTS)
setup(packages=["armrank", *packages], package_dir={"armrank": "armrank", **ROOTS})
