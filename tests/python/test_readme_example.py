# The README's Python example (the block after its "readme-example"
# marker) runs as written, prints the summary iwpgpe-host-sim prints for
# the same run (bash scripts/run.sh: 600 trials, seed 1) and writes its plot.
import os
import pathlib
import re
import subprocess
import sys

README = pathlib.Path(__file__).resolve().parents[2] / "README.md"


def example():
    text = README.read_text()
    m = re.search(r"<!-- readme-example:[^\n]*-->\n```python\n(.*?)```", text, re.S)
    assert m, "README.md has no readme-example block"
    return m.group(1)


def test_the_readme_example_runs_as_written(host_sim, tmp_path):
    code = example()
    assert len(code.strip().splitlines()) <= 10
    (tmp_path / "reaching.py").write_text(code)
    out = subprocess.run([sys.executable, "reaching.py"], cwd=tmp_path, check=True, capture_output=True, text=True,
                         env=os.environ).stdout.strip()
    assert (tmp_path / "reaching.png").stat().st_size > 10000
    summary = subprocess.run([host_sim, "--updates", "300", "--seed", "1", "--quiet", "--csv", ""], check=True,
                             capture_output=True, text=True).stderr
    # "... the mean policy returns 422.1 = 90.2 % of R* 467.8, ..."
    m = re.search(r"returns ([0-9.]+) = ([0-9.]+) % of R\*", summary)
    assert out == f"{m.group(1)} = {m.group(2)} % of R*"
