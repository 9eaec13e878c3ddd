"""The course's Jupyter kernel: IPython's, reporting a language_info that does not depend on the machine.

JupyterLab copies the kernel's ``language_info`` into a notebook's metadata when the kernel
connects, and marks the notebook modified (and autosaves it) unless the stored value is equal.
IPython's own includes the exact Python version (``3.11.7``), which differs between machines, so
no stored value could match everywhere. This kernel reports the major version only (``"3"``),
everything else as IPython does; the notebooks store :data:`LANGUAGE_INFO` (``make notebooks``
writes it, ``tests/test_notebooks.py`` checks it) and so open unmodified. The exact version is
still in the kernel's banner and in ``sys.version``.

``make lab`` / ``make test`` select it for the venv's kernels with
``.venv/etc/ipython/ipython_kernel_config.json`` (``{"IPKernelApp": {"kernel_class": ...}}``).
"""

from __future__ import annotations

import sys

from ipykernel.ipkernel import IPythonKernel

#: What the kernel reports and the committed notebooks store.
LANGUAGE_INFO = {**IPythonKernel.language_info, "version": str(sys.version_info.major)}


class Kernel(IPythonKernel):
    """IPython's kernel with :data:`LANGUAGE_INFO`."""

    language_info = LANGUAGE_INFO
