"""``ozonav render`` and ``ozonav report`` end to end, on a map file written by the test."""

import json

import pytest
from PIL import Image

from ozonav.cli import main

# Thesis Figure 4.11: a corridor with a pocket at (2, 0).
CORRIDOR = """name: corridor
+-------+-------+-------+-------+-------+
|#######|#######|       |#######|#######|
+-------+-------+       +-------+-------+
| s1 g2                           s2 g1 |
+-------+-------+-------+-------+-------+
"""
PLAN = {"paths": [[[0, 1], [1, 1], [2, 1], [2, 0], [2, 0], [2, 1], [3, 1], [4, 1]],
                  [[4, 1], [3, 1], [3, 1], [3, 1], [2, 1], [1, 1], [0, 1]]]}


@pytest.fixture
def files(tmp_path):
    m, p = tmp_path / "corridor.txt", tmp_path / "plan.json"
    m.write_text(CORRIDOR)
    p.write_text(json.dumps(PLAN))
    return tmp_path, m, p


def test_render_writes_a_png_at_screen_scale(files, capsys):
    tmp, m, p = files
    out = tmp / "v3.png"
    site = tmp / "site.json"
    site.write_text(json.dumps({"screen": {"px_per_mm": 2, "width_px": 1920, "height_px": 1080}}))
    assert main(["render", str(m), str(p), "--version", "3", "--time", "2.2", "--out", str(out),
                 "--config", str(site)]) == 0
    img = Image.open(out).convert("RGB")
    assert img.size == (500, 200)
    assert "250x100 mm" in capsys.readouterr().out
    colors = {c for _, c in img.getcolors(10_000)}
    assert (0, 0, 255) in colors and (255, 0, 0) in colors  # a colored segment is on screen


def test_render_preview_and_map_only(files, capsys):
    tmp, m, p = files
    preview, only_map = tmp / "preview.png", tmp / "map.png"
    assert main(["render", str(m), str(p), "--time", "-1", "--out", str(preview)]) == 0
    assert main(["render", str(m), "--out", str(only_map)]) == 0
    assert "map only" in capsys.readouterr().out
    a, b = Image.open(preview).convert("RGB"), Image.open(only_map).convert("RGB")
    black = lambda img: sum(n for n, c in img.getcolors(10_000) if c == (0, 0, 0))  # noqa: E731
    assert black(a) > black(b)                      # the preview's black triangles, on the same map


@pytest.mark.parametrize("version", [0, 1, 2, 3, 4])
def test_render_each_version(files, version):
    tmp, m, p = files
    out = tmp / f"v{version}.png"
    assert main(["render", str(m), str(p), "--version", str(version), "--time", "3", "--out", str(out)]) == 0
    assert Image.open(out).size[0] > 100


def test_report_json_and_table(files, capsys):
    tmp, m, p = files
    assert main(["report", str(m), str(p), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["total"] == {"turns": 2, "color_codes": 1, "waits_on_turn": 0, "oscillations": 0,
                             "following": 1, "makespan": 7, "sum_of_costs": 13}
    assert len(data["agents"]) == 2 and data["agents"][0]["color_codes"] == 1
    assert main(["report", str(m), str(p)]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].split() == ["agent", "turns", "CC", "WoT", "osc", "follow", "makespan", "SoC"]
    assert lines[-1].split() == ["total", "2", "1", "0", "0", "1", "7", "13"]


def test_errors_name_the_file_and_exit_2(files, capsys):
    tmp, m, p = files
    bad_plan = tmp / "bad.json"
    bad_plan.write_text(json.dumps({"paths": [[[0, 1], [2, 1]], [[4, 1]]]}))
    assert main(["render", str(m), str(bad_plan), "--out", str(tmp / "x.png")]) == 2
    err = capsys.readouterr().err
    assert "bad.json" in err and "bad move: agent 1 moves (0, 1) -> (2, 1) at t=1" in err
    assert main(["report", str(m), str(bad_plan)]) == 2
    assert "bad.json" in capsys.readouterr().err
    site = tmp / "site.json"
    site.write_text(json.dumps({"tile_size": 50}))
    assert main(["render", str(m), str(p), "--out", str(tmp / "x.png"), "--config", str(site)]) == 2
    err = capsys.readouterr().err
    assert "site.json" in err and "tile_size" in err
