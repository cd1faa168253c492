# Obstacles of thesis move 4 (tables 17-19): from (-180, 300) mm to (180, 300) mm. The thesis's
# obstacle coordinates were lost with its figures; this set is ours (DESIGN.md §4).
# - "post" sits on the straight line y = 300 mm at x = 0, so the straight-line move is impossible;
# - "bar" (a turned box) and "wedge" (a triangle) narrow the way around the post above and below;
# - both ends stay reachable: the start is 145 mm and the goal 145 mm from the post's edge, and far
#   from the other two.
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
  - name: post
    circle: {centre: [0.0, 0.300], radius: 0.025}
  - name: bar
    box: {centre: [0.060, 0.400], size: [0.100, 0.020], angle_deg: 20}
  - name: wedge
    polygon: [[-0.110, 0.180], [-0.050, 0.180], [-0.080, 0.230]]
