# A fault plan for the demonstrator (emulator --faults FILE, or roslaunch ... faults:=FILE):
# what a plant survives. The order list still completes, later; nothing is lost or made twice.
#   roslaunch production_control demonstrator.launch faults:=$(rospack find emulator)/../../../models/demonstrator/faults.yaml
faults:
  # the first CNC machine breaks down for a minute while it machines its second workpiece: the
  # job pauses, and resumes after the repair
  - {at: 7, device: cnc_1, fault: breakdown, duration: 60}
  # an AGV's drive fails for half a minute: it takes its commands and does not move
  - {at: 70, device: agv_2, fault: drive_failure, duration: 30}
  # the presence sensor at the first unloading stop sticks on for the rest of the run: the
  # unloader goes by the stop's own state (holding the carrier it expects), so it carries on
  - {at: 5, device: pnf_sensor_1, fault: stuck_on}
