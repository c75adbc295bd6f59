<!-- The demonstrator's production control, on the control host: every controller its own node,
     talking ROS only, and the robots' UDP protocol (through motion control) to robots_host.
     Included by demonstrator.launch; alone for a distributed deployment:
       roslaunch production_control control.launch robots_host:=<the emulator host's address> -->
<launch>
  <arg name="models" default="$(find emulator)/../../../models"/>
  <arg name="orders" default="$(arg models)/demonstrator/orders/short.yaml"/>
  <arg name="max_sim_time" default="1800"/>
  <arg name="out" default="$(env PWD)/out/demonstrator"/>
  <arg name="robots_host" default="127.0.0.1"/>
  <!-- the run monitor ends the launch when the orders are done or at the limit (not under
       rostest: there the test node must finish and report, whatever the run did) -->
  <arg name="monitor_required" default="true"/>

  <param name="/plant/stations" value="$(arg models)/demonstrator/stations.yaml"/>
  <!-- the controllers' linear algebra is 4x4 poses: OpenBLAS's worker thread buys nothing there,
       and after a call it spins in sched_yield for a while (3 % of a core in a loader, seen in
       free mode) on a machine whose cores the plant needs -->
  <env name="OPENBLAS_NUM_THREADS" value="1"/>

  <!-- robot motion control: one process for the four arms -->
  <!-- The scene thins /clock (clock_rate) for the dozen nodes that need no finer time; the
       lockstep clients (motion control, the path followers) cycle faster than that. Their rospy
       keeps the thin /clock: in free mode the emulator tells them their cycles over UDP, in
       realtime their cycles run on /emulator/clock, every frame's (cycle_clock). -->
  <node name="motion_controller" pkg="motion_control" type="motion_controller.py" respawn="true" respawn_delay="1">
    <param name="cycle_clock" value="/emulator/clock"/>
    <!-- the plant's cameras stall a frame for ~0.1 s when they take a picture -->
    <param name="abort_lag" value="0.4"/>
    <!-- free mode: with no arm moving, wait for a cycle in 50 ms only (the watchdog is 0.2 s) -->
    <param name="lockstep_idle" value="0.05"/>
    <rosparam param="robots" subst_value="true">
      - {name: loader_1, udp_port: 50101, udp_host: $(arg robots_host)}
      - {name: loader_2, udp_port: 50102, udp_host: $(arg robots_host)}
      - {name: unloader_1, udp_port: 50111, udp_host: $(arg robots_host)}
      - {name: unloader_2, udp_port: 50112, udp_host: $(arg robots_host)}
    </rosparam>
  </node>

  <!-- AGV navigation: planner, traffic manager, a path follower per AGV -->
  <node name="planner" pkg="agv_navigation" type="planner"><param name="margin" value="0.1"/></node>
  <node name="traffic_manager" pkg="agv_navigation" type="traffic_manager.py"/>
  <node name="agv_1_follower" pkg="agv_navigation" type="path_follower.py">
    <param name="cycle_clock" value="/emulator/clock"/>
    <param name="agv" value="agv_1"/><param name="traffic" value="true"/><param name="lookahead" value="0.3"/></node>
  <node name="agv_2_follower" pkg="agv_navigation" type="path_follower.py">
    <param name="cycle_clock" value="/emulator/clock"/>
    <param name="agv" value="agv_2"/><param name="traffic" value="true"/><param name="lookahead" value="0.3"/></node>
  <node name="agv_3_follower" pkg="agv_navigation" type="path_follower.py">
    <param name="cycle_clock" value="/emulator/clock"/>
    <param name="agv" value="agv_3"/><param name="traffic" value="true"/><param name="lookahead" value="0.3"/></node>

  <!-- production control -->
  <node name="reservations" pkg="production_control" type="reservations.py"/>
  <node name="order_manager" pkg="production_control" type="order_manager.py"><param name="orders" value="$(arg orders)"/></node>
  <node name="cell_1_controller" pkg="production_control" type="cell_controller.py"><param name="cell" value="cell_1"/></node>
  <node name="cell_2_controller" pkg="production_control" type="cell_controller.py"><param name="cell" value="cell_2"/></node>
  <node name="loader_1_controller" pkg="production_control" type="loader_controller.py"><param name="cell" value="cell_1"/></node>
  <node name="loader_2_controller" pkg="production_control" type="loader_controller.py"><param name="cell" value="cell_2"/></node>
  <node name="dispatcher" pkg="production_control" type="dispatcher.py"/>
  <node name="unload_1_controller" pkg="production_control" type="unloader_controller.py"><param name="station" value="unload_1"/></node>
  <node name="unload_2_controller" pkg="production_control" type="unloader_controller.py"><param name="station" value="unload_2"/></node>
  <!-- respawned when it dies: it keeps what it knows on the parameter server -->
  <node name="pnf_controller" pkg="production_control" type="pnf_controller.py" respawn="true" respawn_delay="1"/>

  <node name="run_monitor" pkg="production_control" type="run_monitor.py" required="$(arg monitor_required)" output="screen">
    <param name="max_sim_time" value="$(arg max_sim_time)"/><param name="out" value="$(arg out)"/></node>
</launch>
