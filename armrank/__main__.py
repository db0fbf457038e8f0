"""``python -m armrank``: the same entry point as the ``armrank`` command.

``armrank/`` is the package's own folder: this file and the public API (``__init__.py``), with links to the
top-level folders that hold its subpackages, so that a tool reading the tree resolves ``armrank.*``.
"""

from armrank.cli.main import main

if __name__ == "__main__":
    main()
