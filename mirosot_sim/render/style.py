"""Colours (RGB, 0-255) and drawing sizes of a frame.

Sizes are in pixels unless the name ends in ``_m`` (metres, scaled by the frame's px/m). Team
colours follow the paper's Figs. 17-19: home red, away blue (a scenario's ``colour`` names another
of :data:`COLOUR_NAMES`); the ball is the orange golf ball. Overlay colours are chosen apart from
each other, from the teams' and from the ball's: pink/light blue paths, yellow polygon, lime
deviated polygon, magenta margins, cyan trail.
"""

from __future__ import annotations

from mirosot_sim.teams import AWAY, HOME

RGB = tuple[int, int, int]

BACKGROUND: RGB = (12, 12, 14)
WALL: RGB = (120, 120, 130)
FIELD: RGB = (18, 84, 42)
GOAL: RGB = (44, 44, 50)
GOAL_TINT = 0.45
"""A goal pocket is drawn in its defending team's colour times this (dark, the ball shows)."""
LINE: RGB = (235, 235, 235)

TEAM: dict[str, RGB] = {HOME: (220, 30, 30), AWAY: (30, 70, 230)}
COLOUR_NAMES: dict[str, RGB] = {
    "red": (220, 30, 30),
    "blue": (30, 70, 230),
    "yellow": (230, 200, 20),
    "green": (40, 170, 60),
    "orange": (240, 120, 20),
    "purple": (150, 60, 200),
}
"""Team colours a scenario may name (``teams.home.colour``)."""
ROBOT_FRONT: RGB = (255, 255, 255)
ROBOT_LABEL: RGB = (255, 255, 255)
BALL: RGB = (255, 140, 0)
TRAIL: RGB = (40, 220, 235)

PATH: dict[str, RGB] = {HOME: (255, 150, 150), AWAY: (150, 185, 255)}
POLYGON: RGB = (235, 210, 60)
DEVIATED_POLYGON: RGB = (150, 255, 60)
MARGIN: RGB = (240, 80, 220)

HUD_BACKGROUND: RGB = (0, 0, 0)
HUD_TEXT: RGB = (235, 235, 235)
HUD_NOTE: RGB = (255, 220, 90)
"""The restart note (``penalty away: defenders_in_goal_area``)."""
LEGEND_BACKGROUND: RGB = (0, 0, 0)
LEGEND_TEXT: RGB = (200, 200, 200)

LINE_PX = 2
"""Width of the field's white lines."""
MARK_M = 0.01
"""Half size (m) of the cross drawn at the penalty and free-ball marks."""
CENTRE_SPOT_M = 0.004
"""Radius (m) of the centre spot."""
HEADING_PX = 2
"""Width of the heading line towards the middle of a robot's front face."""
HEADING_FROM = 0.2
"""Where the heading line starts at the least, ahead of the robot's centre (fraction of the
robot's size); further out when the id label needs the room (the line never crosses it)."""
LABEL_GAP_PX = 1.5
"""Clearance between the id label's bounding circle and the heading line."""
FRONT_STRIPE_M = 0.008
"""Depth (m) of the white stripe along a robot's front face."""
PATH_PX = 2
POLYGON_PX = 1
POLYGON_VERTEX_PX = 2
MARGIN_PX = 1
TRAIL_PX = 2
HUD_PX = 28
"""Height of the heads-up strip above the field."""
HUD_FONT_PX = 20
LEGEND_PX = 18
"""Height of the legend strip below the field (drawn when a path overlay or the trail is)."""
LEGEND_FONT_PX = 15
LEGEND_SWATCH_PX = 14
LABEL_FONT_PX = 16
"""Font size of the robot id drawn on each robot."""
BANNER_FONT_PX = 64
"""Title size of a goal, half-time or full-time card."""
BANNER_TEXT: RGB = (255, 220, 90)
BANNER_BACKGROUND: RGB = (0, 0, 0)
BANNER_ALPHA = 190
"""Opacity (0-255) of the card behind a banner."""
