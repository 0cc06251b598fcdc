# Two entry points work on a fresh machine: `make demo` and `make test`.
PY      ?= python3
VENV    := .venv
BIN     := $(VENV)/bin
STAMP   := $(VENV)/.installed
EXT     := vscode-extension

.PHONY: setup demo test lint bench ext llvm clean

$(STAMP): pyproject.toml
	$(PY) -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip
	$(BIN)/pip install -q -e '.[dev]'
	@touch $(STAMP)

setup: $(STAMP) ext llvm

# Mitsuba's llvm_ad_rgb variant needs LLVM >= 17 (Debian's 15/16 abort in the x86 backend): install
# libllvm19 where we can (root with apt); everything falls back to scalar_rgb where we cannot.
llvm:
	@if dpkg -s libllvm19 >/dev/null 2>&1; then :; \
	elif [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then \
	  { apt-get install -y -q libllvm19 >/dev/null 2>&1 || \
	    { apt-get update -q >/dev/null 2>&1 && apt-get install -y -q libllvm19 >/dev/null 2>&1; }; } || \
	  echo "note: libllvm19 could not be installed; Mitsuba will use scalar_rgb"; \
	else echo "note: libllvm19 not installed (needs root and apt); Mitsuba will use scalar_rgb"; fi

# The extension is installed only where its package.json exists.
ext:
	@if [ -f $(EXT)/package.json ]; then cd $(EXT) && npm ci --no-audit --no-fund; fi

demo: setup
	$(BIN)/fddc check examples/thesis_demo.fdd
	$(BIN)/fddc compile examples/thesis_demo.fdd -o build/demo/thesis_demo.json
	@echo "demo: compiled IR written to build/demo/thesis_demo.json"

# pytest exits 5 when it collected no test: that is a failure here, not a pass.
test: setup
	$(BIN)/ruff check .
	@$(BIN)/pytest; rc=$$?; if [ $$rc -eq 5 ]; then echo "pytest ran no tests" >&2; exit 1; fi; exit $$rc

bench: setup
	$(BIN)/python -m benchmarks

clean:
	rm -rf $(VENV) build .pytest_cache
