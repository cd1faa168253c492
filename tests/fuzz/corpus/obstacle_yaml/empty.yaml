tool_radius: 0.0
obstacles: []
