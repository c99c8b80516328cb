"""Part families: one module per family, each ``make_<part>(spec) -> build123d.Part``.

Parts see plain frozen spec dataclasses only (never a solver or a design file).
"""
