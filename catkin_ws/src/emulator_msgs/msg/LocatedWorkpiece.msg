# A workpiece a vision system sees.
uint32 id
string type
string entity           # its tf frame
geometry_msgs/Pose pose # in the frame of the Locate reply's header
float32 visible_fraction # of its sample points the camera sees unoccluded
