"""Studies: the long, regenerable measurements that the docs quote.

Each study is one module of the same shape (:mod:`studies._study`): a docstring that says what it
measures, a table ``STAGES`` of named stages, each a function of the parsed options, and
``main(argv)``.  ``python -m studies.<name> [STAGE ...] [--jobs J]`` runs the stages in order
(all of them when none is named); results go to ``docs/data`` (tables, JSON) and
``docs/figures`` (PNG), run folders to ``runs/<study>/``.  The Makefile calls them.
"""
