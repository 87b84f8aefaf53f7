"""The Dockerfile, without a Docker engine: it parses as Docker reads it, installs only through
the project's own `make install`, copies no host venv or secret, and the docs show `docker run`."""
import json
import re
import shlex
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
INSTRUCTIONS = {"FROM", "RUN", "CMD", "LABEL", "EXPOSE", "ENV", "ADD", "COPY", "ENTRYPOINT", "VOLUME", "USER",
                "WORKDIR", "ARG", "ONBUILD", "STOPSIGNAL", "HEALTHCHECK", "SHELL"}


def instructions(text):
    """(INSTRUCTION, arguments) as Docker parses them: comments dropped, \\ continues a line."""
    parsed, pending = [], ""
    for line in text.splitlines():
        if not pending and (not line.strip() or line.lstrip().startswith("#")):
            continue
        if line.rstrip().endswith("\\"):
            pending += line.rstrip()[:-1] + " "
            continue
        keyword, _, arguments = (pending + line).strip().partition(" ")
        parsed.append((keyword, arguments.strip()))
        pending = ""
    assert not pending, "the Dockerfile ends inside a continued line"
    return parsed


def test_dockerfile_parses():
    steps = instructions((ROOT / "Dockerfile").read_text())
    assert all(keyword in INSTRUCTIONS for keyword, _ in steps), [k for k, _ in steps if k not in INSTRUCTIONS]
    assert steps[0][0] == "FROM" and re.match(r"python:3\.1[1-9]", steps[0][1])
    entrypoint = dict(steps)["ENTRYPOINT"]
    assert json.loads(entrypoint) == ["robograde"]


def test_the_image_installs_with_make_install_only():
    runs = [arguments for keyword, arguments in instructions((ROOT / "Dockerfile").read_text()) if keyword == "RUN"]
    commands = [shlex.split(part) for run in runs for part in re.split(r"&&", run)]
    installs = [c for c in commands if c[:1] == ["make"]]
    assert [c[:2] for c in installs] == [["make", "install"]]
    assert not [c for c in commands if "pip" in " ".join(c)]                    # no install beside the Makefile's
    apt = [c for c in commands if c[:2] == ["apt-get", "install"]]
    assert [p for c in apt for p in c if not p.startswith("-") and p not in ("apt-get", "install")] == ["make"]
    assert any(c[:3] == ["rm", "-f", "course.secret"] for c in commands)     # the image holds no course secret


def test_build_context_leaves_out_the_host_venv_and_secret():
    ignored = {line.strip() for line in (ROOT / ".dockerignore").read_text().splitlines()
               if line.strip() and not line.startswith("#")}
    assert {".venv", "course.secret", ".git"} <= ignored


def test_docs_show_docker_run_for_a_batch():
    docs = (ROOT / "docs" / "instructors.md").read_text()
    assert "docker build -t robograde ." in docs
    assert re.search(r"docker run .*robograde grade \w+ /in --out /out", docs.replace("\\\n", " "))
