# Written by `python -m mpc_walking.tools.configure_robot`; every parameter not
# here keeps the node's default. Rules: docs/your_robot.md.
# walk_planner: the gait and the legs, derived from the URDF
walk_planner:
  ros__parameters:
    robot_description_file: 'package://mpc_walking/urdf/tall_kid.urdf'
    com_height: 0.27
    foot_length: 0.11
    foot_width: 0.06
    foot_separation: 0.13
    stance_width: 0.13
    base_frame: 'torso'
    left_leg_joints: ['left_hip_yaw_joint', 'left_hip_roll_joint', 'left_hip_pitch_joint', 'left_knee_joint', 'left_ankle_pitch_joint', 'left_ankle_roll_joint']
    right_leg_joints: ['right_hip_yaw_joint', 'right_hip_roll_joint', 'right_hip_pitch_joint', 'right_knee_joint', 'right_ankle_pitch_joint', 'right_ankle_roll_joint']
    left_sole_frame: 'left_foot_sole'
    right_sole_frame: 'right_foot_sole'
    max_step_length: 0.255
    max_step_width: 0.32
    max_forward: 0.125
    max_lateral: 0.065
# leg_ik: the legs, the standing pose, the swing and the servo model
leg_ik:
  ros__parameters:
    robot_description_file: 'package://mpc_walking/urdf/tall_kid.urdf'
    joint_order: ['left_hip_yaw_joint', 'left_hip_roll_joint', 'left_hip_pitch_joint', 'left_knee_joint', 'left_ankle_pitch_joint', 'left_ankle_roll_joint', 'right_hip_yaw_joint', 'right_hip_roll_joint', 'right_hip_pitch_joint', 'right_knee_joint', 'right_ankle_pitch_joint', 'right_ankle_roll_joint']
    left_leg_joints: ['left_hip_yaw_joint', 'left_hip_roll_joint', 'left_hip_pitch_joint', 'left_knee_joint', 'left_ankle_pitch_joint', 'left_ankle_roll_joint']
    right_leg_joints: ['right_hip_yaw_joint', 'right_hip_roll_joint', 'right_hip_pitch_joint', 'right_knee_joint', 'right_ankle_pitch_joint', 'right_ankle_roll_joint']
    left_sole_frame: 'left_foot_sole'
    right_sole_frame: 'right_foot_sole'
    com_height: 0.27
    stance_width: 0.13
    servo_stiffness: 40.0
    servo_damping: 1.6
    servo_armature: 0.08
    servo_torque_limit: 8.4
    servo_tracking_damping: 0.9
    step_height: 0.025
    quick_step_height: 0.04
# mujoco_sim: the simulated robot's servos (read by the simulation tools only)
mujoco_sim:
  ros__parameters:
    servo_kp: 40.0
    servo_damping: 1.6
    armature: 0.08
    frictionloss: 0.05
    servo_torque_limit: 8.4
