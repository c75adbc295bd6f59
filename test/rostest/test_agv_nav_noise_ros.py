#!/usr/bin/python3
"""rostest: the navigation scenario with a noisy, late localizer (its own result file)."""
import rostest

from test_agv_nav_ros import AgvNavigation

if __name__ == "__main__":
    rostest.rosrun("emulator", "agv_navigation_noise", AgvNavigation)
