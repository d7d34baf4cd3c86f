# An array of transforms with a certain reference frame (the definition of tf2_msgs/msg/TFMessage).
geometry_msgs/TransformStamped[] transforms
