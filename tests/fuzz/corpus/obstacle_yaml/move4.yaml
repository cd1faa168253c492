# Obstacles of thesis move 4 (tables 17-19): from (-180, 300) mm to (180, 300) mm. The thesis's
# obstacle coordinates were lost with its figures; this set is ours (DESIGN.md §4).
# - "wall", a thin upright box at x = 0 from y = 280 to 440 mm, cuts the Cartesian line and every
#   joint-space straight line from a start configuration to a goal candidate that passes above;
# - "floor", a disc at (0, -30) mm, cuts those that loop below the base (turn offsets of one turn);
# - so the straight-line move is impossible (as in the thesis), while the robot can still go
#   around between the wall and the base; start and goal stay 165 mm from the wall.
#
# Format (SI: metres; box angles in degrees, counter-clockwise from +x):
#   tool_radius: the tool is a disc of this radius about C that must clear every obstacle [m]
#   links_must_clear: when true, the four links (capsules of the robot's link width) must clear too
#   obstacles: a list; each entry has an optional unique name and exactly one shape:
#     circle:  {centre: [x, y], radius: r}
#     box:     {centre: [x, y], size: [width, height], angle_deg: a}   (full side lengths)
#     polygon: [[x, y], [x, y], [x, y], ...]                           (convex, either winding)
tool_radius: 0.010
links_must_clear: false
obstacles:
  - name: wall
    box: {centre: [0.0, 0.360], size: [0.030, 0.160], angle_deg: 0}
  - name: floor
    circle: {centre: [0.0, -0.030], radius: 0.040}
