#!/usr/bin/env bash
# The Colab path against a newer torch than the tested 2.13.0 (a release check, not CI).
#
# A fresh venv gets the newest torch this machine can install (COLAB_TORCH, default "torch":
# pip's newest within any local cap; a CUDA build of several GB), then exactly what the
# chapters' Colab cell installs, with the kit from this checkout instead of the git URL. It
# checks that torchrl's and tensordict's compiled extensions load against that torch, then runs
# every chapter (notebooks/NN_*.ipynb, all twelve) in fast mode under nbval. It runs on this
# machine's Python (COLAB_PYTHON, default python3: 3.11 here), says which at the start and in
# its last line, and that Colab's own (newer) Python is not what it tested. The last lines
# printed are the versions and the outcome, for the README's table.
#
#   make colab-check                              # newest torch pip will give here
#   make colab-check COLAB_TORCH=torch==2.15.0    # a named release
#   COLAB_CHAPTERS="notebooks/00_*.ipynb" tools/colab_check.sh   # one chapter (a quick try)
set -euo pipefail
VENV=${COLAB_VENV:-_build/colab-venv}
TORCH=${COLAB_TORCH:-torch}
PYTHON=${COLAB_PYTHON:-python3}
ROOT=$(cd "$(dirname "$0")/.." && pwd)
cd "$ROOT"
echo "colab-check: $($PYTHON -c 'import platform; print("Python", platform.python_version())') from $PYTHON;" \
    "Colab's own Python is newer and not tested here"
rm -rf "$VENV"
"$PYTHON" -m venv "$VENV"
"$VENV/bin/python" -m pip install -q --upgrade pip
"$VENV/bin/python" -m pip install -q "$TORCH"
# the chapters' Colab cell (Colab's torch is kept), the kit from this commit's source archive,
# as GitHub serves it (export-ignore honoured; uncommitted changes are not in it):
git -C "$ROOT" archive --format=zip -o "$VENV/mingle.zip" HEAD
"$VENV/bin/python" -m pip install -q "mingle @ file://$VENV/mingle.zip" torchrl==0.14.1 tensordict==0.14.3 vmas==1.5.2
# what Colab has preinstalled and the chapters use, plus the test runner
"$VENV/bin/python" -m pip install -q ipykernel ipywidgets nbval pytest
"$VENV/bin/python" - <<'PY'
import importlib, torch, torchrl, tensordict, vmas
print(f"torch {torch.__version__} (CUDA build: {torch.version.cuda}), torchrl {torchrl.__version__}, "
      f"tensordict {tensordict.__version__}, vmas {vmas.__version__}")
for ext in ("torchrl._torchrl", "tensordict._C"):
    try:
        importlib.import_module(ext)
        print(f"{ext}: loads")
    except Exception as err:  # report rather than stop: the chapters show whether it matters
        print(f"{ext}: FAILS to load: {type(err).__name__}: {err}")
PY
# shellcheck disable=SC2086  # the pattern is expanded here, on purpose
chapters=$(ls ${COLAB_CHAPTERS:-notebooks/[0-9][0-9]_*.ipynb})
echo "colab-check: $(echo "$chapters" | wc -w) chapters: $(echo $chapters)"
status=0
MINGLE_FAST=1 MINGLE_STATIC=1 MINGLE_STRICT_CHECKS=1 "$VENV/bin/python" -m pytest -p no:cacheprovider -q \
    --nbval-lax $chapters || status=$?
"$VENV/bin/python" -c "import platform, torch; print('colab-check: Python', platform.python_version(), '(not Colab\'s), torch', torch.__version__, end=': ')"
n=$(echo "$chapters" | wc -w)
if [ "$status" = 0 ]; then echo "all $n chapters pass"; else echo "chapters FAIL (pytest exit $status, $n chapters run)"; fi
exit "$status"
