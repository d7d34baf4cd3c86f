# leg_ik parameters; equal to the defaults declared by the node (a test checks it).
# The robot-specific part (joints, sole frames, URDF) is all here: another robot with
# the same leg structure works by changing it.
leg_ik:
  ros__parameters:
    servo_rate_hz: 200.0
    command_type: 'joint_trajectory'
    joint_order: ['l_hip_yaw', 'l_hip_roll', 'l_hip_pitch', 'l_knee', 'l_ank_pitch', 'l_ank_roll', 'r_hip_yaw', 'r_hip_roll', 'r_hip_pitch', 'r_knee', 'r_ank_pitch', 'r_ank_roll']
    left_leg_joints: ['l_hip_yaw', 'l_hip_roll', 'l_hip_pitch', 'l_knee', 'l_ank_pitch', 'l_ank_roll']
    right_leg_joints: ['r_hip_yaw', 'r_hip_roll', 'r_hip_pitch', 'r_knee', 'r_ank_pitch', 'r_ank_roll']
    left_sole_frame: 'l_sole'
    right_sole_frame: 'r_sole'
    robot_description_file: ''
    robot_description_wait: 0.0
    autostart: true
    com_height: 0.22
    stance_width: 0.1
    step_height: 0.02
    quick_step_height: 0.03
    quick_swing_duration: 0.35
    blend_time: 0.1
    com_iterations: 1
    plan_timeout: 1.5
    startup_ramp_time: 2.0
    startup_ramp_speed: 1.0
    startup_wait: 0.5
    # servo model: commands lead the servos' lag and hold against gravity
    servo_compensation: true
    servo_stiffness: 21.1
    servo_damping: 1.084
    servo_armature: 0.045
    servo_torque_limit: 5.0
    servo_tracking_gain: 0.0
    servo_tracking_filter_time: 0.0
    servo_tracking_lag: 0.0
    servo_tracking_damping: 0.5
    # balance feedback from imu/data
    balance_feedback: true
    balance_tilt_gain: 1.0
    balance_com_gain: 0.5
    balance_rate_time: 0.05
    balance_max_tilt: 0.3
    balance_swing_ramp: 0.0
    ground_slope: true
    com_gain: 0.1
    com_filter_time: 0.0
    heading_gain: 1.0
    imu_timeout: 0.1
