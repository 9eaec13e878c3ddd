"""The dependency direction of docs/ARCHITECTURE.md: algorithms know nothing of displays."""

import subprocess
import sys

ALGORITHMS = ["ozonav", "ozonav.grid", "ozonav.plan", "ozonav.formats", "ozonav.maps", "ozonav.search",
              "ozonav.validate", "ozonav.maneuvers", "ozonav.oscillations", "ozonav.solvers.cbs",
              "ozonav.solvers.cbs_fast", "ozonav.solvers.sat", "ozonav.solvers.joint", "ozonav.cli"]
FORBIDDEN = ("ozonav.display", "ozonav.sim", "ozonav.widgets", "ozonav.exercises", "IPython",
             "ipywidgets", "ipycanvas", "anywidget", "matplotlib")


def test_algorithms_import_no_display_sim_or_jupyter_code():
    # A fresh interpreter, so modules that other tests imported do not hide a wrong import.
    code = (f"import sys\nfor m in {ALGORITHMS!r}: __import__(m)\n"
            f"print(sorted({{m.split('.')[0] if not m.startswith('ozonav') else '.'.join(m.split('.')[:2])"
            f" for m in sys.modules if m.startswith({FORBIDDEN!r})}}))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]"


def test_importing_ozonav_prints_nothing():
    out = subprocess.run([sys.executable, "-c", "import ozonav, ozonav.display, ozonav.sim, ozonav.widgets"],
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 0 and out.stdout == "" and out.stderr == ""
