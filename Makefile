# Two entry points work on a fresh machine: `make demo` and `make test`.
PY      ?= python3
VENV    := .venv
BIN     := $(VENV)/bin
STAMP   := $(VENV)/.installed
EXT     := vscode-extension

.PHONY: setup demo test fuzz lint bench ext ext-test e2e llvm bytecode clean

# The editable install also compiles the C extensions (setup.py: the render kernel and the parser's
# token loop), so a changed C source reinstalls.
NATIVE_C := $(wildcard fdd_engine/render/*.c fdd_engine/render/*.h fdd_engine/shapes/*.c fdd_lang/native/*.c)
$(STAMP): pyproject.toml setup.py $(NATIVE_C)
	$(PY) -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip
	$(BIN)/pip install -q -e '.[dev]'
	@touch $(STAMP)

setup: $(STAMP) ext llvm bytecode

# An editable install leaves our modules without bytecode, and where PYTHONDONTWRITEBYTECODE is set
# (as on our CI machines) every process, film workers included, compiles them again (~0.13 s each).
# A stale file is harmless: Python sees the newer source and compiles it in memory.
bytecode: $(STAMP)
	@$(BIN)/python -m compileall -q fdd_lang fdd_engine lsp benchmarks >/dev/null

# Mitsuba's llvm_ad_rgb variant needs LLVM >= 17 (Debian's 15/16 abort in the x86 backend): install
# libllvm19 where we can (root with apt); everything falls back to scalar_rgb where we cannot.
llvm:
	@if dpkg -s libllvm19 >/dev/null 2>&1; then :; \
	elif [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then \
	  { apt-get install -y -q libllvm19 >/dev/null 2>&1 || \
	    { apt-get update -q >/dev/null 2>&1 && apt-get install -y -q libllvm19 >/dev/null 2>&1; }; } || \
	  echo "note: libllvm19 could not be installed; Mitsuba will use scalar_rgb"; \
	else echo "note: libllvm19 not installed (needs root and apt); Mitsuba will use scalar_rgb"; fi

# The extension is installed only where its package.json exists: npm ci (once per package-lock.json),
# then the .vsix (build/fdd.vsix, bundled by esbuild, packaged by @vscode/vsce).
EXT_STAMP := $(EXT)/node_modules/.ci-stamp
VSIX    := build/fdd.vsix
$(EXT_STAMP): $(EXT)/package-lock.json
	cd $(EXT) && npm ci --no-audit --no-fund
	@touch $@
ext:
	@if [ -f $(EXT)/package.json ]; then $(MAKE) --no-print-directory $(EXT_STAMP) && cd $(EXT) && npm run -s package; \
	else echo "note: $(EXT)/package.json not found; the editor extension is not installed"; fi

# The extension's own tests: type check, grammar cases (and the grammar generated from fdd_lang's
# tables is up to date), unit tests with Node's test runner.
ext-test: $(STAMP) ext
	cd $(EXT) && PYTHON=$(abspath $(BIN))/python npm test --silent

# End to end in a real VS Code (code-server + Chromium, docs in vscode-extension/test/e2e/run.mjs).
# e2e-tools.sh installs Chromium and the build packages (apt, as root), Node 24 and code-server into
# E2E_TOOLS, or fails. Every check runs against the real server (lsp/fdd_lsp); E2E_DOUBLE can name
# checks to run against the test double test/fixtures/fake_fdd_lsp.py (docs/lsp.md's shapes) instead.
# The tools (~800 MB: Node 24, code-server) live in the user's cache folder, so a fresh clone on a
# machine that ran the tests once does not fetch them again (e2e-tools.sh checks each piece's stamp).
E2E_TOOLS  ?= $(or $(XDG_CACHE_HOME),$(HOME)/.cache)/fdd/e2e-tools
E2E_REAL   ?= language,diagnostics,hover,completion,preview,commands,film,crosscheck,reload
# the track view, editor mode, director, player and CS tree in a session of their own (a fresh window)
E2E_VIEWS  ?= language,trackview,editor,director,player,cstree,viewreload
E2E_DOUBLE ?=
e2e: $(STAMP) ext
	bash $(EXT)/scripts/e2e-tools.sh $(E2E_TOOLS)
	cd $(EXT) && FDD_E2E_TOOLS=$(abspath $(E2E_TOOLS)) node test/e2e/run.mjs --server real --checks $(E2E_REAL)
	cd $(EXT) && FDD_E2E_TOOLS=$(abspath $(E2E_TOOLS)) node test/e2e/run.mjs --server real --checks $(E2E_VIEWS)
	@if [ -n "$(E2E_DOUBLE)" ]; then cd $(EXT) && FDD_E2E_TOOLS=$(abspath $(E2E_TOOLS)) \
	  node test/e2e/run.mjs --server double --checks $(E2E_DOUBLE); fi
	cd $(EXT) && FDD_E2E_TOOLS=$(abspath $(E2E_TOOLS)) node test/e2e/run.mjs --server missing --checks missing

DEMO := examples/thesis_demo.fdd
DEMO_OUT := build/demo

# The main job on the bundled example (the thesis's figure 3.7, unchanged): check it, render a
# short Phong film with a GIF preview and a contact sheet, and say where they are.
demo: setup
	$(BIN)/fddc check $(DEMO)
	rm -rf $(DEMO_OUT)
	$(BIN)/fddc render $(DEMO) --frames 0:10:40 --size 240x180 --spp 2 -o $(DEMO_OUT)/frames/%04d.png \
	  --preview $(DEMO_OUT)/preview.gif --contact-sheet $(DEMO_OUT)/contact.png --no-progress
	@echo "demo: 40 frames in $(DEMO_OUT)/frames/, preview $(DEMO_OUT)/preview.gif, contact sheet $(DEMO_OUT)/contact.png"

# pytest exits 5 when it collected no test: that is a failure here, not a pass.
test: setup
	$(BIN)/ruff check .
	@$(BIN)/pytest; rc=$$?; if [ $$rc -eq 5 ]; then echo "pytest ran no tests" >&2; exit 1; fi; exit $$rc
	$(MAKE) --no-print-directory ext-test e2e

# The long fuzz run (docs/robustness.md): 1500 hypothesis inputs per source, random seeds; `make test`
# runs 30 of each, derandomized.
fuzz: setup
	FDD_FUZZ_EXAMPLES=1500 $(BIN)/pytest tests/test_robust_fuzz.py -q -p no:cacheprovider

bench: setup
	$(BIN)/python -m benchmarks

clean:
	rm -rf $(VENV) build .pytest_cache
	find . -name __pycache__ -not -path './$(VENV)/*' -prune -exec rm -rf {} +
