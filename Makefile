# robograde: `make demo` and `make test` are all a fresh clone needs.
# The venv is built from the system interpreter (/usr/bin/python3 when present): a pyenv
# interpreter under /root is not executable by the jail's unprivileged uids.
SYSTEM_PYTHON := $(shell test -x /usr/bin/python3 && echo /usr/bin/python3 || command -v python3)
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed-stamp

.PHONY: install test demo bench release clean

install: $(STAMP)

$(STAMP): pyproject.toml
	test -x $(PY) || $(SYSTEM_PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --disable-pip-version-check -e '.[all]'
	$(PY) -c "from autograder.seeds import ensure_secret_file; ensure_secret_file()"
	touch $(STAMP)

test: install
	$(PY) -m pytest -q

demo: install
	$(VENV)/bin/robograde demo

bench: install
	$(PY) -m autograder.bench --write docs/benchmarks.md

clean:
	rm -rf $(VENV) demo-out
