"""environment.yml (for conda users) must list what pyproject.toml installs."""

import re
from pathlib import Path

import tomllib
import yaml

ROOT = Path(__file__).resolve().parents[1]
PIP_ONLY = {"libigl"}  # not on conda-forge under this name: installed by the pip section


def _name(spec: str) -> str:
    return re.split(r"[<>=!~ \[]", spec.strip(), maxsplit=1)[0].lower()


def test_environment_yml_matches_pyproject():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    wanted = {_name(d) for d in project["dependencies"]}
    for extra in ("viz", "notebooks", "test"):
        wanted |= {_name(d) for d in project["optional-dependencies"][extra]}
    env = yaml.safe_load((ROOT / "environment.yml").read_text())
    conda = {_name(d) for d in env["dependencies"] if isinstance(d, str)}
    pip = next(d["pip"] for d in env["dependencies"] if isinstance(d, dict))
    pip_names = {_name(d) for d in pip if not d.startswith("-e")}
    assert wanted - PIP_ONLY <= conda, f"missing from environment.yml: {wanted - PIP_ONLY - conda}"
    assert PIP_ONLY <= pip_names
    extra = (conda | pip_names) - wanted - {"python", "pip"}
    assert not extra, f"environment.yml lists packages pyproject.toml does not: {extra}"
    assert "-e ." in pip


def test_ci_runs_the_readme_test_command():
    readme = (ROOT / "README.md").read_text()
    ci = (ROOT / ".ci" / "run").read_text()
    assert "make test" in readme and "make test" in ci
    assert "make demo" in readme
