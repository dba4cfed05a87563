# Caging service image.
#
# BASE_IMAGE must provide python3 (>= 3.11) with the venv module and a passwd/useradd tool.
# The default is the registry's slim Python image; scripts/container_smoke.sh builds the same
# Dockerfile on a Debian base made with debootstrap, where no registry is reachable.
ARG BASE_IMAGE=python:3.11-slim-bookworm

FROM ${BASE_IMAGE} AS builder

# The trust store pip uses; a build that mounts the host's /etc/ssl/certs (a TLS-inspecting
# proxy) keeps working without an image change.
ARG PIP_CERT=/etc/ssl/certs/ca-certificates.crt
ENV PIP_NO_CACHE_DIR=1 \
    PIP_DISABLE_PIP_VERSION_CHECK=1 \
    PYTHONDONTWRITEBYTECODE=1

RUN python3 -m venv /opt/venv
ENV PATH=/opt/venv/bin:$PATH

WORKDIR /src

# Dependencies first, in their own layer, from the lock the README's commands use (exact
# versions, hashes checked): a source-only change rebuilds in seconds.
COPY requirements/service.txt ./requirements/service.txt
RUN pip install --no-cache-dir --require-hashes -r requirements/service.txt

COPY pyproject.toml README.md ./

COPY solver ./solver
COPY schemas ./schemas
COPY service ./service
COPY caging_cli ./caging_cli
RUN pip install --no-cache-dir --no-deps . \
    && python3 -c "import solver, schemas, service, caging_cli"


FROM ${BASE_IMAGE} AS runtime

ARG CAGING_UID=10001
RUN groupadd --gid "${CAGING_UID}" caging \
    && useradd --no-log-init --uid "${CAGING_UID}" --gid caging --home-dir /var/lib/caging \
       --create-home --shell /usr/sbin/nologin caging

COPY --from=builder /opt/venv /opt/venv

ENV PATH=/opt/venv/bin:$PATH \
    PYTHONUNBUFFERED=1 \
    PYTHONDONTWRITEBYTECODE=1 \
    CAGING_HOST=0.0.0.0 \
    CAGING_PORT=8000 \
    CAGING_DATABASE_URL=sqlite:////var/lib/caging/jobs.sqlite \
    CAGING_CACHE_URL=/var/lib/caging/cache

USER ${CAGING_UID}:${CAGING_UID}
WORKDIR /var/lib/caging
VOLUME ["/var/lib/caging"]
EXPOSE 8000

HEALTHCHECK --interval=15s --timeout=5s --start-period=60s --retries=3 \
    CMD ["python3", "-c", "import os, urllib.request; urllib.request.urlopen('http://127.0.0.1:%s/healthz' % os.environ.get('CAGING_PORT', '8000'), timeout=4)"]

ENTRYPOINT ["caging"]
CMD ["serve"]
