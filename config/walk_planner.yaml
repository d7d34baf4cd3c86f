# walk_planner parameters; equal to the defaults declared by the node (a test checks it).
# Units and ranges: README.md, "Parameters", or `ros2 param describe`.
walk_planner:
  ros__parameters:
    # MPC (read-only at run time, except the three cost weights)
    sample_period: 0.1
    horizon_samples: 30
    com_height: 0.22
    gravity: 9.81
    step_duration: 0.5
    double_support_ratio: 0.1
    foot_length: 0.09
    foot_width: 0.05
    foot_separation: 0.1
    max_foot_speed_x: 1.0
    max_foot_speed_y: 1.0
    max_step_length: 0.2
    max_step_width: 0.25
    jerk_weight: 1.0e-06
    velocity_weight: 1.0
    zmp_weight: 10.0
    mean_velocity_window: 0.0
    instant_velocity_weight: 0.0
    footstep_weight: 1000.0
    recovery_footstep_weight: 2.0
    recovery_time: 1.0
    recovery_step_timings: 4
    solver_method: active_set
    solver_eps_abs: 1.0e-08
    solver_max_iter: 60
    solver_active_set_max_iter: 300
    # command limits (changeable at run time)
    max_forward: 0.1
    max_lateral: 0.05
    max_yaw_rate: 0.4
    max_linear_acceleration: 0.5
    max_yaw_acceleration: 1.0
    dead_band_linear: 0.005
    dead_band_yaw: 0.01
    cmd_vel_timeout: 0.5
    # node
    world_frame: 'odom'
    stance_width: 0.1
    cmd_vel_stamped: false
    state_feedback: true
    feedback_gain: 0.3
    feedback_velocity_gain: 0.3
    push_threshold: 0.0
    push_gain: 0.0
    feedback_bias_time: 0.3
    innovation_bound: 0.003
    replan_rate: 0.0
    measurement_timeout: 0.2
    publish_markers: true
    odometry_rate: 100.0
    odometry_frame: odom
    base_frame: body_link
    publish_tf: true
    tf_soles: false
    odometry_imu_yaw: true
    # robot (for state feedback)
    left_leg_joints: ['l_hip_yaw', 'l_hip_roll', 'l_hip_pitch', 'l_knee', 'l_ank_pitch', 'l_ank_roll']
    right_leg_joints: ['r_hip_yaw', 'r_hip_roll', 'r_hip_pitch', 'r_knee', 'r_ank_pitch', 'r_ank_roll']
    left_sole_frame: 'l_sole'
    right_sole_frame: 'r_sole'
    robot_description_file: ''
    robot_description_wait: 0.0
    autostart: true
