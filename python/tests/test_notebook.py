"""docs/notebooks/robot.ipynb runs from top to bottom with the installed package."""

import nbformat
from nbclient import NotebookClient

from conftest import ROOT


def test_the_notebook_runs(tmp_path):
    notebook = nbformat.read(ROOT / "docs/notebooks/robot.ipynb", as_version=4)
    NotebookClient(notebook, timeout=300, kernel_name="python3", resources={"metadata": {"path": str(tmp_path)}}).execute()
    outputs = [output for cell in notebook.cells if cell.cell_type == "code" for output in cell.outputs]
    assert not [o for o in outputs if o.output_type == "error"]
    shown = [o for o in outputs if o.output_type == "execute_result" and "text/html" in o.get("data", {})]
    assert shown and shown[0]["data"]["text/html"].startswith("<iframe srcdoc="), "the run's view inline"
    printed = "".join(o.get("text", "") for o in outputs if o.output_type == "stream")
    assert "gain pairs balance" in printed and "fallen at t = " in printed
    assert "learned policy: still up after 10 s" in printed
