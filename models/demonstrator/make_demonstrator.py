#!/usr/bin/env python3
"""The paper's demonstrator plant (its section 3 and figure 1) at realistic scale, from one
definition, into two files:

- `demonstrator.yaml`, the emulator's scene: two CNC cells (machine, turntable with two boxes,
  camera over the robot-side box, loading robot), buffer and task areas on the floor, three
  AGVs (each guarded by a safety laser scanner), two unloading robots at the power-and-free
  (PnF) conveyor's loading stops, the overhead PnF loop with carriers, stops and presence
  sensors, and the floor map;
- `stations.yaml`, what the production controllers are configured with, as a plant's
  engineering data would be: names of devices and areas, and taught robot poses (in each
  robot's base frame). The controllers never read the scene.

Flow (left to right): CNC machine -> box on the turntable -> turn -> vision locates -> loading
robot places in a layout on a docked AGV -> AGV to an unloading task area -> unloading robot
hangs the workpiece on a carrier's hook at a PnF stop -> the PnF controller releases the filled
carrier. Re-run after a change: python3 models/demonstrator/make_demonstrator.py
"""
import math
import os

import yaml

HERE = os.path.dirname(os.path.abspath(__file__))
PI = 3.14159265

# --- dimensions (m) -------------------------------------------------------------------------
PEDESTAL = 0.5            # robot bases stand on 0.5 m pedestals
TURNTABLE_Z = 0.5         # top of the turntable; box floors 1 cm above
TRACK_Z = 1.6             # the overhead PnF track: hooks at 0.8 m, in the unloaders' reach
CARRIER_DROP = 0.5        # carrier below its trolley
HOOK_DROP = 0.3           # hooks below the carrier's centre
HOOK_PIN = 0.12           # the hook pin out of the carrier's face, towards the unloading robots
# where a workpiece is hung on it: the robot's wrist (3.2 cm radius) and
# the workpiece (the bent tube reaches 7.4 cm from its origin) clear the face
HANG_OUT = 0.085
AGV_PLATE_Z = 0.31        # the AGVs' top plates (0.01 clearance + 0.3 body)

CELLS = [  # the CNC cells, at the far left: cell name, y
    ("1", 2.0),
    ("2", -2.0),
]
UNLOADERS = [  # robots at the PnF loading stops: name suffix, y
    ("1", 1.0),
    ("2", -1.0),
]
CELL_X = -6.0        # turntable axis
UNLOAD_X = 4.0       # unloading robots' bases
TRACK_X = UNLOAD_X + 0.6  # the loop's leg past the unloading robots, clear of their home pose
# the buffers along the floor's edge, out of the aisles the trips take: the planner knows the
# static floor only, so an AGV parked in a buffer on a route would block it for good
BUFFERS = [("buffer_1", -1.5, 4.0), ("buffer_2", 0.0, 4.0), ("buffer_3", 1.5, 4.0)]
AGVS = ["agv_1", "agv_2", "agv_3"]
TYPES = ["bent_tube", "bracket", "plate"]


def xyz(*v):
    return [round(float(x), 4) for x in v]


def pose(x, y, z, yaw=0.0, rpy=None):
    p = {"xyz": xyz(x, y, z)}
    if rpy is not None:
        p["rpy"] = xyz(*rpy)
    elif yaw:
        p["rpy"] = xyz(0, 0, yaw)
    return p


def box_entity(name, x, y, z, size, color, **more):
    e = {"name": name, "pose": pose(x, y, z), "shapes": [{"box": xyz(*size)}], "tags": {"color": color}}
    e.update(more)
    return e


def region(name, x, y, yaw, kind):
    return {"name": name, "pose": pose(x, y, 0.002, yaw), "size": [1.2, 0.9, 0.004],
            "tags": {"kind": kind, "color": "yellow" if kind == "buffer" else "green"}}


HOME = [0, -1.5708, 1.5708, -1.5708, -1.5708, 0]


def robot(name, x, y, yaw, urdf, port, ignore):
    return {"type": "robot", "name": name, "pose": pose(x, y, PEDESTAL, yaw),
            "params": {"urdf": "../robots/%s.urdf" % urdf, "udp_port": port,
                       "initial": HOME, "ignore_collisions": ignore,
                       "grasp_size": [0.06, 0.06, 0.06],
                       # four arms from one Python motion-control process on a shared machine:
                       # 200 ms before a protective stop, not a real controller's few cycles
                       "watchdog_timeout": 0.2,
                       "udp_address": "0.0.0.0"}}  # a robot listens on its host's interfaces


def to_base(base_xy, yaw, p):
    """A world point in a robot's base frame (bases are level, yawed by `yaw`)."""
    dx, dy = p[0] - base_xy[0], p[1] - base_xy[1]
    c, s = math.cos(-yaw), math.sin(-yaw)
    return xyz(c * dx - s * dy, s * dx + c * dy, p[2] - PEDESTAL)


def build():
    entities = [box_entity("floor", 0, 0, -0.05, (18, 10, 0.1), "grey")]
    regions, devices = [], []
    stations = {"cells": [], "unloaders": [], "agvs": AGVS, "buffers": [b[0] for b in BUFFERS],
                "types": TYPES, "pnf": {"chain": "pnf", "stops_in_flow_order": []}}
    # --- CNC cells: machine (far left), turntable, camera, loading robot, AGV task area --------
    for n, y in CELLS:
        tt = "tt_%s" % n
        box_cnc = (CELL_X - 0.35, y)      # the turntable is turned half round: box_a to the CNC
        box_robot = (CELL_X + 0.35, y)
        entities.append(box_entity("cnc_%s_housing" % n, CELL_X - 0.95, y, 0.6, (0.6, 0.8, 1.2), "white"))
        entities.append({"name": "%s_stand" % tt, "pose": pose(CELL_X, y, 0.23),
                         "shapes": [{"cylinder": {"radius": 0.1, "length": 0.46}}], "tags": {"color": "darkgrey"}})
        devices.append({"type": "cnc_machine", "name": "cnc_%s" % n, "pose": pose(box_cnc[0], y, 0.85),
                        "params": {"machining_time": 4.0, "types": TYPES}})
        devices.append({"type": "turntable", "name": tt, "pose": pose(CELL_X, y, TURNTABLE_Z, PI),
                        "params": {"radius": 0.35, "box_size": [0.3, 0.3, 0.15], "speed": 1.0}})
        devices.append({"type": "vision_system", "name": "cam_%s" % n,
                        "pose": pose(box_robot[0], y, 1.3, rpy=(PI, 0, 0)),
                        "params": {"fov_h_deg": 40, "fov_v_deg": 40, "far": 1.2}})
        # the loading robot beside the robot-side box; its AGV stands on the aisle side
        rx, ry = CELL_X + 0.85, y
        side = -1 if y > 0 else 1                  # towards the middle aisle
        robot_name = "loader_%s" % n
        entities.append(box_entity("%s_pedestal" % robot_name, rx, ry, PEDESTAL / 2, (0.2, 0.2, PEDESTAL), "darkgrey"))
        devices.append(robot(robot_name, rx, ry, 0.0, "arm5_finger_gripper", 50100 + int(n),
                             ["%s_pedestal" % robot_name]))
        task = "task_load_%s" % n
        agv_y = ry + side * 0.6
        regions.append(region(task, rx, agv_y, 0.0, "task"))
        # taught: the robot-side box's floor centre, and layout slots on the docked AGV's plate
        slots = [to_base((rx, ry), 0.0, (rx + dx, agv_y, AGV_PLATE_Z)) for dx in (-0.12, 0.12)]
        stations["cells"].append({
            "name": "cell_%s" % n, "cnc": "cnc_%s" % n, "turntable": tt, "camera": "cam_%s" % n,
            "robot": robot_name, "robot_base": xyz(rx, ry, PEDESTAL, 0.0), "task_area": task,
            "box_at_robot_base": to_base((rx, ry), 0.0, (box_robot[0], y, TURNTABLE_Z + 0.01)),
            "layout_slots_base": slots})
    # --- the middle: buffer areas, AGVs parked in them -------------------------------------
    for name, x, y in BUFFERS:
        regions.append(region(name, x, y, 0.0, "buffer"))
    for agv, (bname, x, y) in zip(AGVS, BUFFERS):
        devices.append({"type": "agv", "name": agv, "pose": pose(x, y, 0.0),
                        "params": {"max_speed": [1.0, 0.5, 1.0], "max_accel": [0.5, 0.5, 1.0], "cmd_timeout": 0.5,
                                   "color": "orange"}})
        # its safety scanner on its nose, at 20 Hz: something 0.1 m ahead stops it, 0.4 m ahead
        # slows it to 0.2 m/s; both fields grow with speed (0.5 s of travel), as on a real AGV
        # (not in phase: each scans in its own frame of the five in its period)
        devices.append({"type": "laser_scanner", "name": agv + "_safety", "rate": 20,
                        "phase": round(0.01 * AGVS.index(agv), 3), "pose": pose(0.46, 0.0, 0.2),
                        "params": {"guards": agv, "beams": 271, "protective_field": [0.1, 0.7],
                                   "warning_field": [0.4, 0.8], "warning_speed": 0.2, "field_growth": 0.5}})
    # --- the PnF conveyor: a loop at the far right, its first leg past the unloading robots ----
    # The track's arc length s starts at its first point, written in the middle of the first leg
    # (y = 0) so that s is exact there, and runs in the direction of the points (+y on the first
    # leg); the four corners are rounded, each taking 2r of straight and giving a quarter circle.
    loop = [[TRACK_X, 0.0, TRACK_Z], [TRACK_X, 3.5, TRACK_Z], [7.5, 3.5, TRACK_Z], [7.5, -3.5, TRACK_Z],
            [TRACK_X, -3.5, TRACK_Z]]
    radius = 0.5
    length = 2 * ((loop[2][1] - loop[3][1]) + (loop[2][0] - loop[1][0])) - 4 * (2 * radius - math.pi * radius / 2)

    def first_leg_s(y):
        return round((y - loop[0][1]) % length, 4)

    trolley_length, hook_along = 0.5, -0.06
    # one a little before each loading stop, the rest queued before the first (upstream) one
    upstream = first_leg_s(min(y for _, y in UNLOADERS))
    downstream = first_leg_s(max(y for _, y in UNLOADERS))
    fronts = [downstream - 0.4, upstream - 0.4] + [upstream - 1.6 - 1.2 * k for k in range(6)]
    trolleys = [{"name": "trolley_%d" % k, "at": round(f % length, 3)} for k, f in enumerate(fronts)]
    devices.append({"type": "pnf_chain", "name": "pnf", "params": {
        "speed": 0.4, "dog_pitch": 1.2, "trolley_length": trolley_length,
        "track": {"corner_radius": radius, "segments": [{"name": "loop", "closed": True, "points": loop}]},
        "trolleys": trolleys,
        "carrier": [{"box": [0.4, 0.05, 0.6]}], "carrier_offset": [0, 0, -CARRIER_DROP],
        "hooks": [[hook_along, 0.025, -HOOK_DROP]], "hook_pin_length": HOOK_PIN}})
    for n, y in sorted(UNLOADERS, key=lambda u: u[1]):  # in the direction of flow (+y)
        stop_s = round(first_leg_s(y), 3)
        stations["pnf"]["stops_in_flow_order"].append("pnf_stop_%s" % n)
        # a trolley held at the stop has its front at the beam: its hook is this far back
        hook_y = y - trolley_length / 2 + hook_along
        # the sensor's zone runs forward from its `at`: it covers the trolley held at the beam
        devices.append({"type": "pnf_presence_sensor", "name": "pnf_sensor_%s" % n,
                        "params": {"chain": "pnf", "at": round(stop_s - trolley_length - 0.05, 3), "length": 0.6}})
        devices.append({"type": "pnf_stop", "name": "pnf_stop_%s" % n,
                        "params": {"chain": "pnf", "at": stop_s, "sensor": "pnf_sensor_%s" % n}})
        rx, ry = UNLOAD_X, hook_y
        robot_name = "unloader_%s" % n
        entities.append(box_entity("%s_pedestal" % robot_name, rx, ry, PEDESTAL / 2, (0.2, 0.2, PEDESTAL), "darkgrey"))
        devices.append(robot(robot_name, rx, ry, PI, "arm5_finger_gripper", 50110 + int(n),
                             ["%s_pedestal" % robot_name]))
        task = "task_unload_%s" % n
        # the AGV stands beside the robot (on the side away from the other station), as at
        # the loaders: the arm turns to it rather than folding over its back
        side = 1 if y > 0 else -1
        agv_y = ry + side * 0.6
        regions.append(region(task, rx, agv_y, 0.0, "task"))
        hook = (TRACK_X - 0.025 - HANG_OUT, hook_y, TRACK_Z - CARRIER_DROP - HOOK_DROP)  # on the pin, off the face
        slots = [to_base((rx, ry), PI, (rx + dx, agv_y, AGV_PLATE_Z)) for dx in (-0.12, 0.12)]
        stations["unloaders"].append({"name": "unload_%s" % n, "robot": robot_name,
                                      "robot_base": xyz(rx, ry, PEDESTAL, PI), "task_area": task,
                                      "stop": "pnf_stop_%s" % n, "sensor": "pnf_sensor_%s" % n,
                                      "hook_base": to_base((rx, ry), PI, hook), "agv_slots_base": slots})
    # pictures of the run, as the paper's figure 1 (from the front left, raised) and from above
    devices.append({"type": "plant_camera", "name": "view", "params": {
        "eye": [-9.5, -8.5, 6.5], "target": [-0.5, 0.0, 0.5], "fov_deg": 42, "width": 800, "height": 450,
        "interval": 15.0}})
    devices.append({"type": "plant_camera", "name": "plan", "params": {
        "eye": [0, 0, 25], "target": [0, 0, 0], "projection": "orthographic", "ortho_width": 18.5,
        "width": 720, "height": 400, "interval": 15.0}})
    devices.append({"type": "floor_map", "name": "floor_map",
                    "params": {"resolution": 0.05, "bounds": [-8.5, -4.8, 8.5, 4.8]}})
    # clock_rate: the dozen production nodes need sim time to a tenth of a second, and rospy wakes
    # each of them (its clock thread and every thread sleeping on sim time) at every /clock: at 10
    # a second instead of 20 the free-mode run took 12.0 s instead of 14.3 s (test/bench/README.md)
    scene = {
        "scene": {"name": "demonstrator", "frame_rate": 100, "substeps": 5, "tf_rate": 20, "clock_rate": 10, "seed": 1},
        "include": ["../workpieces/types.yaml"],
        "entities": entities, "regions": regions, "devices": devices,
    }
    return scene, stations


def main():
    scene, stations = build()
    head = "# Generated by make_demonstrator.py: edit that, not this.\n"
    with open(os.path.join(HERE, "demonstrator.yaml"), "w") as f:
        f.write(head + "# The paper's demonstrator plant. "
                "rosrun emulator emulator models/demonstrator/demonstrator.yaml --start-master\n")
        yaml.safe_dump(scene, f, sort_keys=False, default_flow_style=None, width=120)
    with open(os.path.join(HERE, "stations.yaml"), "w") as f:
        f.write(head + "# What the production controllers know of the plant: devices, areas, "
                "taught poses (robot base frames).\n")
        yaml.safe_dump(stations, f, sort_keys=False, default_flow_style=None, width=120)
    print("wrote demonstrator.yaml and stations.yaml")


if __name__ == "__main__":
    main()
