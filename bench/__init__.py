"""OzoNav benchmarks (``make bench`` runs ``python -m bench``).

Each benchmark is a module of this package with a ``main(argv) -> int`` function, listed in
:data:`bench.__main__.BENCHMARKS`: ``startup`` (a trivial ``ozonav solve`` against the bare
interpreter), ``solvers`` (optimal solvers on MovingAI instances) and ``display`` (the live
player's frame timing), among others. Results go to ``bench/results/``. Benchmarks
inform; the tests check behaviour and never depend on them.
"""
