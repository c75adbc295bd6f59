<!-- The demonstrator plant, emulated, with its production control, on one host: plant.launch
     (the emulator) and control.launch (the controllers).
       roslaunch production_control demonstrator.launch [orders:=FILE] [mode:=free|realtime]
                 [rate_factor:=X] [max_sim_time:=S] [out:=DIR] [bag:=true] [faults:=FILE]
     Free mode runs as fast as the controllers keep up: the emulator waits for the motion
     controller's and the driving path followers' cycles (lockstep, see the emulator's README). -->
<launch>
  <arg name="models" default="$(find emulator)/../../../models"/>
  <arg name="orders" default="$(arg models)/demonstrator/orders/short.yaml"/>
  <arg name="mode" default="free"/>
  <arg name="rate_factor" default="1"/>
  <arg name="max_sim_time" default="1800"/>
  <arg name="out" default="$(env PWD)/out/demonstrator"/>
  <arg name="monitor_required" default="true"/>
  <!-- a fault plan for the emulator (models/demonstrator/faults.yaml); "" for none -->
  <arg name="faults" default=""/>
  <!-- free mode's UDP lockstep endpoint (plant.launch): -1 for none -->
  <arg name="lockstep_port" default="0"/>
  <!-- bag:=true records /tf, the event log and the devices' state topics in OUT/run.bag -->
  <arg name="bag" default="false"/>
  <include file="$(find production_control)/launch/plant.launch">
    <arg name="models" value="$(arg models)"/><arg name="mode" value="$(arg mode)"/>
    <arg name="rate_factor" value="$(arg rate_factor)"/><arg name="out" value="$(arg out)"/>
    <arg name="faults" value="$(arg faults)"/><arg name="lockstep_port" value="$(arg lockstep_port)"/>
  </include>
  <include file="$(find production_control)/launch/control.launch">
    <arg name="models" value="$(arg models)"/><arg name="orders" value="$(arg orders)"/>
    <arg name="max_sim_time" value="$(arg max_sim_time)"/><arg name="out" value="$(arg out)"/>
    <arg name="monitor_required" value="$(arg monitor_required)"/>
  </include>
  <node if="$(arg bag)" name="run_bag" pkg="rosbag" type="record"
        args="-O $(arg out)/run.bag -e '/tf|/tf_static|/clock|/emulator/events|/order_manager/status|/agv_[0-9]+/(pose|docked|bumper)|/(un)?loader_[0-9]+/(joint_states|status|gripper/state)|/pnf_.*|/(cnc|tt)_[0-9]+/state'"/>
</launch>
