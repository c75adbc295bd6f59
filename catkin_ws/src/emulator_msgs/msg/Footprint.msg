# A rectangle on the floor (an AGV's footprint, or a cell someone holds): centre, heading, size (m).
geometry_msgs/Pose2D pose
float64 length
float64 width
