<!-- The emulated demonstrator plant, on the emulator host: the emulator with
     models/demonstrator/demonstrator.yaml. Included by demonstrator.launch; alone for a
     distributed deployment (its robots listen for UDP on every interface of this host). -->
<launch>
  <arg name="models" default="$(find emulator)/../../../models"/>
  <arg name="mode" default="free"/>
  <arg name="rate_factor" default="1"/>
  <arg name="out" default="$(env PWD)/out/demonstrator"/>
  <!-- free mode: run no frame before this many controllers are in lockstep (motion control) -->
  <arg name="lockstep_wait" default="1"/>
  <!-- free mode's UDP lockstep endpoint: 0 any free port, -1 none (the clients ack on /lockstep) -->
  <arg name="lockstep_port" default="0"/>
  <!-- realtime x1: the frames at SCHED_FIFO priority (a warning where not permitted), so that a
       busy machine does not make them late; 0 for normal. Free mode takes none, nor a faster
       realtime: a frame loop that cannot keep up never sleeps, and at that priority it would
       keep a core from the controllers. -->
  <arg name="sim_priority" default="$(eval 50 if arg('mode') == 'realtime' and float(arg('rate_factor')) &lt;= 1 else 0)"/>
  <!-- a fault plan (a file of faults:, see models/demonstrator/faults.yaml); "" for none -->
  <arg name="faults" default=""/>
  <!-- The emulator sets it too, but only once it runs: a node that roslaunch starts beside it
       may initialize first, and rospy then keeps the wall clock for good (a motion controller
       that did so was never waited for in free mode, and its robots' watchdogs tripped).
       roslaunch sets parameters before it starts any node. -->
  <param name="/use_sim_time" value="true"/>
  <node unless="$(eval arg('faults') != '')" name="emulator" pkg="emulator" type="emulator" required="true" output="screen"
        args="$(arg models)/demonstrator/demonstrator.yaml --mode $(arg mode) --rate-factor $(arg rate_factor) --lockstep-wait $(arg lockstep_wait) --lockstep-port $(arg lockstep_port) --sim-priority $(arg sim_priority) --out $(arg out)"/>
  <node if="$(eval arg('faults') != '')" name="emulator" pkg="emulator" type="emulator" required="true" output="screen"
        args="$(arg models)/demonstrator/demonstrator.yaml --mode $(arg mode) --rate-factor $(arg rate_factor) --lockstep-wait $(arg lockstep_wait) --lockstep-port $(arg lockstep_port) --sim-priority $(arg sim_priority) --out $(arg out) --faults $(arg faults)"/>
</launch>
