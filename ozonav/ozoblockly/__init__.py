"""OzoBlockly programs for Ozobot Evo, generated as ``.ozocode`` (Blockly workspace XML).

Two ways of making robots execute a plan, so the course can compare them:

* **ESO-OzoNav** (thesis Algorithms 4-5, section 4.3.2): every robot runs the same short program
  that follows the line the screen animates under it and sets its speed from the line's color.
  The robot knows nothing about the plan. :func:`eso_ozonav_program`.
* **Memorized paths** (Barták et al.): each robot gets its own program, a list of
  follow-to-next-intersection / pick-direction / rotate / wait steps on a printed line grid,
  started for all robots at once by a 300 ms red flash of the screen. :func:`memorized_program`,
  :func:`export_plan`.

Programs are built as :mod:`xml.etree` trees from the block names in the Ozobot facts and written
deterministically (same input, same bytes). Every integer an Ozobot program holds must lie in
-127..127, so speeds are checked against 1..127 and long waits are split into several delays.

``python -m ozonav.ozoblockly`` writes the committed ``ozoblockly/*.ozocode`` files.

>>> program = eso_ozonav_program()
>>> block_counts(program)["system_set_lf_speed"]
1
>>> memorized_steps([(0, 0), (1, 0), (1, 0), (1, 1)])
[Step(action='forward', time=0, count=1), Step(action='wait', time=1, count=1), Step(action='right', time=2, count=1)]
"""

from .blocks import BLOCKLY_XMLNS, COLOR_VALUES, OZOBOT_MAX_INT, block_counts, ozobot_int, read_ozocode, to_ozocode, write_ozocode
from .eso import (COMMITTED_FILES, LINE_FLAG, SPEED_FUNCTION, THESIS_SPEEDS, WAY_BLOCK, checked_speeds, default_speeds,
                  eso_ozonav_program, write_programs)
from .memorized import Step, export_plan, heading_at_start, line_grid_timeline, memorized_program, memorized_steps

__all__ = ["THESIS_SPEEDS", "WAY_BLOCK", "Step", "eso_ozonav_program", "memorized_steps", "memorized_program",
           "heading_at_start", "export_plan", "line_grid_timeline", "to_ozocode", "write_ozocode", "read_ozocode",
           "block_counts", "checked_speeds", "ozobot_int", "write_programs", "default_speeds",
           "COMMITTED_FILES", "BLOCKLY_XMLNS", "COLOR_VALUES", "OZOBOT_MAX_INT", "SPEED_FUNCTION", "LINE_FLAG"]
