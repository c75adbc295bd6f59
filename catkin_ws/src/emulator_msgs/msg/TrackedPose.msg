# One AGV as an external localization system (a ceiling camera tracking its LEDs) saw it.
string agv                                # the AGV device's name
geometry_msgs/PoseWithCovariance pose     # in the header's frame (world), the tracker's calibration included
