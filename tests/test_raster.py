"""PNG renders, pixel by pixel: what the robots will see on the screen."""

import math

import numpy as np
import pytest

from conftest import corridor
from pixels import measure_calibration
from PIL import Image

from ozonav.display.config import BLACK, BLUE, CYAN, RED, WHITE, YELLOW, DisplayConfig, Screen
from ozonav.display.geometry import Circle, Polygon, Polyline
from ozonav.display.raster import _joined, calibration_timeline, figure, render_image, render_png
from ozonav.display.waits import line_end_mm
from ozonav.display.scene import classify_color, color_at, scene_at, timeline
from ozonav.grid import Grid, Instance, wall

CFG = DisplayConfig()
STEP = CFG.step_time_s
K = 4.0  # px per mm in these tests


def png(tl, t, tmp_path, k=K):
    """Render to a real PNG file and read it back."""
    path = tmp_path / f"v{tl.version}_{t:.4f}.png"
    render_png(tl, t, tl.config, path, px_per_mm=k)
    return Image.open(path).convert("RGB")


def px(img, point, k=K):
    return img.getpixel((int(point[0] * k), int(point[1] * k)))


def test_png_size_follows_the_screen_density(tmp_path):
    inst = Instance(Grid(4, 2), starts=[], goals=[])
    tl = timeline(inst, None, DisplayConfig(screen=Screen.from_density(3.0)))
    path = tmp_path / "map.png"
    render_png(tl, 0, None, path)
    assert Image.open(path).size == (600, 300)
    assert render_image(tl, 0, px_per_mm=2).size == (400, 200)


@pytest.mark.parametrize("version, t", [(0, 1.0), (1, 2.0), (2, 5.9), (3, 2.2), (3, 5.8), (3, -1.0)])
def test_every_pixel_is_the_scene_color_at_its_centre(version, t):
    inst, plan = corridor()
    tl = timeline(inst, plan, CFG, version)
    k = 2.5
    img = render_image(tl, t, px_per_mm=k)
    shapes = scene_at(tl, t)
    w, h = img.size
    for j in range(1, h, 6):
        for i in range(0, w, 3):
            assert img.getpixel((i, j)) == color_at(shapes, ((i + 0.5) / k, (j + 0.5) / k)), (i, j)


def test_only_saturated_colors_on_robot_lines(tmp_path):
    inst, plan = corridor()
    img = png(timeline(inst, plan, CFG, 3), 5.8, tmp_path)
    colors = {c for _, c in img.getcolors(10_000)}
    decorations = {WHITE, CFG.start_tint, CFG.goal_tint, CFG.blocked_color}
    assert colors - decorations <= {BLACK, BLUE, RED, YELLOW, CYAN}
    assert all(classify_color(c) == "white" for c in decorations)


def test_wall_pixels_are_dark_and_tints_read_white(tmp_path):
    inst = Instance(Grid(3, 1, walls={wall((1, 0), (2, 0))}), starts=[(0, 0)], goals=[(1, 0)])
    img = png(timeline(inst, None, CFG, 3), 0, tmp_path)
    for point in [(100, 25), (100.8, 10), (0.5, 25), (149.5, 25), (75, 0.5), (75, 49.5)]:
        assert px(img, point) == BLACK, point
    assert px(img, (49, 25)) == CFG.start_tint  # no wall between (0, 0) and (1, 0): the start tint
    assert classify_color(px(img, (25, 25))) == "white" and classify_color(px(img, (75, 25))) == "white"
    assert px(img, (125, 25)) == WHITE


def test_no_line_before_start_all_lines_right_after(tmp_path):
    inst = Instance(Grid(3, 2), starts=[(0, 0), (2, 1)], goals=[(2, 0), (0, 1)])
    plan = [[(0, 0), (1, 0), (2, 0)], [(2, 1), (1, 1), (0, 1)]]
    for version in range(4):
        tl = timeline(inst, plan, CFG, version)
        before, after = png(tl, -0.001, tmp_path), png(tl, 0.0, tmp_path)
        inner = lambda img: {c for _, c in img.crop((12, 12, img.size[0] - 12,  # noqa: E731
                                                     img.size[1] - 12)).getcolors(10_000)}
        assert not inner(before) & {BLUE, RED}             # black only in the preview triangles
        assert px(before, (27, 25)) == CFG.start_tint and px(before, (123, 75)) == CFG.start_tint
        assert classify_color(px(after, (26, 25))) in ("black", "blue")
        assert classify_color(px(after, (123, 75))) in ("black", "blue")
        assert px(before, (46, 25)) == CFG.arrow_color  # the preview triangle at the edge of the first move


def test_version_0_full_paths(tmp_path):
    inst, plan = corridor()
    img = png(timeline(inst, plan, CFG, 0), 0.0, tmp_path)
    assert all(px(img, (x, 75)) == BLACK for x in range(26, 225, 4))
    assert px(img, (125, 30)) == BLACK and px(img, (125, 20)) == WHITE


def test_version_3_head_blue_tail_end_red(tmp_path):
    inst = Instance(Grid(5, 1), starts=[(0, 0)], goals=[(4, 0)])
    tl = timeline(inst, [[(0, 0), (1, 0), (2, 0), (3, 0), (4, 0)]], CFG, 3)
    speed = CFG.tile_mm / STEP
    t = 2.5 * STEP
    img = png(tl, t, tmp_path)
    head = tl.head(0, t)
    assert head == pytest.approx((150, 25))
    assert px(img, head) == BLUE
    # Just after the bar at 129.2 (outside every bar's colour zone) the line has its own age.
    x = 130.0
    passed = (x - 25) / speed
    ages = {0.2: BLUE, 0.6: BLACK, 1.0: RED, 1.3: WHITE}
    for age, color in ages.items():
        assert px(png(tl, passed + age, tmp_path), (x, 25)) == color, age
    # And a robot there reads the color it should.
    assert [classify_color(px(png(tl, passed + a, tmp_path), (x, 24))) for a in (0.2, 0.6, 1.0)] == [
        "blue", "black", "red"]


def test_version_1_sharp_corner_version_2_arc(tmp_path):
    inst = Instance(Grid(3, 3), starts=[(0, 0)], goals=[(1, 2)])
    plan = [[(0, 0), (1, 0), (1, 1), (1, 2)]]
    t = 1.5 * STEP
    v1, v2 = png(timeline(inst, plan, CFG, 1), t, tmp_path), png(timeline(inst, plan, CFG, 2), t, tmp_path)
    assert px(v1, (75, 25)) == BLACK and px(v1, (76.5, 23.5)) == BLACK and px(v1, (66, 33)) == WHITE
    arc_mid = (50 + 25 / math.sqrt(2), 50 - 25 / math.sqrt(2))
    assert px(v2, arc_mid) == BLACK and px(v2, (75, 25)) == WHITE
    # The curve is a quarter circle: its pixels lie 25 +- 2.5 mm from the tile corner (50, 50).
    w, h = v2.size
    for j in range(0, int(50 * K)):
        for i in range(int(50 * K), int(100 * K)):
            if v2.getpixel((i, j)) == BLACK and 3 < j / K < 47 and 53 < i / K < 97:
                assert 22.2 <= math.dist(((i + 0.5) / K, (j + 0.5) / K), (50, 50)) <= 27.8


def test_kiss_segment_ends_before_the_tile_middle(tmp_path):
    inst = Instance(Grid(4, 1), starts=[(0, 0)], goals=[(3, 0)])
    plan = [[(0, 0), (1, 0), (2, 0), (2, 0), (2, 0), (3, 0)]]
    t = 2 * STEP + 0.2
    v1, v2 = png(timeline(inst, plan, CFG, 1), t, tmp_path), png(timeline(inst, plan, CFG, 2), t, tmp_path)
    row1 = [i for i in range(v1.size[0]) if v1.getpixel((i, 100)) == BLACK and 10 < i < v1.size[0] - 10]
    row2 = [i for i in range(v2.size[0]) if v2.getpixel((i, 100)) == BLACK and 10 < i < v2.size[0] - 10]
    assert max(row1) / K == pytest.approx(125 + line_end_mm(CFG), abs=0.6)   # version 1: the waiting head's mark
    assert max(row2) / K == pytest.approx(125 - CFG.stop_offset_mm, abs=0.5)


def test_bars_at_the_expected_places_and_blue_before_a_turn(tmp_path):
    inst = Instance(Grid(4, 2), starts=[(0, 0)], goals=[(2, 1)])
    plan = [[(0, 0), (1, 0), (2, 0), (2, 1)]]
    tl = timeline(inst, plan, CFG, 3)
    t = 2.3  # the head has just passed the last bar of tile (1, 0)
    img = png(tl, t, tmp_path)
    y = 25 + 10  # across the path, where only bars reach
    xs = [i for i in range(img.size[0]) if img.getpixel((i, int(y * K))) in (BLACK, BLUE, RED)
          and 2 < i / K < 198]
    groups = []
    for i in xs:
        if groups and i == groups[-1][-1] + 1:
            groups[-1].append(i)
        else:
            groups.append([i])
    centers = [round((g[0] + g[-1] + 1) / 2 / K, 1) for g in groups]
    assert centers == [61.2, 77.5, 93.8]  # tile (1, 0): three bars, where the prototype put them
    assert [img.getpixel((int(c * K), int(y * K))) for c in centers] == [RED, BLACK, BLUE]
    # Later the path under the last bar turns red, the bar before the turn stays blue.
    later = png(tl, t + 0.9, tmp_path)
    assert px(later, (93.8, y)) == BLUE and px(later, (90, 25)) == BLUE  # and the line behind it
    # No bar on the curve.
    assert all(px(later, (x, yy)) == WHITE for x, yy in [(125, 10), (140, 25), (110, 40)])


def test_uturn_code_pixel_follows_the_sequence_at_60_hz(tmp_path):
    inst, plan = corridor()
    tl = timeline(inst, plan, CFG, 3)
    start = 3 * STEP                  # from the scheduled arrival, 42 ms per color
    frames = [start + 0.001 + n / 60 for n in range(24)]
    seen = [px(render_image(tl, t, px_per_mm=K), (125, 25)) for t in frames]
    assert seen == [[RED, YELLOW, CYAN, YELLOW][int((n / 60 + 0.001) / CFG.code_color_s) % 4] for n in range(24)]
    assert px(render_image(tl, start - 0.01, px_per_mm=K), (125, 25)) == WHITE
    # The circle has the configured radius.
    img = render_image(tl, start + 0.001, px_per_mm=K)
    assert px(img, (125 + 6.0, 25)) == RED and px(img, (125 + 7.0, 25)) == WHITE


@pytest.mark.parametrize("screen", [Screen(1920, 1080, 527, 296), Screen(2560, 1600, 286, 179, 2.0),
                                    Screen.from_density(4.0)])
def test_calibration_picture_measures_true_by_its_pixels(tmp_path, screen):
    config = DisplayConfig(screen=screen)
    k = screen.px_per_mm
    m = measure_calibration(png(calibration_timeline(config), 0, tmp_path, k=k), k)
    assert m["square_mm"] == pytest.approx(100.0, abs=1 / k)
    assert m["card_mm"] == pytest.approx(85.60, abs=1 / k)
    # 151 ticks, all alike: thin ones one pixel, every tenth two; evenly spaced to a pixel.
    assert m["ticks"] == 151 and m["ruler_mm"] == pytest.approx(150.0, abs=1 / k)
    assert m["tick_px"] == [2 if i % 10 == 0 else 1 for i in range(151)]
    assert all(abs(s - 1.0) <= 1 / k + 1e-9 for s in m["spacing_mm"])


def test_figure_puts_the_white_screen_below_every_shape():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    tl = calibration_timeline(CFG)
    ax = figure(tl, 0)
    background = ax.patches[0]
    assert background.get_facecolor()[:3] == (1.0, 1.0, 1.0)
    assert all(p.get_zorder() > background.get_zorder() for p in ax.patches[1:])
    ax.figure.canvas.draw()
    pixels = np.asarray(ax.figure.canvas.buffer_rgba())[..., :3]
    # The square's first shape shows: black pixels exist where the square's left side is drawn.
    assert (pixels.reshape(-1, 3) == 0).all(axis=1).sum() > 100
    plt.close(ax.figure)


@pytest.mark.parametrize("dpi", [72, 100])
def test_figure_shows_lines_thinner_than_its_pixels(dpi):
    """The calibration view in a notebook figure (about 1.5 figure px per mm, its lines 0.5 mm):
    every side of the square and of the card, and the ruler's base line, are drawn, not snapped away."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    ax = figure(calibration_timeline(CFG), 0)
    ax.figure.set_dpi(dpi)
    ax.figure.canvas.draw()
    pixels = np.asarray(ax.figure.canvas.buffer_rgba())[..., :3].astype(int)
    height = pixels.shape[0]

    def darkest_across(a, b):
        """The darkest pixel on a short segment across the line through the mm points a, b."""
        (x0, y0), (x1, y1) = ax.transData.transform([a, b])
        xs, ys = np.linspace(x0, x1, 9).round().astype(int), np.linspace(y0, y1, 9).round().astype(int)
        return pixels[height - 1 - ys, xs].sum(axis=1).min()

    square = [((60, 8), (60, 12)), ((60, 108), (60, 112)), ((8, 60), (12, 60)), ((108, 60), (112, 60))]
    card = [((160, 8), (160, 12)), ((160, 62), (160, 66)), ((118, 35), (122, 35)), ((203.6, 35), (207.6, 35))]
    ruler = [((85, 128), (85, 132))]
    assert [darkest_across(a, b) < 3 * 128 for a, b in square + card + ruler] == [True] * 9
    plt.close(ax.figure)


def test_figure_draws_items_in_mm():
    import matplotlib
    matplotlib.use("Agg")
    inst, plan = corridor()
    tl = timeline(inst, plan, CFG, 3)
    ax = figure(tl, 5.8)
    assert ax.get_xlim() == (0, 250) and ax.get_ylim() == (100, 0)
    assert len(ax.patches) >= len(_joined(scene_at(tl, 5.8)))   # a wall's pieces drawn as one
    import matplotlib.pyplot as plt
    plt.close(ax.figure)


def test_render_shapes_without_a_timeline_needs_a_size():
    shapes = [Polygon(((0, 0), (4, 0), (4, 4)), RED), Polyline(((0, 9), (10, 9)), BLUE, 2), Circle((8, 3), 1, BLACK)]
    img = render_image(shapes, px_per_mm=10, size_mm=(10, 10))
    assert img.getpixel((35, 5)) == RED and img.getpixel((5, 35)) == WHITE
    assert img.getpixel((50, 90)) == BLUE and img.getpixel((80, 30)) == BLACK
    with pytest.raises(TypeError, match="size_mm"):
        render_image(shapes, px_per_mm=10)


def test_figure_draws_a_wall_of_overlapping_pieces_evenly():
    """A wall is a piece per tile side, each overlapping the next by the wall's width: in a figure
    the overlaps look like the rest of the line (antialiased patches drawn twice there would darken
    into a dot at every tile), and a piece off the line or of another color stays its own."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    pieces = [Polyline(((0.0, 50.0), (51.0, 50.0)), BLACK, 2.0), Polyline(((49.0, 50.0), (101.0, 50.0)), BLACK, 2.0)]
    fig, ax = plt.subplots(figsize=(2, 2), dpi=100)
    figure(pieces, 0, ax=ax, size_mm=(100, 100))
    fig.canvas.draw()
    red = np.asarray(fig.canvas.buffer_rgba())[..., 0].astype(int)
    (inside, y), (overlap, _) = ax.transData.transform([(30, 50), (50, 50)])
    row = red.shape[0] - 1 - round(y)                   # the line's rows only: a tick label may sit below x = 50
    near = slice(row - 8, row + 9)
    assert (red[near, int(inside)] == red[near, int(overlap)]).all() and red[row, int(inside)] < 128
    plt.close(fig)
    assert _joined(pieces) == [Polyline(((0.0, 50.0), (101.0, 50.0)), BLACK, 2.0)]
    apart = [pieces[0], Polyline(((52.0, 50.0), (60.0, 50.0)), BLACK, 2.0), Polyline(((60.0, 50.0), (70.0, 50.0)), RED, 2.0)]
    assert _joined(apart) == apart
