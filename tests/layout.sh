#!/bin/sh
# Lay out the source tree as it is installed, under $1: $1/armrank/ holds the package's own files
# (cli/toplevel: __init__.py, the public API, and __main__.py) and links to core/, cli/, tui/, reports/,
# templates/.  mypy and import-linter read it (the editable install is an import hook they cannot follow).
set -eu
repo=$(cd "$(dirname "$0")/.." && pwd)
dest="$1/armrank"
mkdir -p "$dest"
for d in core cli tui reports templates; do ln -sfn "$repo/$d" "$dest/$d"; done
for f in __init__.py __main__.py; do ln -sfn "$repo/cli/toplevel/$f" "$dest/$f"; done
