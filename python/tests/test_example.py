"""examples/python/table5.py on the paper's tables: Table 5's equilibria and a PNG."""

import os
import subprocess
import sys

from conftest import SOURCE_DIR

PAPER_THETA_DEG = [57.469, 38.273, 50.097]  # the paper's Table 5


def test_table5_example(paper_table_path, tmp_path):
    png = tmp_path / "m.png"
    script = os.path.join(SOURCE_DIR, "examples", "python", "table5.py")
    p = subprocess.run([sys.executable, script, "--table", paper_table_path, "--out", str(png)],
                       capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    rows = [line.split() for line in p.stdout.splitlines()[1:4]]
    for row, paper in zip(rows, PAPER_THETA_DEG):
        assert abs(float(row[4]) - paper) < 0.02  # as the CLI's Table 5 test (tests/cli)
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
