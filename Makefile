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

# The notebooks' kernel ("python3", shown as "Python 3", as their metadata says) registered in the
# venv, so nbval and nbconvert find it; the venv's IPython config makes it ozonav.widgets.kernel,
# which reports the language_info the notebooks store (no exact Python version): JupyterLab opens
# them unchanged (not "modified", nothing autosaved).
KERNEL := $(VENV)/.ozonav-kernel
KERNEL_CONFIG := $(VENV)/etc/ipython/ipython_kernel_config.json
$(KERNEL): Makefile $(STAMP)
	$(PY) -m ipykernel install --sys-prefix --name python3 --display-name "Python 3" >/dev/null
	@mkdir -p $(dir $(KERNEL_CONFIG))
	@printf '%s\n' '{"IPKernelApp": {"kernel_class": "ozonav.widgets.kernel.Kernel"}}' > $(KERNEL_CONFIG)
	@touch $@

# The lab's terminals are login shells, and a login profile may reset PATH: they start bash with
# the user's ~/.bashrc and then the venv's activate script (the venv's own Jupyter config file,
# which no package ships and only the venv's Jupyter reads).
VENV_ABS = $(abspath $(VENV))
TERMINAL_RC := $(VENV)/ozonav-terminal.bashrc
TERMINAL_CONFIG := $(VENV)/etc/jupyter/jupyter_server_config.json
$(TERMINAL_CONFIG): Makefile $(STAMP)
	@mkdir -p $(dir $@)
	@printf '%s\n' '[ -f ~/.bashrc ] && . ~/.bashrc' '. "$(VENV_ABS)/bin/activate"' > $(TERMINAL_RC)
	@printf '{"ServerApp": {"terminado_settings": {"shell_command": ["bash", "--rcfile", "%s", "-i"]}}}\n' \
	  "$(abspath $(TERMINAL_RC))" > $@

# The venv's bin first on PATH: `!` cells find `ozonav` and the venv's python, and so do the
# terminals. As root (a container, a classroom VM) JupyterLab refuses to start without --allow-root.
# LAB_ARGS passes more options, e.g. make lab LAB_ARGS=--no-browser
LAB_ARGS ?=
lab: $(KERNEL) $(TERMINAL_CONFIG)
	PATH="$(VENV_ABS)/bin:$$PATH" VIRTUAL_ENV="$(VENV_ABS)" \
	  $(VENV)/bin/jupyter lab notebooks/ $(if $(filter 0,$(shell id -u)),--allow-root) $(LAB_ARGS)

test: lint $(KERNEL)
	$(PY) -m pytest --doctest-modules --nbval ozonav tests notebooks

lint: $(STAMP)
	$(VENV)/bin/ruff check ozonav tests bench

# Re-run every notebook in place (their stored outputs are what nbval compares against).
notebooks: $(KERNEL)
	$(VENV)/bin/jupyter nbconvert --to notebook --execute --inplace notebooks/*.ipynb
	$(PY) tests/tidy_notebooks.py notebooks/*.ipynb

bench: $(STAMP)
	$(PY) -m bench

clean:
	rm -rf $(VENV) .pytest_cache out
