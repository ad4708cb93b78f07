from setuptools import find_packages, setup

PACKAGE = "a1_bag_transport"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
    ],
    install_requires=["setuptools", "pyyaml"],
    extras_require={"test": ["pytest"]},
    zip_safe=True,
    description="Recording and playing bags on a live ROS graph (a1-record, a1-play), as rosbag2_transport does.",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "recorder_node = a1_bag_transport.recorder_node:main",
            "player_node = a1_bag_transport.player_node:main",
            "a1-record = a1_bag_transport.recorder_node:main",
            "a1-play = a1_bag_transport.player_node:main",
        ]
    },
)
