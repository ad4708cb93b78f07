<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>a1_bringup</name>
  <version>0.1.0</version>
  <description>Starting the A1 stack: the a1-stack launcher, the launch file and the parameter files (simulator, estimator, policy, recorder).</description>
  <maintainer email="a1-stack@example.com">A1 stack maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>a1_core</exec_depend>
  <exec_depend>a1_ros</exec_depend>
  <exec_depend>a1_msgs</exec_depend>
  <exec_depend>a1_sim</exec_depend>
  <exec_depend>a1_policy</exec_depend>
  <exec_depend>a1_bag_transport</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-rich</exec_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
