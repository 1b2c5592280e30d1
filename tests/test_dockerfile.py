"""The Dockerfile installs the tested set: the same pins as requirements-ci.txt and environment.yml."""

import re
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
PINNED = ("torch", "torchrl", "tensordict", "vmas")


def pins(lines: list[str]) -> dict[str, str]:
    """``name==version`` requirement lines as {name: version}."""
    out = {}
    for line in lines:
        m = re.fullmatch(r"\s*([A-Za-z0-9_.\-]+)==([^\s;#]+)\s*(#.*)?", line)
        if m:
            out[m.group(1).lower()] = m.group(2)
    return out


def requirements() -> dict[str, str]:
    return pins((ROOT / "requirements-ci.txt").read_text().splitlines())


def conda() -> tuple[str, dict[str, str]]:
    """environment.yml's Python version and its pip pins."""
    env = yaml.safe_load((ROOT / "environment.yml").read_text())
    python = next(d for d in env["dependencies"] if isinstance(d, str) and d.startswith("python="))
    pip = next(d["pip"] for d in env["dependencies"] if isinstance(d, dict) and "pip" in d)
    return python.split("=", 1)[1], pins(pip)


def dockerfile() -> str:
    return (ROOT / "Dockerfile").read_text()


def conda_pip_lines() -> list[str]:
    env = yaml.safe_load((ROOT / "environment.yml").read_text())
    return next(d["pip"] for d in env["dependencies"] if isinstance(d, dict) and "pip" in d)


def test_requirements_and_environment_pin_the_same_stack():
    req, (_, env) = requirements(), conda()
    for name in PINNED:
        assert name in req and name in env, f"{name} must be pinned in both files"
        assert req[name] == env[name], f"{name}: requirements-ci.txt {req[name]} vs environment.yml {env[name]}"


def test_environment_installs_exactly_the_tested_set():
    req, (_, env) = requirements(), conda()
    for name, version in env.items():
        assert name in req, f"environment.yml pins {name}, which requirements-ci.txt lacks"
        assert req[name] == version, f"{name}: requirements-ci.txt {req[name]} vs environment.yml {version}"
    missing = sorted(set(req) - set(env))
    assert not missing, f"environment.yml lacks {missing} (pinned in requirements-ci.txt)"
    for book in ("jupyter-book", "sphinx-exercise", "jupytext", "nbval", "ipywidgets", "ipykernel"):
        assert book in env, f"environment.yml must install the book stack: {book}"
    pinned = {f"{name}=={version}" for name, version in env.items()}
    loose = [line for line in conda_pip_lines() if line != "-e ." and line.lower() not in pinned]
    assert not loose, f"environment.yml: every pip entry but the kit itself must be pinned with ==, not {loose}"


def test_pins_read_names_versions_and_skip_everything_else():
    got = pins(["torch==2.13.0", "  Sphinx-Exercise==1.2.1  # the book", "# note", "numpy>=2", "-e .", "x == 1"])
    assert got == {"torch": "2.13.0", "sphinx-exercise": "1.2.1"}


def test_dockerfile_uses_the_same_python_and_torch():
    text, (python, _) = dockerfile(), conda()
    base = re.search(r"^FROM\s+python:(\d+\.\d+)", text, re.MULTILINE)
    assert base and base.group(1) == python, "the base image's Python must match environment.yml"
    torch_pins = set(re.findall(r"\btorch==([^\s\\]+)", text))
    assert torch_pins == {requirements()["torch"]}, f"Dockerfile pins torch {torch_pins}"
    assert "--index-url https://download.pytorch.org/whl/cpu" in text


def test_dockerfile_installs_the_rest_from_requirements_in_order():
    text = dockerfile()
    torch_at = text.index("torch==")
    req_at = text.index("-r requirements-ci.txt")
    kit_at = text.index("--no-deps -e .")
    assert torch_at < req_at < kit_at, "torch (CPU), then requirements-ci.txt, then the kit without dependencies"
    for name in PINNED[1:]:  # pinned once, in requirements-ci.txt: a second pin here could drift
        assert not re.search(rf"\b{name}==", text), f"the Dockerfile should take {name} from requirements-ci.txt"
    assert re.search(r'^CMD \["make", "test"\]', text, re.MULTILINE)


def test_dockerignore_keeps_local_builds_out():
    ignored = (ROOT / ".dockerignore").read_text().split()
    for entry in (".venv", "_build", "runs", ".git"):
        assert entry in ignored


def apt_packages(text: str) -> set[str]:
    """The packages the Dockerfile's ``apt-get install`` lines name."""
    out = set()
    for line in re.findall(r"apt-get install ([^\n&]*)", text):
        out |= {w for w in line.replace("\\", " ").split() if not w.startswith("-")}
    return out


def programs_the_tests_run() -> set[str]:
    """The program of every ``subprocess`` call in ``tests/`` whose command is a list opening with
    a string literal (``subprocess.run(["git", ...])``)."""
    import ast

    found = set()
    for path in (ROOT / "tests").glob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute):
                owner = node.func.value
                if isinstance(owner, ast.Name) and owner.id == "subprocess" and node.args:
                    first = node.args[0]
                    if isinstance(first, ast.List) and first.elts and isinstance(first.elts[0], ast.Constant):
                        found.add(first.elts[0].value)
    return found


def test_every_program_the_tests_run_is_installed_in_the_image():
    # the venv provides python and the packages' commands; anything else must come from apt-get
    from_venv = {"python", "python3", "ruff", "jupyter-book", "jupytext", "pytest"}
    needed = (programs_the_tests_run() | {"make"}) - from_venv
    missing = needed - apt_packages(dockerfile())
    assert not missing, f"the tests run {sorted(missing)}, which the Dockerfile does not install"


def test_the_program_scan_finds_git_and_the_apt_scan_reads_lists():
    assert "git" in programs_the_tests_run()  # tests/test_compare.py runs git
    assert apt_packages("RUN apt-get install -y --no-install-recommends make git \\\n && rm") == {"make", "git"}
