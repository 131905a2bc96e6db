# Two commands for a fresh machine (see README.md):
#   make demo   build .venv, reproduce the paper's experiments into results/
#   make test   build .venv, run lint and the whole test suite (notebooks included)
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
OUT ?= results

.PHONY: demo test lint bench clean

$(BIN)/.installed: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e ".[viz,notebooks,test]"
	touch $@

demo: $(BIN)/.installed
	VTK_DEFAULT_OPENGL_WINDOW=vtkEGLRenderWindow $(BIN)/mhv reproduce all --out $(OUT) --overwrite

lint: $(BIN)/.installed
	$(BIN)/ruff check .

test: lint
	VTK_DEFAULT_OPENGL_WINDOW=vtkEGLRenderWindow MPLBACKEND=Agg $(BIN)/python -m pytest -q

bench: $(BIN)/.installed
	$(BIN)/python -m pip install --quiet -e ".[bench]"
	$(BIN)/python -m benchmarks --film --json benchmarks/last.json

clean:
	rm -rf $(VENV) $(OUT)
