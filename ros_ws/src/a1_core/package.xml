<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>a1_core</name>
  <version>0.1.0</version>
  <description>The robot's conventions and the stack's cores, importable without ROS or PyBullet: joint order and signs, rotations, kinematics, sensor records, feedback states, layouts, the estimator, tasks, actions, the policy network and its checkpoint.</description>
  <maintainer email="a1-stack@example.com">A1 stack maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>a1_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-torch</exec_depend>
  <exec_depend>python3-safetensors</exec_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
