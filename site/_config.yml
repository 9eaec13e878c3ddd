# The course as a website (`make site`): Jupyter Book 1.x (Sphinx), built from the repository root
# with the notebooks' stored outputs (nothing is executed, nothing is fetched).
title: OzoNav, multi-agent path finding on Ozobots
author: the OzoNav course
only_build_toc_files: true
exclude_patterns: [".venv/*", "out/*", ".pytest_cache/*", "**/.ipynb_checkpoints", "tests/*", "bench/*", "ozonav/*"]
execute:
  execute_notebooks: "off"
html:
  use_repository_button: false
  use_issues_button: false
  use_edit_page_button: false
launch_buttons:
  notebook_interface: none
  binderhub_url: ""
  thebe: false
sphinx:
  config:
    html_show_copyright: false
    html_last_updated_fmt: ""
    myst_heading_anchors: 3
