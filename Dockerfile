# The kit's tested set on a CPU, for CI or a course's lab machines.
#   docker build -t mingle .
#   docker run --rm mingle                                    # make test: lint, tests, every chapter
#   docker run --rm -v "$PWD/_build:/mingle/_build" mingle make book  # the book, into ./_build/html
#   docker run --rm -v "$PWD/out:/out" mingle python -m mingle student-copies /out/students
#   docker run --rm -it mingle bash                            # a shell with everything installed
# Versions are pinned in requirements-ci.txt (tests/test_dockerfile.py keeps this file in step).
FROM python:3.11-slim-bookworm

# Programs the Makefile and the tests run besides Python's (tests/test_dockerfile.py checks
# the list against every subprocess call in tests/ and the Makefile's test recipes).
RUN apt-get update \
    && apt-get install -y --no-install-recommends make git \
    && rm -rf /var/lib/apt/lists/*

# The Makefile installs into $(VENV) unless $(VENV)/.installed exists: point it at this one.
ENV VENV=/opt/venv \
    PATH=/opt/venv/bin:$PATH \
    MPLBACKEND=Agg \
    PIP_NO_CACHE_DIR=1 \
    PIP_DISABLE_PIP_VERSION_CHECK=1 \
    PYTHONDONTWRITEBYTECODE=1
RUN python -m venv $VENV

WORKDIR /mingle
# Dependencies first, so editing the kit does not reinstall them. torch comes from the CPU
# index: the default one would pull a multi-GB CUDA build.
COPY requirements-ci.txt ./
RUN pip install torch==2.13.0 --index-url https://download.pytorch.org/whl/cpu \
    && pip install -r requirements-ci.txt

COPY . .
RUN pip install --no-deps -e . && touch $VENV/.installed

CMD ["make", "test"]
