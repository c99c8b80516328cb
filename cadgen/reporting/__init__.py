"""The report stage: one self-contained HTML page of a design and its SVG animation.

It knows how to show a design: the mechanism with its instantaneous kinematic geometry over a
crank slider, the 3D assembly from the built meshes, the motion charts, the build and check
verdicts and the BOM. It runs build and check first, then computes every number of the page in
Python (``data``), draws the charts (``charts``), writes the HTML with its inlined assets and CSP
(``html``) and the SMIL animation (``animation``). It may import validation, export, hardware,
analysis, design, kinematics and the ground floor; only ``cadgen.commands`` imports it.
"""
from __future__ import annotations

from .animation import animation_svg
from .charts import Chart
from .data import (MESH_TOLERANCE_MM, body_motions, collect, decimate, geometry_data, mesh_data,
                   read_stl, simplify, slider_poses)
from .escape import esc, json_for_script
from .html import render_html, three_classic_script
from .render import ReportResult, write_report

__all__ = ["MESH_TOLERANCE_MM", "Chart", "ReportResult", "animation_svg", "body_motions", "collect",
           "decimate", "esc", "geometry_data", "json_for_script", "mesh_data", "read_stl",
           "render_html", "simplify", "slider_poses", "three_classic_script", "write_report"]
