# armrank — every install step lives here; `make report` and `make test` work on a fresh machine.
PY     ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed-stamp
PYTEST := PYTHONSAFEPATH=1 TEXTUAL_THEME= NO_COLOR= $(BIN)/python -m pytest

.PHONY: venv docs test test-slow test-all test-textual-range browser report tui bench lint golden clean

$(STAMP): pyproject.toml
	$(PY) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -q -e '.[tui,pdf,test]'
	touch $(STAMP)

venv: $(STAMP)

test: $(STAMP)
	$(PYTEST) -q -n auto  # one worker per core (pytest-xdist); test-slow stays on one: its tmux and timing tests

test-slow: $(STAMP) browser
	$(BIN)/python -m pip install -q -e '.[tui,pdf,test,pin,urdf-examples,browser,mjcf,notebook,docs,drake]'  # Pinocchio, MuJoCo and Drake (oracles) and a packaged Panda URDF
	command -v tmux >/dev/null || { command -v apt-get >/dev/null && apt-get install -y -q tmux >/dev/null; } || echo "no tmux: the tests in a real terminal skip"
	$(PYTEST) -q -m 'slow or oracle' || [ $$? -eq 5 ]  # 5: nothing collected
	$(MAKE) docs
	$(MAKE) test-textual-range

# the tui extra allows a range of Textual releases; the test extra pins the one the SVG snapshots are of.  The TUI
# tests but the snapshots (and the slow ones, and tmux) run on the lowest release the range allows and on the
# highest: each is `pip install --target build/textual-lowest|highest` of that Textual with the dependencies pip
# resolves for it, put before the dev venv's site-packages (PYTHONPATH; the subprocess tests inherit it), so the
# code under test imports exactly that Textual.  Both run at once; their logs stay in build/textual-*.log.
TEXTUAL_REQ = $(shell $(BIN)/python -c "import tomllib; print(next(r for r in tomllib.load(open('pyproject.toml', 'rb'))['project']['optional-dependencies']['tui'] if r.startswith('textual')))")
test-textual-range: $(STAMP)
	@req='$(TEXTUAL_REQ)'; low=$$(echo "$$req" | sed -n 's/^textual *>= *\([0-9][0-9.]*\).*/\1/p'); \
	[ -n "$$low" ] || { echo "the tui extra's $$req names no lowest release (textual>=X,...)"; exit 1; }; \
	one() { d=build/textual-$$1; rm -rf $$d; mkdir -p build; \
	  $(BIN)/python -m pip install -q --target $$d "$$2" >$$d.log 2>&1 \
	  && PYTHONPATH=$(CURDIR)/$$d $(PYTEST) -q -p no:cacheprovider -p no:textual-snapshot -m 'not snapshot and not slow' \
	       --ignore=tests/tui/test_tmux.py tests/tui >>$$d.log 2>&1; rc=$$?; \
	  v=$$(PYTHONPATH=$(CURDIR)/$$d $(BIN)/python -c 'import importlib.metadata as m; print(m.version("textual"))' 2>/dev/null); \
	  echo "textual $${v:-?} ($$1, $$2): $$(tail -n 1 $$d.log)"; return $$rc; }; \
	one lowest "textual==$$low" & a=$$!; one highest "$$req" & b=$$!; \
	wait $$a; ra=$$?; wait $$b; rb=$$?; \
	[ $$ra -eq 0 ] && [ $$rb -eq 0 ] || { echo "failed: see build/textual-lowest.log, build/textual-highest.log"; exit 1; }

# the browser test (tests/test_browser.py): Debian's Chromium and Playwright, which drives it; Playwright's own
# browser builds are never downloaded (the test launches /usr/bin/chromium). Without apt-get as root, the test skips.
CHROMIUM := /usr/bin/chromium
browser: $(STAMP)
	@if [ -x $(CHROMIUM) ]; then :; \
	elif ! command -v apt-get >/dev/null || [ "$$(id -u)" != 0 ]; then echo "no $(CHROMIUM) and no apt-get as root: the browser tests skip"; \
	else apt-get install -y -q chromium >/dev/null 2>&1 || { apt-get update -q >/dev/null && apt-get install -y -q chromium >/dev/null; } \
	  || echo "apt-get could not install chromium: the browser tests skip"; fi
	$(BIN)/python -m pip install -q -e '.[browser]'

# the manual (docs/*.md) and the API reference from the docstrings (mkdocstrings) as a site in build/site; --strict:
# a warning (a broken reference, a page left out of the nav) fails the build.  About 5 s once installed.
docs: $(STAMP)
	$(BIN)/python -c 'import mkdocs, material, mkdocstrings_handlers.python' 2>/dev/null || $(BIN)/python -m pip install -q -e '.[docs]'
	@start=$$(date +%s); NO_MKDOCS_2_WARNING=1 PYTHONPATH=$(CURDIR) $(BIN)/mkdocs build --strict --quiet \
	  && echo "make docs: build/site in $$(( $$(date +%s) - start )) s"

test-all: $(STAMP)
	$(PYTEST) -q -m ''

# ruff's rules and mypy's files are in pyproject.toml; import-linter checks the layers and that no cycle returns
lint: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/mypy
	PYTHONPATH=. $(BIN)/lint-imports  # armrank/ (links to the folders) is the tree as installed

report: $(STAMP)
	mkdir -p out
	$(BIN)/armrank report scara two-link -o out/paper.json -o out/paper.html -o out/paper.md -o out/paper.tex -o out/paper.pdf

# the golden reports in tests/golden/ change only through this target (review the diff, then commit)
golden: $(STAMP)
	PYTHONSAFEPATH=1 $(BIN)/python tests/golden/make_golden.py tests/golden

tui: $(STAMP)
	$(BIN)/armrank

bench: $(STAMP)
	$(BIN)/python -m pip install -q -e '.[tui,pdf,test,pin]'  # Pinocchio: a peer of the benchmark only
	PYTHONSAFEPATH=1 $(BIN)/python bench/run.py

clean:
	rm -rf $(VENV) out build *.egg-info
