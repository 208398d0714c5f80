<launch>
  <!-- The Push Task Simulation (thesis §5.2): simulator, model node and push_task_runner in
       one namespace; the launch ends when the runner does. As scripts/push_task.sh, with
       the simulator and the model node started here. -->
  <arg name="namespace" default="" description="ROS namespace of the graph (empty: the root namespace)"/>
  <arg name="model" default="gating" description="model of the model node"/>
  <arg name="preset" default="default" description="model parameter preset (default or thesis)"/>
  <arg name="experiment" default="learning_curve" description="learning_curve, fixed_training, online or two_objects"/>
  <arg name="folds" default="1" description="number of folds"/>
  <arg name="train_runs" default="[5]" description="the N list of the learning curve"/>
  <arg name="out" default="out/push_task" description="output directory of results.json"/>
  <group>
    <push-ros-namespace namespace="$(var namespace)"/>
    <include file="$(find-pkg-share pushlearn_bringup)/launch/graph.launch.xml">
      <arg name="mode" value="lockstep"/>
    </include>
    <node pkg="pushlearn_models" exec="push_task_runner" output="screen" on_exit="shutdown">
      <param name="experiment" value="$(var experiment)"/>
      <param name="folds" value="$(var folds)"/>
      <param name="train_runs" value="$(var train_runs)"/>
      <param name="out" value="$(var out)"/>
    </node>
  </group>
</launch>
