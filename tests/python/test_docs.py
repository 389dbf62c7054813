"""docs/python.md's and the README's Python examples run, and examples/notebook.py writes its figure (or CSV) and
its frame."""
import os
import re
import subprocess

from conftest import BUILD, PYTHON, ROOT, read_png


def _blocks(path):
    with open(path) as f:
        return re.findall(r"```python\n(.*?)```", f.read(), re.S)


def test_python_md_and_readme_examples_run(tmp_path):
    env = dict(os.environ, PYTHONPATH=os.path.join(BUILD, "python"))
    for doc in (os.path.join("docs", "python.md"), "README.md"):
        blocks = _blocks(os.path.join(ROOT, doc))
        assert blocks, f"{doc} has python blocks"
        for i, code in enumerate(blocks):
            if "# not run" in code:
                continue
            r = subprocess.run([PYTHON, "-c", code], capture_output=True, text=True, env=env, cwd=ROOT, timeout=600)
            assert r.returncode == 0, f"{doc} block {i + 1}:\n{code}\n{r.stderr}"


def test_readme_example_is_ten_lines():
    # the README's first Python block is its ten-line example, and docs/python.md opens
    # with the same
    code = _blocks(os.path.join(ROOT, "README.md"))[0]
    assert len(code.strip().split("\n")) <= 10
    assert code == _blocks(os.path.join(ROOT, "docs", "python.md"))[0]


def test_notebook_runs(tmp_path):
    env = dict(os.environ, PYTHONPATH=os.path.join(BUILD, "python"), ARMSIM_NOTEBOOK_OUT=str(tmp_path))
    r = subprocess.run([PYTHON, os.path.join(ROOT, "examples", "notebook.py")], capture_output=True, text=True,
                       env=env, cwd=tmp_path, timeout=600)
    assert r.returncode == 0, r.stderr
    w, h, rgb = read_png(tmp_path / "frame.png")
    assert (w, h) == (640, 480) and len(set(rgb)) > 10
    # the step response: a figure with matplotlib, else a CSV (which it says)
    assert (tmp_path / "step_response.png").exists() or (tmp_path / "step_response.csv").exists()
    if (tmp_path / "step_response.csv").exists():
        assert "matplotlib" in r.stdout
        head = (tmp_path / "step_response.csv").read_text().split("\n")[0]
        assert head.startswith("t,")
