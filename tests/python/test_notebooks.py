"""notebooks/: every notebook is stored without outputs and runs top to bottom in a Jupyter
kernel (nbclient) with its small settings (TASKGRASP_NOTEBOOK_SMALL=1), drawing its pictures
inline; a notebook that breaks fails the suite."""

from __future__ import annotations

from pathlib import Path

import pytest

nbformat = pytest.importorskip("nbformat", reason="the test extra (nbformat, nbclient, ipykernel) is not installed")
from nbclient import NotebookClient  # noqa: E402

NOTEBOOKS = sorted((Path(__file__).resolve().parents[2] / "notebooks").glob("*.ipynb"))


def test_the_five_notebooks_are_there():
    assert [p.stem for p in NOTEBOOKS] == ["01_quickstart", "02_grippers_and_tasks", "03_modelling", "04_mission",
                                           "05_experiments"]


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_notebook_is_stored_without_outputs(path):
    nb = nbformat.read(path, as_version=4)
    for cell in nb.cells:
        if cell.cell_type == "code":
            assert cell.outputs == [] and cell.execution_count is None, f"{path.name}: clear the outputs"
    assert any("parameters" in c.metadata.get("tags", []) for c in nb.cells)  # the small-settings cell


def _outputs(nb) -> list[dict]:
    return [o for c in nb.cells if c.cell_type == "code" for o in c.outputs]


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_notebook_runs_top_to_bottom(path, tmp_path, monkeypatch):
    monkeypatch.setenv("TASKGRASP_NOTEBOOK_SMALL", "1")
    monkeypatch.setenv("TASKGRASP_NOTEBOOK_OUT", str(tmp_path / "out"))
    nb = nbformat.read(path, as_version=4)
    # A cell that raises fails here (CellExecutionError names the cell and the error).
    NotebookClient(nb, timeout=600, kernel_name="python3", resources={"metadata": {"path": str(tmp_path)}}).execute()
    outs = _outputs(nb)
    assert not [o for o in outs if o.output_type == "error"]
    # Every notebook shows pictures: inline matplotlib figures or images it drew.
    assert any("image/png" in o.get("data", {}) for o in outs), f"{path.name} drew no picture"
    text = "".join(o.get("text", "") for o in outs if o.output_type == "stream")
    if path.stem == "01_quickstart":
        # taskgrasp's pyplot() left the kernel's inline backend alone (it forces Agg elsewhere).
        assert "matplotlib backend:" in text and "inline" in text.split("matplotlib backend:")[1].splitlines()[0]
        assert any("application/vnd.plotly.v1+json" in o.get("data", {}) for o in outs)  # the 3-D figure
    if path.stem == "04_mission":
        assert (tmp_path / "out" / "report.html").exists()
    if path.stem == "05_experiments":
        assert "2 missions on 2 workers" in text
