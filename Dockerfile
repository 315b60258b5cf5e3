# syntax=docker/dockerfile:1
# lc_active: active perception with programmable light curtains (Ancha et al., ECCV 2020).
#
#   GPU image (default):  docker build -t lc_active .
#   CPU image:            docker build --build-arg VARIANT=cpu -t lc_active:cpu .
#
# The default command runs the main job (README): the paper's method on the built-in synthetic streets,
#   python -m lc_active.train +experiment=synthetic_3curtains trainer=gpu
# Datasets are read from $DATADIR (default /data; mount e.g. -v /path/to/vkitti:/data/vkitti);
# Hydra writes runs under /app/outputs and /app/multirun (mount them to keep results).
#
# spconv: the CPU wheel (`spconv` + `cumm`, a dependency in pyproject.toml) and a CUDA wheel (`spconv-cu12x`
# + `cumm-cu12x`) must never be installed together. The CUDA stage installs the package with --no-deps and
# the CUDA spconv; the CPU stage keeps the CPU spconv. spconv-cu126 runs on any CUDA 12.x driver >= 12.6
# (CUDA minor-version compatibility); torch brings its own CUDA runtime libraries. torch 2.13 is built for CUDA
# 12.6 and 13.0 (no 12.8 build), so the image uses the cu126 build, the same CUDA 12.6 line as spconv-cu126.

ARG VARIANT=cuda

# ---------------------------------------------------------------- CUDA base (default)
FROM nvidia/cuda:12.6.3-cudnn-runtime-ubuntu22.04 AS base-cuda
ARG TORCH_VERSION=2.13.0
ARG TORCH_CUDA=cu126
ARG SPCONV_PACKAGE=spconv-cu126
ARG SPCONV_VERSION=2.3.8
ENV DEBIAN_FRONTEND=noninteractive \
    PIP_DISABLE_PIP_VERSION_CHECK=1 \
    PYTHONUNBUFFERED=1 \
    VIRTUAL_ENV=/opt/venv \
    PATH=/opt/venv/bin:$PATH
# Ubuntu's python3.10 (the package needs >= 3.10); versions are left to the pinned base image's
# package snapshot, whose security updates would break exact apt pins.
# hadolint ignore=DL3008
RUN apt-get update \
    && apt-get install -y --no-install-recommends python3 python3-venv python3-pip \
    && rm -rf /var/lib/apt/lists/* \
    && python3 -m venv "$VIRTUAL_ENV"
RUN pip install --no-cache-dir "torch==${TORCH_VERSION}" --index-url "https://download.pytorch.org/whl/${TORCH_CUDA}" \
    && pip install --no-cache-dir "${SPCONV_PACKAGE}==${SPCONV_VERSION}"
# the final stage inherits this: the main job on one GPU
CMD ["python", "-m", "lc_active.train", "+experiment=synthetic_3curtains", "trainer=gpu"]

# ---------------------------------------------------------------- CPU base (--build-arg VARIANT=cpu)
FROM python:3.11-slim AS base-cpu
ARG TORCH_VERSION=2.13.0
ARG SPCONV_VERSION=2.3.8
ENV PIP_DISABLE_PIP_VERSION_CHECK=1 \
    PYTHONUNBUFFERED=1 \
    VIRTUAL_ENV=/opt/venv \
    PATH=/opt/venv/bin:$PATH
# a C compiler for the planner's CPU kernel (lc_active.planning.native; without one the DP falls back to
# the slower TorchScript recursion)
# hadolint ignore=DL3008
RUN apt-get update \
    && apt-get install -y --no-install-recommends gcc libc6-dev \
    && rm -rf /var/lib/apt/lists/*
RUN python -m venv "$VIRTUAL_ENV" \
    && pip install --no-cache-dir "torch==${TORCH_VERSION}" --index-url https://download.pytorch.org/whl/cpu \
    && pip install --no-cache-dir "spconv==${SPCONV_VERSION}"
# the final stage inherits this: the main job on the CPU (two one-thread DDP processes, as the README's command)
ENV OMP_NUM_THREADS=1
CMD ["python", "-m", "lc_active.train", "+experiment=synthetic_3curtains_2cpu"]

# ---------------------------------------------------------------- the package (either base)
# `base-${VARIANT}` names one of the two stages above, not a registry image, so there is no tag to pin
# (hadolint cannot resolve the variable).
# hadolint ignore=DL3006
FROM base-${VARIANT} AS final
SHELL ["/bin/bash", "-o", "pipefail", "-c"]
WORKDIR /app
# Dependencies first (a layer that survives source edits): pyproject.toml's list minus spconv and torch,
# which the base stage installed in the build that matches the image.
COPY pyproject.toml ./
RUN python -c "import re, sys; deps = re.search(r'dependencies = \[(.*?)\]', open('pyproject.toml').read(), re.S).group(1); \
print('\n'.join(d for d in re.findall(r'\"([^\"]+)\"', deps) if not re.match(r'(spconv|cumm|torch)\b', d)))" > /tmp/requirements.txt \
    && pip install --no-cache-dir -r /tmp/requirements.txt "hydra-joblib-launcher==1.2.0" \
    && rm /tmp/requirements.txt
COPY . .
# Editable on purpose: the entry points find their Hydra configs at <repo>/conf next to src/.
RUN pip install --no-cache-dir --no-deps -e . \
    && useradd --create-home --uid 1000 lc \
    && mkdir -p /data /app/outputs /app/multirun \
    && chown -R lc:lc /app /data
USER 1000:1000
ENV WANDB_MODE=offline \
    DATADIR=/data \
    MPLBACKEND=Agg \
    MPLCONFIGDIR=/tmp/matplotlib
# CMD comes from the base stage: `... +experiment=synthetic_3curtains trainer=gpu` (cuda) or `+experiment=synthetic_3curtains_2cpu` (cpu)
