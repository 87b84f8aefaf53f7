# robograde: `make demo` and `make test` are all a fresh clone needs.
# The venv is built from the system interpreter (/usr/bin/python3 when present): a pyenv
# interpreter under /root is not executable by the jail's unprivileged uids.
SYSTEM_PYTHON := $(shell test -x /usr/bin/python3 && echo /usr/bin/python3 || command -v python3)
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed-stamp
# Exact versions with hashes (requirements/, made by `make lock`): dev.txt is everything the
# project's own work needs; the Docker image takes grading.txt, Gradescope and students student.txt.
LOCK := requirements/dev.txt
PIP := $(PY) -m pip install --quiet --disable-pip-version-check
# `make lock` regenerates every lock from pyproject.toml with uv (pinned here, installed in the venv).
UV_VERSION := 0.13.15
# rfc3987-syntax (and lark, its parser) comes in only with jsonschema's format-nongpl extra
# (jupyter-events asks for it), for IRI formats nothing here validates; jsonschema imports it
# when present, which builds its grammar's parsers and makes every nbformat import ~1.7 s
# slower (each nbgrader command, `robograde nbgrader`). The lock leaves both out, so the
# install takes the lock as it is (--no-deps): it is complete, uv resolved it.
LOCK_FLAGS := --universal --generate-hashes --python-version 3.10 --quiet \
	--no-emit-package rfc3987-syntax --no-emit-package lark
# The isolation tests and the hostile-submission suite: what `make hostile` runs in each mode.
SANDBOX_TESTS := tests/test_jail.py tests/test_hostile.py tests/test_worker.py tests/test_forkserver.py

.PHONY: install deps lock test-all test-slow system-packages sandbox-tests hostile hostile-no-landlock doctor test demo bench bench-check release clean browser

install: system-packages $(STAMP)

# The jail's system parts, bubblewrap (namespaces) and libseccomp (the seccomp filter): as
# root with apt (CI, Gradescope, the Docker image), install what is missing; otherwise say
# so and carry on (`robograde check` on a student's machine needs neither).
system-packages:
	@missing=""; command -v bwrap >/dev/null 2>&1 || missing="bubblewrap"; \
	{ ldconfig -p || /sbin/ldconfig -p; } 2>/dev/null | grep -q 'libseccomp\.so\.2' || missing="$$missing libseccomp2"; \
	if [ -z "$$missing" ]; then exit 0; fi; \
	if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then \
		apt-get install -y --no-install-recommends $$missing >/dev/null 2>&1 || \
		{ apt-get update >/dev/null && apt-get install -y --no-install-recommends $$missing; }; \
	else echo "make: not installed: $$missing (the jail needs them: see robograde doctor)"; fi

$(STAMP): pyproject.toml $(LOCK)
	$(MAKE) deps LOCK=$(LOCK)
	$(PIP) --no-deps -e .
	$(PY) -c "from autograder.grade.seeds import ensure_secret_file; ensure_secret_file()"
	touch $(STAMP)

# The venv and the locked dependencies alone (the Docker image installs them before the source).
deps:
	test -x $(PY) || $(SYSTEM_PYTHON) -m venv $(VENV)
	$(PIP) --require-hashes --no-deps -r $(LOCK)

lock:
	test -x $(PY) || $(SYSTEM_PYTHON) -m venv $(VENV)
	$(PIP) uv==$(UV_VERSION)
	$(PY) -m uv pip compile pyproject.toml --all-extras $(LOCK_FLAGS) -o requirements/dev.txt
	$(PY) -m uv pip compile pyproject.toml --extra cluster -c requirements/dev.txt $(LOCK_FLAGS) -o requirements/grading.txt
	$(PY) -m uv pip compile pyproject.toml -c requirements/dev.txt $(LOCK_FLAGS) -o requirements/student.txt
	$(PY) -m autograder.release.environment requirements/student.txt . > environment.yml

# On every core (pytest-xdist); a file whose tests share a module-scoped fixture, or a fixed
# resource, names an xdist_group, and loadgroup keeps each group on one worker.
# `make test` leaves out what is marked slow: most of the verdict matrix and of the hidden-case
# re-rolls (a sample of each runs), and checks that a cheaper test makes too (a third install of
# the package, a second forced regrade); `make test-slow` is the rest, `make test-all` both: CI.
test: install browser
	$(PY) -m pytest -q -n auto --dist loadgroup -m "not slow"

test-slow: install
	$(PY) -m pytest -q -n auto --dist loadgroup -m slow

test-all: test test-slow

# Headless Chromium for tests/test_browser.py: Debian's package (root, as on CI). Elsewhere the
# browser tests skip, except under CI, where a missing browser fails them.
browser:
	@command -v chromium >/dev/null || (apt-get update -qq && DEBIAN_FRONTEND=noninteractive \
		apt-get install -y -qq chromium >/dev/null) || echo "make browser: cannot install chromium"

# In the mode $ROBOGRADE_SANDBOX picks (auto: jail where bubblewrap works).
sandbox-tests: install
	$(PY) -m pytest -q $(SANDBOX_TESTS)

# Every mode, whatever auto would pick here: with namespaces (jail), without (basic), and basic
# on a kernel without Landlock, where file permissions alone keep workers out.
hostile:
	ROBOGRADE_SANDBOX=jail $(MAKE) sandbox-tests
	ROBOGRADE_SANDBOX=basic $(MAKE) sandbox-tests
	$(MAKE) hostile-no-landlock

# As on Gradescope and older kernels: tools/no-landlock makes the Landlock syscalls fail with
# ENOSYS for everything it starts.
hostile-no-landlock:
	ROBOGRADE_SANDBOX=basic $(SYSTEM_PYTHON) tools/no-landlock $(MAKE) sandbox-tests

doctor: install
	$(VENV)/bin/robograde doctor

demo: install
	$(VENV)/bin/robograde demo

# Every lab graded four ways on the same code (robograde grade, nbgrader autograde, Gradescope's
# run_autograder, robograde check): writes docs/benchmarks.md whole, in under 20 minutes here.
bench: install
	$(PY) -m bench.bench --write docs/benchmarks.md

# robograde check alone (issue 23's 3 s and first row in 1 s): every lab's reference and examples,
# wall, first row and CPU, written to docs/check-latency.md; run it on an idle machine.
bench-check: install
	$(PY) -m bench.bench --only check --rounds 3 --write docs/check-latency.md

clean:
	rm -rf $(VENV) demo-out
