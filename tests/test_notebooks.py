"""What every notebook promises before it runs (nbval runs them; this checks their front matter).

Each notebook's first cell says what it needs and how long it takes, and no notebook
reads a file by a path relative to the working directory (the data are found from the
package: ``data_synth.scenarios.CMU``), so a notebook opened from anywhere runs.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

NOTEBOOKS = sorted((Path(__file__).resolve().parents[1] / "notebooks").glob("*.ipynb"))


def test_there_are_notebooks():
    assert len(NOTEBOOKS) >= 7


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_first_cell_says_what_the_notebook_needs_and_takes(path):
    cells = json.loads(path.read_text())["cells"]
    first = "".join(cells[0]["source"])
    assert cells[0]["cell_type"] == "markdown" and first.startswith("# ")
    needs = re.search(r"\*\*Needs\*\*[^\n]*", first)
    takes = re.search(r"\*\*Takes\*\*[^\n]*?(\d+)\s*(s|seconds|min)", first)
    assert needs, f"{path.name}: the first cell has no **Needs** line"
    assert takes, f"{path.name}: the first cell has no **Takes** line with a duration"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_no_path_relative_to_the_working_directory(path):
    for cell in json.loads(path.read_text())["cells"]:
        if cell["cell_type"] != "code":
            continue
        src = "".join(cell["source"])
        assert not re.search(r"""["'](\.\./|\./)?(data|notebooks|results)/""", src), \
            f"{path.name}: a path relative to the working directory:\n{src}"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_notebook_is_valid_with_unique_cell_ids(path):
    import nbformat

    nb = nbformat.read(path, as_version=4)
    nbformat.validate(nb)
    ids = [c.get("id") for c in nb.cells]
    assert all(ids) and len(set(ids)) == len(ids), f"{path.name}: missing or repeated cell ids"
