# Mitsubishi RP-5AH (DESIGN.md §3, thesis 7.3.2): an industrial five-bar, elbows out (-+) only.
# Its dynamics are not published: DexTAR's links scaled by length (mass ~ l, inertia ~ m l^2).
# Interference limits and constraints are DexTAR's. SI units; interference angles in degrees.
name: rp5ah
geometry:
  proximal_1: 0.200
  distal_2: 0.260
  proximal_3: 0.200
  distal_4: 0.260
  base_distance: 0.170
links:
  proximal_1: {mass: 0.7287, com_x: 0.07968, com_y: 0.0, inertia_zz: 0.004563}
  distal_2: {mass: 0.4896, com_x: 0.1115, com_y: 0.0, inertia_zz: 0.004424}
  proximal_3: {mass: 0.7287, com_x: 0.07968, com_y: 0.0, inertia_zz: 0.004563}
  distal_4: {mass: 0.5815, com_x: 0.1390, com_y: 0.000124, inertia_zz: 0.006111}
rotor_inertia: 0.0
peak_torque: 60.6
working_modes: ["-+"]
interference:
  link_width: 0.040
  min_proximal_gap: 0.040
  distal_angle_min_deg: 35
  distal_angle_max_deg: 145
  restricted_angle_min_deg: 18
  restricted_angle_max_deg: 162
constraints:
  planning: {max_velocity: 52, max_acceleration_kinematic: 220, max_acceleration_dynamic: 500, max_jerk: 60000, max_torque: 20}
  robot: {max_velocity: 52, max_acceleration_kinematic: 240, max_acceleration_dynamic: 1000, max_jerk: 60000, max_torque: 22}
  restricted: {max_velocity: 52, max_acceleration_kinematic: 10, max_acceleration_dynamic: 10, max_jerk: 60000, max_torque: 1}
# Motor friction, optional (absent: none). Not published for this robot, so not given; a robot
# whose drives were identified adds, per motor (one number for both, or [motor 1, motor 2]):
# friction:
#   viscous: [0.05, 0.05]    # [N m s/rad], at most 100
#   coulomb: [0.3, 0.3]      # [N m], below constraints.robot.max_torque
#   coulomb_velocity: 0.01   # Coulomb torque = coulomb tanh(qd / this) [rad/s], in (0, 1]; optional
# The planners then hold the torque limits for the model's torque plus this friction, the
# simulated plant of fivebar-execd has it and its controller compensates it.
