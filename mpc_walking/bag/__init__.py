"""
MCAP bags in the ROS 2 profile: reading, writing, and the bag_record / bag_replay tools.

A runtime-free layer over the message packages; the walking nodes never import it.
"""
