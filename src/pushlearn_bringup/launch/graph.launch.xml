<launch>
  <!-- The simulator and the model node every pushlearn graph runs (thesis §5.1). Included by
       demo, push_task and move_to_target.launch.xml; launched alone it is an idle graph to
       drive by hand (mode:=realtime for a world that steps on its own). -->
  <arg name="mode" default="lockstep" description="simulator mode: lockstep (steps when the model answers a frame) or realtime"/>
  <arg name="scenario" default="thesis" description="simulator scenario"/>
  <arg name="wait_for_recorder" default="false" description="lock-step simulator steps past a frame only once a recorder wrote it"/>
  <arg name="model" default="gating" description="model of the model node (gating, interaction, ...)"/>
  <arg name="preset" default="default" description="model parameter preset (default or thesis)"/>
  <node pkg="pushlearn_sim" exec="sim_node" output="screen">
    <param name="mode" value="$(var mode)"/>
    <param name="scenario" value="$(var scenario)"/>
    <param name="wait_for_recorder" value="$(var wait_for_recorder)"/>
  </node>
  <node pkg="pushlearn_models" exec="model_node" output="screen">
    <param name="model" value="$(var model)"/>
    <param name="preset" value="$(var preset)"/>
  </node>
</launch>
