tool_radius: 0.005
links_must_clear: true
obstacles:
  - name: post
    circle: {centre: [0.1, 0.3], radius: 0.02}
  - box: {centre: [-0.1, 0.25], size: [0.04, 0.02], angle_deg: 30}
  - name: wedge
    polygon: [[0.0, 0.40], [0.05, 0.45], [-0.05, 0.45]]
