<launch>
  <!-- The Move to Target task (thesis §5.3): simulator, model node and
       move_to_target_runner in one namespace; the launch ends when the runner does. As
       scripts/move_to_target.sh, with the simulator and the model node started here. -->
  <arg name="namespace" default="" description="ROS namespace of the graph (empty: the root namespace)"/>
  <arg name="model" default="gating" description="model of the model node"/>
  <arg name="preset" default="default" description="model parameter preset (default or thesis)"/>
  <arg name="repetitions" default="5" description="goals per target (thesis: 5)"/>
  <arg name="jitter" default="0.0" description="start jitter of the actuator in x and y, m"/>
  <arg name="out" default="out/move_to_target" description="output directory of results.json"/>
  <group>
    <push-ros-namespace namespace="$(var namespace)"/>
    <include file="$(find-pkg-share pushlearn_bringup)/launch/graph.launch.xml">
      <arg name="mode" value="lockstep"/>
    </include>
    <node pkg="pushlearn_models" exec="move_to_target_runner" output="screen" on_exit="shutdown">
      <param name="repetitions" value="$(var repetitions)"/>
      <param name="jitter" value="$(var jitter)"/>
      <param name="out" value="$(var out)"/>
    </node>
  </group>
</launch>
