<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>a1_bag</name>
  <version>0.1.0</version>
  <description>Bag files as ros2 bag record -s mcap writes them, written and read without ROS: the MCAP writer, and a reader that checks every chunk, salvages unfinished or damaged files and reads compressed and sqlite3 bags through rosbags. a1_bag_transport records and plays them on a live graph.</description>
  <maintainer email="a1-stack@example.com">A1 stack maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>a1_core</exec_depend>
  <exec_depend>a1_msgs</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <test_depend>python3-numpy</test_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
