<launch>
  <!-- scripts/demo.sh's graph: a short Push Task Simulation (5 training and the 21 test
       runs) recorded into $(var out)/bag with the recorder in the loop (the lock-step
       simulator steps past a frame once the recorder wrote it). The launch ends when the
       runner does; evaluate the bag afterwards with scripts/evaluate.sh OUT/bag. -->
  <arg name="out" default="out/demo" description="output directory: bag/ and results.json"/>
  <arg name="preset" default="default" description="model parameter preset (default or thesis)"/>
  <include file="$(find-pkg-share pushlearn_bringup)/launch/graph.launch.xml">
    <arg name="wait_for_recorder" value="true"/>
    <arg name="model" value="gating"/>
  </include>
  <node pkg="pushlearn_bag" exec="recorder" args="-a -o $(var out)/bag" output="screen">
    <param name="progress" value="true"/>
  </node>
  <node pkg="pushlearn_models" exec="push_task_runner" output="screen" on_exit="shutdown">
    <param name="experiment" value="learning_curve"/>
    <param name="folds" value="1"/>
    <param name="train_runs" value="[5]"/>
    <param name="out" value="$(var out)"/>
  </node>
</launch>
