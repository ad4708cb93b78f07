<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>a1_policy</name>
  <version>0.1.0</version>
  <description>The deployment nodes: feedback-state estimator, policy and live saliency (a1_bringup starts or composes them with the simulator and recorder).</description>
  <maintainer email="a1-stack@example.com">A1 stack maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>a1_core</exec_depend>
  <exec_depend>a1_ros</exec_depend>
  <exec_depend>a1_saliency</exec_depend>
  <exec_depend>a1_msgs</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-torch</exec_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
