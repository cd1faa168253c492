# DexTAR with motor friction (fuzz seed; DESIGN.md §3; thesis tables 3-5, 7, 21-25). SI units; interference angles in degrees.
name: dextar
geometry:
  proximal_1: 0.230     # l1, O1 to A1 [m]
  distal_2: 0.230       # l2, A1 to C [m]
  proximal_3: 0.230     # l3, O2 to A2 [m]
  distal_4: 0.230       # l4, A2 to C [m]
  base_distance: 0.275  # d, O1 to O2 [m]
links:                  # mass [kg], centre of mass in the link frame [m], inertia about it [kg m^2]
  proximal_1: {mass: 0.838, com_x: 0.09163, com_y: 0.0, inertia_zz: 0.00694}
  distal_2: {mass: 0.43309048, com_x: 0.09860, com_y: 0.0, inertia_zz: 0.00306266}
  proximal_3: {mass: 0.838, com_x: 0.09163, com_y: 0.0, inertia_zz: 0.00694}
  distal_4: {mass: 0.51444, com_x: 0.12294, com_y: 0.00011, inertia_zz: 0.00423}
rotor_inertia: 0.0      # added to each actuated joint [kg m^2]; not in the thesis
peak_torque: 60.6       # drive saturation [N m]
working_modes: ["--", "-+", "+-", "++"]
interference:
  link_width: 0.040              # [m]
  min_proximal_gap: 0.040        # proximal link axes at least this far apart [m]
  distal_angle_min_deg: 35       # full constraints
  distal_angle_max_deg: 145
  restricted_angle_min_deg: 18   # [18, 35) and (145, 162] only with the restricted constraints
  restricted_angle_max_deg: 162
constraints:            # velocity [rad/s], accelerations [rad/s^2], jerk [rad/s^3], torque [N m]
  planning: {max_velocity: 52, max_acceleration_kinematic: 220, max_acceleration_dynamic: 500, max_jerk: 60000, max_torque: 20}
  robot: {max_velocity: 52, max_acceleration_kinematic: 240, max_acceleration_dynamic: 1000, max_jerk: 60000, max_torque: 22}
  restricted: {max_velocity: 52, max_acceleration_kinematic: 10, max_acceleration_dynamic: 10, max_jerk: 60000, max_torque: 1}
friction:                # identified drives (example values) [N m s/rad], [N m], [rad/s]
  viscous: [0.05, 0.04]
  coulomb: 0.3
  coulomb_velocity: 0.02
