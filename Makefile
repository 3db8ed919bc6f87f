# `make demo` and `make test` set themselves up on a fresh Debian machine.
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
export MUJOCO_GL ?= osmesa
export PYOPENGL_PLATFORM ?= osmesa

.PHONY: demo test setup sysdeps bytecode lint typecheck clean

$(STAMP): pyproject.toml
	@$(MAKE) --no-print-directory sysdeps
	test -x $(BIN)/python || $(PY) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -q -e '.[dev]'
	touch $(STAMP)

setup: $(STAMP) bytecode

# The editable install has no bytecode, and this machine's environment sets
# PYTHONDONTWRITEBYTECODE: without this every process (each benchmark worker too) would
# compile the package from source. Only changed files are recompiled.
bytecode: $(STAMP)
	$(BIN)/python -m compileall -q src

sysdeps:
	@./scripts/sysdeps.sh

demo: $(STAMP) bytecode
	$(BIN)/goalie demo

lint: $(STAMP)
	$(BIN)/ruff check src tests scripts
	$(BIN)/ruff format --check src tests scripts

typecheck: $(STAMP)
	$(BIN)/mypy

test: $(STAMP) bytecode lint typecheck
	$(BIN)/python -m pytest

clean:
	rm -rf $(VENV) .mypy_cache .pytest_cache .ruff_cache
