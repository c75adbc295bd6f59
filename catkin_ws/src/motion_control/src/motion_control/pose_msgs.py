"""geometry_msgs poses and transforms as 4x4 matrices and back: the one home of this for the
motion controller and the production controllers."""
import numpy as np
from geometry_msgs.msg import Pose

from motion_control.interpolator import matrix_to_quaternion, quaternion_to_matrix


def pose_to_matrix(p):
    """4x4 of a geometry_msgs/Pose (its quaternion normalised)."""
    q = np.array([p.orientation.x, p.orientation.y, p.orientation.z, p.orientation.w])
    t = np.eye(4)
    t[:3, :3] = quaternion_to_matrix(q)[0]
    t[:3, 3] = [p.position.x, p.position.y, p.position.z]
    return t


def matrix_to_pose(t):
    """The geometry_msgs/Pose of a 4x4 (a half turn included)."""
    p = Pose()
    p.position.x, p.position.y, p.position.z = t[:3, 3]
    p.orientation.x, p.orientation.y, p.orientation.z, p.orientation.w = matrix_to_quaternion(t[:3, :3])[0]
    return p


def transform_to_matrix(tf):
    """4x4 of a geometry_msgs/TransformStamped."""
    t = np.eye(4)
    r = tf.transform.rotation
    t[:3, :3] = quaternion_to_matrix([r.x, r.y, r.z, r.w])[0]
    v = tf.transform.translation
    t[:3, 3] = [v.x, v.y, v.z]
    return t
