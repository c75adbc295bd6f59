<!-- The demonstrator plant, emulated, with its production control: every controller its own
     node, talking ROS only (and the robots' UDP protocol, through motion control).
       roslaunch production_control demonstrator.launch orders:=... out:=... -->
<launch>
  <arg name="models" default="$(find emulator)/../../../models"/>
  <arg name="orders" default="$(arg models)/demonstrator/orders/short.yaml"/>
  <arg name="mode" default="realtime"/>
  <arg name="rate_factor" default="1"/>
  <arg name="max_sim_time" default="1800"/>
  <arg name="out" default="$(env PWD)/out/demonstrator"/>
  <arg name="emulator_host_args" default=""/>

  <param name="/plant/stations" value="$(arg models)/demonstrator/stations.yaml"/>

  <node name="emulator" pkg="emulator" type="emulator" required="true" output="screen"
        args="$(arg models)/demonstrator/demonstrator.yaml --mode $(arg mode) --rate-factor $(arg rate_factor) --out $(arg out) $(arg emulator_host_args)"/>

  <!-- robot motion control: one process for the four arms -->
  <node name="motion_controller" pkg="motion_control" type="motion_controller.py" respawn="true" respawn_delay="1">
    <rosparam param="robots">
      - {name: loader_1, udp_port: 50101}
      - {name: loader_2, udp_port: 50102}
      - {name: unloader_1, udp_port: 50111}
      - {name: unloader_2, udp_port: 50112}
    </rosparam>
  </node>

  <!-- AGV navigation: planner, traffic manager, a path follower per AGV -->
  <node name="planner" pkg="agv_navigation" type="planner"><param name="margin" value="0.1"/></node>
  <node name="traffic_manager" pkg="agv_navigation" type="traffic_manager.py"/>
  <node name="agv_1_follower" pkg="agv_navigation" type="path_follower.py">
    <param name="agv" value="agv_1"/><param name="traffic" value="true"/><param name="lookahead" value="0.3"/></node>
  <node name="agv_2_follower" pkg="agv_navigation" type="path_follower.py">
    <param name="agv" value="agv_2"/><param name="traffic" value="true"/><param name="lookahead" value="0.3"/></node>
  <node name="agv_3_follower" pkg="agv_navigation" type="path_follower.py">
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
  <node name="pnf_controller" pkg="production_control" type="pnf_controller.py"/>

  <node name="run_monitor" pkg="production_control" type="run_monitor.py" required="true" output="screen">
    <param name="max_sim_time" value="$(arg max_sim_time)"/><param name="out" value="$(arg out)"/></node>
</launch>
