"""cadgen.synthesis: straight-line and path synthesis of four-bars, from a ``[synthesis]`` spec to
verified schema-1 design data. The methods (``line``: nonlinear programming for a straight
line, ``points``: path generation through points, ``rau``: Rau's approximate-Cardan four-bar,
``ball``: Ball's-point lines, ``positions``: infinitely close positions) sit on one module of
shared batch kernels (``kernels``: batch poses, zone widths, tracer fits, constraint values;
it imports no method); the spec side parses specs (``spec``), runs a method (``run``) and writes
and verifies the design by re-analysis (``output``); ``requirements`` runs the multi-start and
meets the spec's requirements (straightness basis with joint play, the plate: placement, the
binding requirement and the best compromise), ``diagnose`` says which constraint stopped a
search; ``nomogram`` draws construction tables and turns a chart point back into a design. The stage sits beside hardware: it may import
standards, kinematics, design, analysis and the ground floor (errors, fileio, planar,
tolerances, limits, version); never a part builder, the hardware layout or a CAD or mesh
library. Note: ``cadgen.synthesis.rau`` and ``cadgen.synthesis.positions`` name the re-exported
functions; reach those modules with ``from cadgen.synthesis.rau import ...``.
"""
from .ball import BallResult, ball_search, ball_tracer
from .line import LineProblem, LineResult, measure_line, optimize_line
from .nomogram import make_chart, synth_from_nomogram
from .output import Outcome, dump_design
from .points import PointsProblem, optimize_points
from .positions import PositionsResult, positions
from .rau import RauResult, rau
from .run import synthesize
from .spec import Spec, load_spec, spec_from_dict

__all__ = ["synthesize", "load_spec", "spec_from_dict", "dump_design", "Spec", "Outcome",
           "LineProblem", "LineResult", "optimize_line", "measure_line",
           "PointsProblem", "optimize_points", "rau", "RauResult", "ball_tracer", "ball_search",
           "BallResult", "positions", "PositionsResult", "make_chart", "synth_from_nomogram"]
