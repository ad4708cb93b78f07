<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>a1_bag_transport</name>
  <version>0.1.0</version>
  <description>Recording and playing bags on a live ROS graph: the recorder (a1-record) and player (a1-play) nodes, over a1_bag's bag files, as rosbag2_transport does over rosbag2_cpp.</description>
  <maintainer email="a1-stack@example.com">A1 stack maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>a1_bag</exec_depend>
  <exec_depend>a1_core</exec_depend>
  <exec_depend>a1_ros</exec_depend>
  <exec_depend>a1_msgs</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <test_depend>a1_sim</test_depend>
  <test_depend>std_msgs</test_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
