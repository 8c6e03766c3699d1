<!-- roslaunch gppc gppc.launch points:=/camera/depth/points config:=xtion.yaml
     (config: a preset of share/gppc/config, xtion.yaml or lidar.yaml, or an absolute path) -->
<launch>
  <arg name="points" default="points"/>
  <arg name="config" default="xtion.yaml"/>
  <node pkg="gppc" type="gppc_node" name="gppc" output="screen" required="true">
    <remap from="points" to="$(arg points)"/>
    <param name="config" value="$(find gppc)/config/$(arg config)" unless="$(eval arg('config').startswith('/'))"/>
    <param name="config" value="$(arg config)" if="$(eval arg('config').startswith('/'))"/>
  </node>
</launch>
