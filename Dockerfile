# The grading image: the same install as `make install`, nothing else.
#   docker build -t robograde .
#   docker run --rm -v "$PWD/submissions:/in:ro" -v "$PWD/graded:/out" -e ROBOGRADE_SECRET \
#       robograde grade ik /in --out /out
FROM python:3.11-slim-bookworm
RUN apt-get update && apt-get install -y --no-install-recommends make && rm -rf /var/lib/apt/lists/*
WORKDIR /opt/robograde
COPY . .
RUN make install SYSTEM_PYTHON=/usr/local/bin/python3
ENV PATH="/opt/robograde/.venv/bin:${PATH}"
ENTRYPOINT ["robograde"]
