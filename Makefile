# The two commands of the README: `make lab` (set up, open the course) and `make test`.
PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.ozonav-installed

.PHONY: lab test lint bench notebooks clean

$(STAMP): pyproject.toml
	@test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[test]'
	@touch $(STAMP)

# As root (a container, a classroom VM) JupyterLab refuses to start without --allow-root.
lab: $(STAMP)
	$(VENV)/bin/jupyter lab notebooks/ $(if $(filter 0,$(shell id -u)),--allow-root)

test: lint
	$(PY) -m pytest --doctest-modules --nbval ozonav tests notebooks

lint: $(STAMP)
	$(VENV)/bin/ruff check ozonav tests bench

# Re-run every notebook in place (their stored outputs are what nbval compares against).
notebooks: $(STAMP)
	$(VENV)/bin/jupyter nbconvert --to notebook --execute --inplace notebooks/*.ipynb

bench: $(STAMP)
	$(PY) -m bench

clean:
	rm -rf $(VENV) .pytest_cache out
