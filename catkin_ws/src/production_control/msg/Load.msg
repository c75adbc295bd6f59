# What an AGV carries: workpieces laid out on its top plate, as the loading robot placed them.
string agv
string workpiece_type
string[] workpieces            # names, as the grippers reported them
string[] order_ids
geometry_msgs/Pose[] slots     # where each lies, in the AGV's frame (its localizer's pose)
