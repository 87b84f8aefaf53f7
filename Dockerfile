# The grading image: the project's own install (`make install`), nothing added by hand.
#   docker build -t robograde .
#   docker run --rm -e ROBOGRADE_SECRET -v "$PWD/submissions:/in:ro" -v "$PWD/graded:/out" \
#       robograde grade ik /in --out /out --jobs 2
# Docker's default profile refuses new namespaces: the worker's jail takes its basic mode there
# (uid drop, seccomp, Landlock: autograder/worker/seal.py; `robograde doctor` shows it).
FROM python:3.11-slim-bookworm
# make, to run the Makefile; everything else comes from `make install`.
RUN apt-get update && apt-get install -y --no-install-recommends make && rm -rf /var/lib/apt/lists/*
WORKDIR /opt/robograde
COPY . .
# make install: the venv, and the jail's system packages (bubblewrap, libseccomp) with apt.
# The course secret belongs to the course, not to the image: make install creates one, the
# image drops it, and grading reads $ROBOGRADE_SECRET (docker run -e ROBOGRADE_SECRET).
RUN make install SYSTEM_PYTHON=/usr/local/bin/python3 && rm -f course.secret && rm -rf /var/lib/apt/lists/*
ENV PATH="/opt/robograde/.venv/bin:${PATH}"
ENTRYPOINT ["robograde"]
